// A probe grid and its trilinear sampling (opal_prt_sample_probes's CPU core): the part of the
// probes a shipped game uses at run time, free of the baker (probes.h) and of Embree.
#pragma once

#include <cstdint>

namespace opal::prt::probes {

struct Grid {
    double origin[3] = {0, 0, 0};
    double cell_size[3] = {1, 1, 1};  // > 0
    uint32_t count[3] = {1, 1, 1};    // >= 1
    int order = 3;
    uint64_t nodes() const { return uint64_t(count[0]) * count[1] * count[2]; }
};

// Trilinear interpolation of `values` (grid.nodes() * order^2 floats) at `position`, clamped
// to the grid's bounds. out: order^2 doubles.
void sample(const float* values, const Grid& grid, const double position[3], double* out);

}  // namespace opal::prt::probes
