// Helpers shared by the WaterSurface solver tests (lattice and world units).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace opal::water::test {

// The largest |u| over the grid of a Lattice or a Simulation (in its own units).
template <typename Grid>
double max_speed(const Grid& grid) {
    double m = 0.0;
    for (size_t c = 0, n = size_t(grid.nx()) * grid.ny(); c < n; ++c)
        m = std::max(m, std::hypot(double(grid.velocity_x()[c]), double(grid.velocity_y()[c])));
    return m;
}

// Sub-cell position of the peak of samples[k-1..k+1] (parabola through three points).
inline double parabola_peak(double a, double b, double c, int k) { return k + 0.5 * (a - c) / (a - 2.0 * b + c); }

}  // namespace opal::water::test
