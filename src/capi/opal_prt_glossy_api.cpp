// C ABI of the glossy transfer baker and the Phong-like lobe (opal_prt.h, "GLOSSY TRANSFER"):
// argument checks, then the CPU core in prt/glossy. The result is computed into a private
// buffer and copied out only on success, so a failed or cancelled bake leaves out untouched.
#include "capi/guard.h"
#include "capi/prt_glossy_checks.h"
#include "capi/prt_mesh_checks.h"
#include "core/structs.h"
#include "prt/glossy/glossy.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <thread>
#include <vector>

using namespace opal;
namespace bake = opal::prt::bake;
namespace glossy = opal::prt::glossy;
namespace sh = opal::prt::sh;


extern "C" {

OPAL_API opal_result opal_prt_bake_glossy(const opal_prt_glossy_bake_desc* desc, float* out, uint64_t out_count) {
    return capi::guarded("opal_prt_bake_glossy", [&]() -> opal_result {
        opal_prt_glossy_bake_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC,
                                   sizeof(opal_prt_glossy_bake_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        const capi::BakeMeshArgs args{d.positions,    d.normals, d.albedos,          d.indices, d.vertex_count,
                                      d.triangle_count, d.mode,  d.rays_per_vertex, d.bounces};
        OPAL_TRY(capi::check_bake_mesh_shape(args));
        if (d.light_order < uint32_t(sh::kMinOrder) || d.light_order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER,
                              "desc->light_order is %u; it must be %d..%d", d.light_order, sh::kMinOrder, sh::kMaxOrder);
        if (d.transfer_order < uint32_t(sh::kMinOrder) || d.transfer_order > d.light_order)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_GLOSSY_TRANSFER_ORDER,
                              "desc->transfer_order is %u; it must be %d..desc->light_order (%u)", d.transfer_order,
                              sh::kMinOrder, d.light_order);
        OPAL_TRY(capi::check_bake_sampling(args));
        if ((d.flags & ~uint32_t(OPAL_PRT_GLOSSY_APPLY_LOBE)) != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_UNKNOWN_FLAGS,
                              "desc->flags is 0x%x; only OPAL_PRT_GLOSSY_APPLY_LOBE is defined", d.flags);
        const bool apply_lobe = (d.flags & OPAL_PRT_GLOSSY_APPLY_LOBE) != 0;
        if (apply_lobe) {
            OPAL_TRY(capi::check_glossy_exponent(d.exponent, "desc->exponent"));
        } else if (d.exponent != 0.0f) {
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_GLOSSY_EXPONENT_WITHOUT_LOBE,
                              "desc->exponent is %g but OPAL_PRT_GLOSSY_APPLY_LOBE is not set; it must be 0",
                              double(d.exponent));
        }
        if (d.channels != 1 && d.channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS,
                              "desc->channels is %u; it must be 1 or 3", d.channels);
        if (d.reserved != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                              "desc->reserved is %u; it must be 0", d.reserved);
        OPAL_TRY(capi::check_bake_mesh_data(args));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t need = uint64_t(d.vertex_count) * d.channels * d.transfer_order * d.transfer_order *
                              d.light_order * d.light_order;
        if (out_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                              "out_count is %llu but %u vertices x %u channel(s) x %u^2 x %u^2 need %llu floats",
                              (unsigned long long)out_count, d.vertex_count, d.channels, d.transfer_order,
                              d.light_order, (unsigned long long)need);

        const bake::Mesh mesh = capi::to_bake_mesh(args);
        glossy::Settings st;
        st.light_order = int(d.light_order);
        st.transfer_order = int(d.transfer_order);
        st.mode = static_cast<bake::Mode>(d.mode);
        st.rays_per_vertex = d.rays_per_vertex;
        st.bounces = d.bounces;
        st.seed = d.seed;
        st.thread_count = capi::resolve_thread_count(d.thread_count);
        st.channels = int(d.channels);
        st.apply_lobe = apply_lobe;
        st.exponent = double(d.exponent);
        st.progress = d.progress;
        st.progress_user_data = d.progress_user_data;

        std::vector<double> result;
        const char* embree_error = "";
        switch (glossy::bake_glossy(mesh, st, &result, &embree_error)) {
            case bake::Status::Cancelled:
                return core::fail(nullptr, OPAL_ERROR_CANCELLED, OPAL_MESSAGE_CANCELLED,
                                  "opal_prt_bake_glossy: cancelled by the progress callback");
            case bake::Status::EmbreeFailed:
                return core::fail(nullptr, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                                  "opal_prt_bake_glossy: Embree failed: %s", embree_error);
            case bake::Status::Ok: break;
        }
        for (size_t e = 0; e < result.size(); ++e) out[e] = float(result[e]);
        return OPAL_OK;
    });
}


}  // extern "C"
