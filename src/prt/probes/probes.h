// Irradiance-volume probe grids (opal_prt_bake_probes / opal_prt_sample_probes's CPU core):
// per-node SH projection of the visibility over the whole sphere, ray-traced with the diffuse
// baker's Embree scene, random streams and thread pool (prt/bake/bake.h); the grid and its
// trilinear sampling are in grid.h (the runtime's part). No validation here: the C ABI layer
// checks every argument first.
#pragma once

#include "prt/bake/bake.h"
#include "prt/probes/grid.h"

#include <cstdint>
#include <vector>

namespace opal::prt::probes {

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

}  // namespace opal::prt::probes
