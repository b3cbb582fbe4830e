#include "capi/prt_probe_checks.h"

#include "prt/sh/sh.h"

#include <cmath>

namespace opal::capi {

namespace sh = opal::prt::sh;

core::Result check_probe_grid(const opal_prt_probe_grid_info& info, const char* name, prt::probes::Grid* grid) {
    static const char axes[3] = {'x', 'y', 'z'};
    if (info.order < uint32_t(sh::kMinOrder) || info.order > uint32_t(sh::kMaxOrder))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "%s.order is %u; it must be %d..%d", name, info.order,
                       sh::kMinOrder, sh::kMaxOrder);
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(info.origin[a]))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s.origin[%d] (%c) is %g; it must be finite", name, a, axes[a],
                           double(info.origin[a]));
        if (!std::isfinite(info.cell_size[a]))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s.cell_size[%d] (%c) is %g; it must be finite", name, a,
                           axes[a], double(info.cell_size[a]));
        if (!(info.cell_size[a] > 0.0f))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_PROBE_CELL_SIZE, "%s.cell_size[%d] (%c) is %g; it must be > 0", name, a, axes[a],
                           double(info.cell_size[a]));
        if (info.count[a] == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "%s.count[%d] (%c) is 0; it must be >= 1", name, a, axes[a]);
    }
    const uint64_t nodes = uint64_t(info.count[0]) * info.count[1];  // each factor < 2^32: no overflow
    if (nodes > OPAL_PRT_PROBE_MAX_NODES || nodes * info.count[2] > OPAL_PRT_PROBE_MAX_NODES)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_PROBE_GRID_TOO_LARGE, "%s.count is %u x %u x %u; at most %d nodes are allowed", name,
                       info.count[0], info.count[1], info.count[2], OPAL_PRT_PROBE_MAX_NODES);
    for (int a = 0; a < 3; ++a) {
        grid->origin[a] = info.origin[a];
        grid->cell_size[a] = info.cell_size[a];
        grid->count[a] = info.count[a];
    }
    grid->order = int(info.order);
    return OPAL_OK;
}

}  // namespace opal::capi
