// Irradiance-volume probe grids (opal_prt_bake_probes / opal_prt_sample_probes's CPU core):
// per-node SH projection of the visibility over the whole sphere, ray-traced with the diffuse
// baker's Embree scene, random streams and thread pool (prt/bake/bake.h), and trilinear
// sampling. No validation here: the C ABI layer checks every argument first.
#pragma once

#include "prt/bake/bake.h"

#include <cstdint>
#include <vector>

namespace opal::prt::probes {

struct Grid {
    double origin[3] = {0, 0, 0};
    double cell_size[3] = {1, 1, 1};  // > 0
    uint32_t count[3] = {1, 1, 1};    // >= 1
    int order = 3;
    uint64_t nodes() const { return uint64_t(count[0]) * count[1] * count[2]; }
};

struct Scene {
    const float* positions = nullptr;  // float[3] per vertex
    const uint32_t* indices = nullptr; // uint32[3] per triangle
    uint32_t vertex_count = 0;
    uint32_t triangle_count = 0;       // 0 = empty scene (no rays are cast)
};

struct Settings {
    uint32_t rays_per_probe = 256;
    uint64_t seed = 0;
    uint32_t thread_count = 1;  // >= 1, including the caller
    bake::ProgressFn progress = nullptr;
    void* progress_user_data = nullptr;
};

// Writes grid.nodes() * order^2 values to *out (resized): out[node * order^2 + i] =
// (4 pi / N) sum_j V(p_node, s_j) y_i(s_j), node = x + nx (y + ny z).
bake::Status bake_probes(const Scene& scene, const Grid& grid, const Settings& settings, std::vector<double>* out,
                         const char** error);

// Trilinear interpolation of `values` (grid.nodes() * order^2 floats) at `position`, clamped
// to the grid's bounds. out: order^2 doubles.
void sample(const float* values, const Grid& grid, const double position[3], double* out);

}  // namespace opal::prt::probes
