// A CPU Monte-Carlo path tracer of diffuse triangle meshes under distant lighting (Embree 3):
// the independent reference the PRT image tests compare against. It shares nothing with the
// baker but the mesh: its own sampling (cosine-weighted, stratified on the first bounce), its
// own seeds, per-pixel evaluation at the exact hit point (no per-vertex interpolation of
// radiance), so agreement with PRT checks the whole transfer + relighting chain.
#pragma once

#include "common/image.h"

#include <cstdint>
#include <functional>
#include <string>

namespace opal::tools {

struct PathTraceScene {
    const float* positions = nullptr;  // float[3] per vertex
    const float* normals = nullptr;    // float[3] per vertex (shading normals, interpolated)
    const float* albedos = nullptr;    // float[3] per vertex (linear RGB, interpolated) or nullptr = 1
    const uint32_t* indices = nullptr; // uint32[3] per triangle
    uint32_t vertex_count = 0;
    uint32_t triangle_count = 0;
    // Distant radiance arriving from unit direction `direction` (a ray that escapes the mesh).
    std::function<void(const double direction[3], double rgb[3])> environment;
    // Diffuse interreflections after the first hit: 0 = direct light with shadows only.
    uint32_t bounces = 0;
};

struct PathTraceSettings {
    uint32_t width = 64, height = 64;
    // Column-major 4x4 matrices as in opal_frame_desc; clip z range [-w, w] (GL convention).
    float view[16] = {};
    float projection[16] = {};
    uint32_t samples_per_pixel = 1024;  // paths per pixel, stratified on the first bounce
    uint64_t seed = 1;
    uint32_t threads = 1;
};

// Traces one ray through every pixel centre (row 0 = NDC y = -1, like Image) and writes the
// mean exit radiance of the first surface hit into RGB with alpha 1; pixels that see no
// surface get alpha 0 and RGB 0. Returns false with *error when Embree fails.
bool path_trace(const PathTraceScene& scene, const PathTraceSettings& settings, Image* image, std::string* error);

}  // namespace opal::tools
