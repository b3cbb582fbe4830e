// C ABI of the PrtLighting transfer baker (opal_prt.h, "diffuse transfer baking"): argument
// checks, then the CPU core in prt/bake. The result is computed into a private buffer and
// copied out only on success, so a failed or cancelled bake leaves transfer_out untouched.
#include "capi/guard.h"
#include "capi/prt_mesh_checks.h"
#include "core/structs.h"
#include "prt/bake/bake.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <cstdarg>
#include <thread>
#include <vector>

using namespace opal;
namespace bake = opal::prt::bake;
namespace sh = opal::prt::sh;


extern "C" {

OPAL_API opal_result opal_prt_bake_diffuse(const opal_prt_bake_desc* desc, float* transfer_out,
                                           uint64_t transfer_count) {
    return capi::guarded("opal_prt_bake_diffuse", [&]() -> opal_result {
        opal_prt_bake_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC,
                                   sizeof(opal_prt_bake_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        const capi::BakeMeshArgs args{d.positions,    d.normals, d.albedos,          d.indices, d.vertex_count,
                                      d.triangle_count, d.mode,  d.rays_per_vertex, d.bounces};
        OPAL_TRY(capi::check_bake_mesh_shape(args));
        if (d.order < uint32_t(sh::kMinOrder) || d.order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "desc->order is %u; it must be %d..%d", d.order, sh::kMinOrder,
                           sh::kMaxOrder);
        OPAL_TRY(capi::check_bake_sampling(args));
        if ((d.flags & ~uint32_t(OPAL_PRT_BAKE_INCLUDE_ALBEDO)) != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_UNKNOWN_FLAGS, "desc->flags is 0x%x; only OPAL_PRT_BAKE_INCLUDE_ALBEDO is defined",
                           d.flags);
        if (d.channels != 1 && d.channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS, "desc->channels is %u; it must be 1 or 3", d.channels);
        if (d.reserved != 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved is %u; it must be 0", d.reserved);
        OPAL_TRY(capi::check_bake_mesh_data(args));
        OPAL_TRY(core::check_not_null(nullptr, transfer_out, "transfer_out"));
        const uint64_t need = uint64_t(d.vertex_count) * d.channels * d.order * d.order;
        if (transfer_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                           "transfer_count is %llu but %u vertices x %u channel(s) x order %u^2 need %llu floats",
                           (unsigned long long)transfer_count, d.vertex_count, d.channels, d.order,
                           (unsigned long long)need);

        const bake::Mesh mesh = capi::to_bake_mesh(args);
        bake::Settings settings;
        settings.order = int(d.order);
        settings.mode = static_cast<bake::Mode>(d.mode);
        settings.rays_per_vertex = d.rays_per_vertex;
        settings.bounces = d.bounces;
        settings.seed = d.seed;
        settings.thread_count = capi::resolve_thread_count(d.thread_count);
        settings.channels = int(d.channels);
        settings.include_albedo = (d.flags & OPAL_PRT_BAKE_INCLUDE_ALBEDO) != 0;
        settings.progress = d.progress;
        settings.progress_user_data = d.progress_user_data;

        std::vector<double> result;
        const char* embree_error = "";
        switch (bake::bake_diffuse(mesh, settings, &result, &embree_error)) {
            case bake::Status::Cancelled:
                return core::fail(nullptr, OPAL_ERROR_CANCELLED, OPAL_MESSAGE_CANCELLED,
                                  "opal_prt_bake_diffuse: cancelled by the progress callback");
            case bake::Status::EmbreeFailed:
                return core::fail(nullptr, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                                  "opal_prt_bake_diffuse: Embree failed: %s", embree_error);
            case bake::Status::Ok: break;
        }
        for (size_t e = 0; e < result.size(); ++e) transfer_out[e] = float(result[e]);
        return OPAL_OK;
    });
}

}  // extern "C"
