// Shared PRT baker argument checks; see prt_mesh_checks.h.
#include "capi/prt_mesh_checks.h"

#include "core/structs.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <thread>

namespace opal::capi {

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

core::Result check_bake_mesh_shape(const BakeMeshArgs& a) {
        OPAL_TRY(core::check_not_null(nullptr, a.positions, "desc->positions"));
        OPAL_TRY(core::check_not_null(nullptr, a.normals, "desc->normals"));
        OPAL_TRY(core::check_not_null(nullptr, a.indices, "desc->indices"));
        if (a.vertex_count == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->vertex_count is 0; it must be > 0");
        if (a.triangle_count == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->triangle_count is 0; it must be > 0");
        return OPAL_OK;
}

core::Result check_bake_sampling(const BakeMeshArgs& a) {
        OPAL_TRY(core::check_enum(nullptr, a.mode, 3, "desc->mode"));
        if (a.rays_per_vertex == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->rays_per_vertex is 0; it must be > 0");
        if (a.mode != OPAL_PRT_BAKE_MODE_INTERREFLECTED && a.bounces != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED,
                           "desc->bounces is %u but desc->mode is not OPAL_PRT_BAKE_MODE_INTERREFLECTED; it must be 0",
                           a.bounces);
        if (a.bounces > OPAL_PRT_BAKE_MAX_BOUNCES)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES, "desc->bounces is %u; it must be at most %d", a.bounces,
                           OPAL_PRT_BAKE_MAX_BOUNCES);
        return OPAL_OK;
}

core::Result check_bake_mesh_data(const BakeMeshArgs& a) {
        OPAL_TRY(check_float3(a.positions, a.vertex_count, "desc->positions"));
        OPAL_TRY(check_float3(a.normals, a.vertex_count, "desc->normals"));
        for (uint32_t v = 0; v < a.vertex_count; ++v) {
            const float* n = a.normals + 3 * size_t(v);
            if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->normals: vertex %u has a zero normal", v);
        }
        if (a.albedos) {
            OPAL_TRY(check_float3(a.albedos, a.vertex_count, "desc->albedos"));
            for (uint32_t v = 0; v < a.vertex_count; ++v)
                for (int c = 0; c < 3; ++c) {
                    const float albedo = a.albedos[3 * size_t(v) + c];
                    if (albedo < 0.0f || albedo > 1.0f)
                        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ALBEDO,
                                       "desc->albedos: vertex %u channel %d is %g; albedo must be in [0, 1]", v, c,
                                       double(albedo));
                }
        }
        for (uint32_t t = 0; t < a.triangle_count; ++t)
            for (int c = 0; c < 3; ++c) {
                const uint32_t index = a.indices[3 * size_t(t) + c];
                if (index >= a.vertex_count)
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_TRIANGLE_INDEX,
                                   "desc->indices: triangle %u corner %d is %u; it must be < desc->vertex_count %u", t,
                                   c, index, a.vertex_count);
            }
        return OPAL_OK;
}

prt::bake::Mesh to_bake_mesh(const BakeMeshArgs& a) {
    prt::bake::Mesh mesh;
    mesh.positions = a.positions;
    mesh.normals = a.normals;
    mesh.albedos = a.albedos;
    mesh.indices = a.indices;
    mesh.vertex_count = a.vertex_count;
    mesh.triangle_count = a.triangle_count;
    return mesh;
}


}  // namespace opal::capi
