// C ABI of probe sampling (opal_prt_sample_probes): the run-time half of the probe grids.
#include "capi/guard.h"
#include "capi/prt_probe_checks.h"
#include "core/structs.h"
#include "prt/probes/grid.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

#include <cmath>

using namespace opal;
namespace probes = opal::prt::probes;
namespace sh = opal::prt::sh;

extern "C" {

OPAL_API opal_result opal_prt_sample_probes(const float* grid, const opal_prt_probe_grid_info* info,
                                            const float* position, float* out, uint32_t out_count) {
    return capi::guarded("opal_prt_sample_probes", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, grid, "grid"));
        OPAL_TRY(core::check_not_null(nullptr, info, "info"));
        OPAL_TRY(core::check_not_null(nullptr, position, "position"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        probes::Grid g;
        OPAL_TRY(capi::check_probe_grid(*info, "info", &g));
        double p[3];
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(position[a]))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "position[%d] is %g; it must be finite", a, double(position[a]));
            p[a] = position[a];
        }
        const uint32_t need = info->order * info->order;
        if (out_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count is %u but order %u needs %u floats", out_count,
                           info->order, need);
        double result[sh::kMaxCoefficients];
        probes::sample(grid, g, p, result);
        for (uint32_t i = 0; i < need; ++i) out[i] = float(result[i]);
        return OPAL_OK;
    });
}

}  // extern "C"
