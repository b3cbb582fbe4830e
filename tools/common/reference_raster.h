// A CPU reference rasteriser for the conformance suite: the same triangles the GPU draws,
// with GL/Vulkan rules (pixel centres at +0.5, top-left fill rule, vertices snapped to 1/256
// pixel as llvmpipe and most GPUs do, perspective-correct attributes, depth linear in screen
// space, clipping at the near plane), evaluated in double precision.
#pragma once

#include "common/image.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace opal::tools {

constexpr int kRasterAttributes = 4;

struct RasterVertex {
    double clip[4];
    double attributes[kRasterAttributes];
};

enum class DepthCompare { Less, Greater, Always };

struct RasterState {
    double viewport_x = 0, viewport_y = 0, viewport_width = 0, viewport_height = 0;
    bool zero_to_one = false;       // clip z range [0, w] instead of [-w, w]
    bool depth_test = true;
    bool depth_write = true;
    DepthCompare compare = DepthCompare::Less;
};

// Receives perspective-correct attributes; writes the RGBA result.
using FragmentShader = std::function<void(const double* attributes, float rgba[4])>;

// Draws an indexed triangle list into `color` and `depth` (width*height floats, row 0 first).
void rasterize_triangles(const std::vector<RasterVertex>& vertices, const std::vector<uint32_t>& indices,
                         const RasterState& state, const FragmentShader& shader, Image* color,
                         std::vector<float>* depth);

}  // namespace opal::tools
