// C ABI of the PrtLighting transfer baker (opal_prt.h, "diffuse transfer baking"): argument
// checks, then the CPU core in prt/bake. The result is computed into a private buffer and
// copied out only on success, so a failed or cancelled bake leaves transfer_out untouched.
#include "capi/guard.h"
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

namespace {

// Every float of `count` float3 elements must be finite; the message names element and vertex.
core::Result check_float3(const float* values, uint32_t count, const char* argument) {
    for (uint32_t v = 0; v < count; ++v)
        for (int a = 0; a < 3; ++a) {
            const float x = values[3 * size_t(v) + a];
            if (!std::isfinite(x))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s[%llu] (vertex %u, component %d) is %g; it must be finite",
                               argument, (unsigned long long)(3 * uint64_t(v) + a), v, a, double(x));
        }
    return OPAL_OK;
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_prt_bake_diffuse(const opal_prt_bake_desc* desc, float* transfer_out,
                                           uint64_t transfer_count) {
    return capi::guarded("opal_prt_bake_diffuse", [&]() -> opal_result {
        opal_prt_bake_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, opal_structure_type(OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC),
                                   sizeof(opal_prt_bake_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        OPAL_TRY(core::check_not_null(nullptr, d.positions, "desc->positions"));
        OPAL_TRY(core::check_not_null(nullptr, d.normals, "desc->normals"));
        OPAL_TRY(core::check_not_null(nullptr, d.indices, "desc->indices"));
        if (d.vertex_count == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->vertex_count is 0; it must be > 0");
        if (d.triangle_count == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->triangle_count is 0; it must be > 0");
        if (d.order < uint32_t(sh::kMinOrder) || d.order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE, "desc->order is %u; it must be %d..%d", d.order, sh::kMinOrder,
                           sh::kMaxOrder);
        OPAL_TRY(core::check_enum(nullptr, d.mode, 3, "desc->mode"));
        if (d.rays_per_vertex == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->rays_per_vertex is 0; it must be > 0");
        if (d.mode != OPAL_PRT_BAKE_MODE_INTERREFLECTED && d.bounces != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                           "desc->bounces is %u but desc->mode is not OPAL_PRT_BAKE_MODE_INTERREFLECTED; it must be 0",
                           d.bounces);
        if (d.bounces > OPAL_PRT_BAKE_MAX_BOUNCES)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE, "desc->bounces is %u; it must be at most %d", d.bounces,
                           OPAL_PRT_BAKE_MAX_BOUNCES);
        if ((d.flags & ~uint32_t(OPAL_PRT_BAKE_INCLUDE_ALBEDO)) != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE, "desc->flags is 0x%x; only OPAL_PRT_BAKE_INCLUDE_ALBEDO is defined",
                           d.flags);
        if (d.channels != 1 && d.channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE, "desc->channels is %u; it must be 1 or 3", d.channels);
        if (d.reserved != 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE, "desc->reserved is %u; it must be 0", d.reserved);
        OPAL_TRY(check_float3(d.positions, d.vertex_count, "desc->positions"));
        OPAL_TRY(check_float3(d.normals, d.vertex_count, "desc->normals"));
        for (uint32_t v = 0; v < d.vertex_count; ++v) {
            const float* n = d.normals + 3 * size_t(v);
            if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->normals: vertex %u has a zero normal", v);
        }
        if (d.albedos) {
            OPAL_TRY(check_float3(d.albedos, d.vertex_count, "desc->albedos"));
            for (uint32_t v = 0; v < d.vertex_count; ++v)
                for (int c = 0; c < 3; ++c) {
                    const float a = d.albedos[3 * size_t(v) + c];
                    if (a < 0.0f || a > 1.0f)
                        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                                       "desc->albedos: vertex %u channel %d is %g; albedo must be in [0, 1]", v, c,
                                       double(a));
                }
        }
        for (uint32_t t = 0; t < d.triangle_count; ++t)
            for (int c = 0; c < 3; ++c) {
                const uint32_t index = d.indices[3 * size_t(t) + c];
                if (index >= d.vertex_count)
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                                   "desc->indices: triangle %u corner %d is %u; it must be < desc->vertex_count %u", t,
                                   c, index, d.vertex_count);
            }
        OPAL_TRY(core::check_not_null(nullptr, transfer_out, "transfer_out"));
        const uint64_t need = uint64_t(d.vertex_count) * d.channels * d.order * d.order;
        if (transfer_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                           "transfer_count is %llu but %u vertices x %u channel(s) x order %u^2 need %llu floats",
                           (unsigned long long)transfer_count, d.vertex_count, d.channels, d.order,
                           (unsigned long long)need);

        bake::Mesh mesh;
        mesh.positions = d.positions;
        mesh.normals = d.normals;
        mesh.albedos = d.albedos;
        mesh.indices = d.indices;
        mesh.vertex_count = d.vertex_count;
        mesh.triangle_count = d.triangle_count;
        bake::Settings settings;
        settings.order = int(d.order);
        settings.mode = static_cast<bake::Mode>(d.mode);
        settings.rays_per_vertex = d.rays_per_vertex;
        settings.bounces = d.bounces;
        settings.seed = d.seed;
        const unsigned hardware = std::thread::hardware_concurrency();
        settings.thread_count = d.thread_count != 0 ? d.thread_count : (hardware != 0 ? hardware : 1);
        settings.channels = int(d.channels);
        settings.include_albedo = (d.flags & OPAL_PRT_BAKE_INCLUDE_ALBEDO) != 0;
        settings.progress = d.progress;
        settings.progress_user_data = d.progress_user_data;

        std::vector<double> result;
        const char* embree_error = "";
        switch (bake::bake_diffuse(mesh, settings, &result, &embree_error)) {
            case bake::Status::Cancelled:
                return core::fail(nullptr, OPAL_ERROR_CANCELLED, OPAL_MESSAGE_NONE,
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
