#include "prt/probes/grid.h"

#include <algorithm>

namespace opal::prt::probes {

void sample(const float* values, const Grid& grid, const double position[3], double* out) {
    const int n2 = grid.order * grid.order;
    uint32_t lo[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        if (grid.count[a] < 2) {
            lo[a] = 0;
            f[a] = 0.0;
            continue;
        }
        const double last = double(grid.count[a] - 1);
        const double t = std::min(std::max((position[a] - grid.origin[a]) / grid.cell_size[a], 0.0), last);
        lo[a] = std::min(uint32_t(t), grid.count[a] - 2);
        f[a] = t - double(lo[a]);
    }
    for (int i = 0; i < n2; ++i) out[i] = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        double w = 1.0;
        uint64_t index[3] = {0, 0, 0};
        for (int a = 0; a < 3; ++a) {
            const bool high = (corner >> a) & 1;
            if (high && grid.count[a] < 2) {
                w = 0.0;
                break;
            }
            w *= high ? f[a] : 1.0 - f[a];
            index[a] = lo[a] + (high ? 1u : 0u);
        }
        if (w == 0.0) continue;  // also skips nodes beyond a count-1 axis
        const uint64_t node = index[0] + grid.count[0] * (index[1] + uint64_t(grid.count[1]) * index[2]);
        const float* v = values + node * uint64_t(n2);
        for (int i = 0; i < n2; ++i) out[i] += w * double(v[i]);
    }
}

}  // namespace opal::prt::probes
