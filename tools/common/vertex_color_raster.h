// The CPU reference image of per-vertex colours (what a Gouraud-shaded GPU draw of the same
// triangles gives): the reference rasteriser with the colours as perspective-correct attributes.
#pragma once

#include "common/image.h"

#include <cstdint>
#include <vector>

namespace opal::tools {

// Draws the triangles with colour rgb[3 v + c] per vertex into a cleared width x height image
// (alpha 1 where covered, 0 elsewhere; depth test Less). view_projection: column-major 4x4,
// clip z in [-w, w] unless zero_to_one.
Image rasterize_vertex_colors(const float* positions, const float* rgb, const uint32_t* indices, uint32_t vertex_count,
                              uint32_t triangle_count, const float view_projection[16], bool zero_to_one,
                              uint32_t width, uint32_t height);

}  // namespace opal::tools
