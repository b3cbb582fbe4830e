// C ABI of the PrtLighting probe grids (opal_prt.h, "irradiance-volume probes"): argument
// checks, then the CPU core in prt/probes. The bake is computed into a private buffer and
// copied out only on success, so a failed or cancelled bake leaves out untouched.
#include "capi/guard.h"
#include "capi/prt_mesh_checks.h"
#include "capi/prt_probe_checks.h"
#include "core/structs.h"
#include "prt/probes/probes.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <thread>
#include <vector>

using namespace opal;
namespace bake = opal::prt::bake;
namespace probes = opal::prt::probes;
namespace sh = opal::prt::sh;

// The layout has no implicit padding (bindings mirror it field by field).
static_assert(sizeof(opal_prt_probe_grid_info) == 40, "opal_prt_probe_grid_info layout");
static_assert(offsetof(opal_prt_probe_bake_desc, grid) == 40, "opal_prt_probe_bake_desc layout");
static_assert(offsetof(opal_prt_probe_bake_desc, seed) == 96, "opal_prt_probe_bake_desc layout");
static_assert(sizeof(void*) != 8 || sizeof(opal_prt_probe_bake_desc) == 120, "opal_prt_probe_bake_desc layout");


extern "C" {

OPAL_API opal_result opal_prt_bake_probes(const opal_prt_probe_bake_desc* desc, float* out, uint64_t out_count) {
    return capi::guarded("opal_prt_bake_probes", [&]() -> opal_result {
        opal_prt_probe_bake_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_PRT_PROBE_BAKE_DESC,
                                   sizeof(opal_prt_probe_bake_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        if (d.triangle_count > 0) {
            OPAL_TRY(core::check_not_null(nullptr, d.positions, "desc->positions"));
            OPAL_TRY(core::check_not_null(nullptr, d.indices, "desc->indices"));
            if (d.vertex_count == 0)
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                               "desc->vertex_count is 0 but desc->triangle_count is %u; it must be > 0",
                               d.triangle_count);
        }
        probes::Grid grid;
        OPAL_TRY(capi::check_probe_grid(d.grid, "desc->grid", &grid));
        if (d.rays_per_probe == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->rays_per_probe is 0; it must be > 0");
        if (d.reserved != 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved is %u; it must be 0", d.reserved);
        if (d.triangle_count > 0) {
            for (uint32_t v = 0; v < d.vertex_count; ++v)
                for (int a = 0; a < 3; ++a) {
                    const float x = d.positions[3 * size_t(v) + a];
                    if (!std::isfinite(x))
                        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                       "desc->positions[%llu] (vertex %u, component %d) is %g; it must be finite",
                                       (unsigned long long)(3 * uint64_t(v) + a), v, a, double(x));
                }
            for (uint32_t t = 0; t < d.triangle_count; ++t)
                for (int c = 0; c < 3; ++c) {
                    const uint32_t index = d.indices[3 * size_t(t) + c];
                    if (index >= d.vertex_count)
                        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_TRIANGLE_INDEX,
                                       "desc->indices: triangle %u corner %d is %u; it must be < desc->vertex_count %u",
                                       t, c, index, d.vertex_count);
                }
        }
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t need = grid.nodes() * uint64_t(grid.order * grid.order);
        if (out_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count is %llu but %llu nodes x order %d^2 need %llu floats",
                           (unsigned long long)out_count, (unsigned long long)grid.nodes(), grid.order,
                           (unsigned long long)need);

        probes::Scene scene;
        scene.positions = d.positions;
        scene.indices = d.indices;
        scene.vertex_count = d.vertex_count;
        scene.triangle_count = d.triangle_count;
        probes::Settings settings;
        settings.rays_per_probe = d.rays_per_probe;
        settings.seed = d.seed;
        settings.thread_count = capi::resolve_thread_count(d.thread_count);
        settings.progress = d.progress;
        settings.progress_user_data = d.progress_user_data;

        std::vector<double> result;
        const char* embree_error = "";
        switch (probes::bake_probes(scene, grid, settings, &result, &embree_error)) {
            case bake::Status::Cancelled:
                return core::fail(nullptr, OPAL_ERROR_CANCELLED, OPAL_MESSAGE_CANCELLED,
                                  "opal_prt_bake_probes: cancelled by the progress callback");
            case bake::Status::EmbreeFailed:
                return core::fail(nullptr, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                                  "opal_prt_bake_probes: Embree failed: %s", embree_error);
            case bake::Status::Ok: break;
        }
        for (size_t e = 0; e < result.size(); ++e) out[e] = float(result[e]);
        return OPAL_OK;
    });
}


}  // extern "C"
