// C ABI of the PrtLighting runtime (opal_prt.h, "runtime: PRT lighting on a backend"): handle
// checks, argument validation, then prt/runtime. Every check runs before anything is created
// or recorded, so a failing call leaves the lighting, the backend and the host's frame as they
// were.
#include "capi/defaults.h"
#include "capi/backend_calls.h"
#include "capi/guard.h"
#include "capi/handles.h"
#include "core/structs.h"
#include "prt/runtime/runtime.h"
#include "prt/sh/sh.h"
#include "rhi/frame_view.h"
#include "rhi/host_resources.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstring>

using namespace opal;
namespace runtime = opal::prt::runtime;
namespace sh = opal::prt::sh;

struct opal_prt_lighting_t {
    opal_backend_t* backend = nullptr;
    core::Owned<runtime::Lighting> impl;
};

namespace {

const capi::HandleKind kLightingHandle = {"opal_prt_lighting",
                                          "opal_prt_lighting_create or opal_prt_lighting_create_from_asset"};

core::Result check_lighting(opal_prt_lighting lighting, const char* argument) {
    return capi::check_handle(lighting, kLightingHandle, argument);
}

core::Result check_order(const core::Context* ctx, uint32_t order, const char* argument) {
    if (order >= uint32_t(sh::kMinOrder) && order <= uint32_t(sh::kMaxOrder)) return OPAL_OK;
    return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "%s is %u; it must be %d..%d",
                      argument, order, sh::kMinOrder, sh::kMaxOrder);
}

// Every value finite; the message names the element (64-bit counts).
core::Result check_finite_array(const core::Context* ctx, const float* values, uint64_t count, const char* argument) {
    for (uint64_t i = 0; i < count; ++i)
        if (!std::isfinite(values[i]))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s[%llu] is not finite (%g)",
                              argument, (unsigned long long)i, double(values[i]));
    return OPAL_OK;
}

core::Result fail_value(const core::Context* ctx, opal_prt_message_id id, const char* format, ...) {
    va_list args;
    va_start(args, format);
    const core::Result result = core::fail_v(ctx, OPAL_ERROR_INVALID_ARGUMENT, id, format, args);
    va_end(args);
    return result;
}

// The CPCA view of the glossy transfer: shape against the mesh, arrays, ids, finite values.
core::Result check_glossy(const core::Context* ctx, const opal_prt_lighting_desc& d) {
    OPAL_TRY(core::check_not_null(ctx, d.normals, "desc->normals"));
    OPAL_TRY(check_finite_array(ctx, d.normals, uint64_t(d.vertex_count) * 3, "desc->normals"));
    for (uint32_t v = 0; v < d.vertex_count; ++v) {
        const float* n = d.normals + 3 * size_t(v);
        if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "desc->normals: vertex %u has a zero normal", v);
    }
    OPAL_TRY(check_order(ctx, d.glossy_order, "desc->glossy_order"));
    if (d.glossy_channels != 1 && d.glossy_channels != 3)
        return fail_value(ctx, OPAL_MESSAGE_PRT_CHANNELS, "desc->glossy_channels is %u; it must be 1 or 3", d.glossy_channels);
    OPAL_TRY(core::check_finite(ctx, d.specular_color, 3, "desc->specular_color"));
    for (int c = 0; c < 3; ++c)
        if (d.specular_color[c] < 0.0f)
            return fail_value(ctx, OPAL_MESSAGE_PRT_SPECULAR_COLOR, "desc->specular_color[%d] is %g; it must be >= 0", c, double(d.specular_color[c]));
    OPAL_TRY(core::check_finite(ctx, d.glossy_band_factors, OPAL_SH_MAX_ORDER, "desc->glossy_band_factors"));
    for (uint32_t l = d.glossy_order; l < OPAL_SH_MAX_ORDER; ++l)
        if (d.glossy_band_factors[l] != 0.0f)
            return fail_value(ctx, OPAL_MESSAGE_PRT_BAND_FACTORS, "desc->glossy_band_factors[%u] is %g; bands from glossy_order %u on must be 0", l,
                              double(d.glossy_band_factors[l]), d.glossy_order);
    const opal_prt_cpca_view& g = *d.glossy;
    if (g.sample_count != d.vertex_count)
        return fail_value(ctx, OPAL_MESSAGE_PRT_GLOSSY_SAMPLE_COUNT, "desc->glossy->sample_count is %u; it must equal desc->vertex_count %u (one matrix "
                          "stack per vertex)", g.sample_count, d.vertex_count);
    const uint64_t dimension = uint64_t(d.glossy_channels) * d.glossy_order * d.glossy_order * d.order * d.order;
    if (g.dimension != dimension)
        return fail_value(ctx, OPAL_MESSAGE_PRT_CPCA_DIMENSION, "desc->glossy->dimension is %u but %u channel(s) x %u^2 rows x %u^2 columns are %llu "
                          "(do desc->order and desc->glossy_order match the bake?)", g.dimension, d.glossy_channels,
                          d.glossy_order, d.order, (unsigned long long)dimension);
    if (g.cluster_count == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "desc->glossy->cluster_count is 0; it must be >= 1");
    if (g.pca_count > g.dimension)
        return fail_value(ctx, OPAL_MESSAGE_PRT_CPCA_PCA_COUNT, "desc->glossy->pca_count is %u; it must be <= dimension %u", g.pca_count, g.dimension);
    OPAL_TRY(core::check_not_null(ctx, g.means, "desc->glossy->means"));
    OPAL_TRY(core::check_not_null(ctx, g.cluster_ids, "desc->glossy->cluster_ids"));
    if (g.pca_count > 0) {
        OPAL_TRY(core::check_not_null(ctx, g.bases, "desc->glossy->bases"));
        OPAL_TRY(core::check_not_null(ctx, g.weights, "desc->glossy->weights"));
    }
    for (uint32_t v = 0; v < g.sample_count; ++v)
        if (g.cluster_ids[v] >= g.cluster_count)
            return fail_value(ctx, OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID, "desc->glossy->cluster_ids[%u] is %u; it must be < cluster_count %u", v,
                              g.cluster_ids[v], g.cluster_count);
    OPAL_TRY(check_finite_array(ctx, g.means, uint64_t(g.cluster_count) * g.dimension, "desc->glossy->means"));
    if (g.pca_count > 0) {
        OPAL_TRY(check_finite_array(ctx, g.bases, uint64_t(g.cluster_count) * g.pca_count * g.dimension,
                                    "desc->glossy->bases"));
        OPAL_TRY(check_finite_array(ctx, g.weights, uint64_t(g.sample_count) * g.pca_count, "desc->glossy->weights"));
    }
    return OPAL_OK;
}

// The host's buffers (opal_prt_host_geometry): handles, layout, and ranges that fit the sizes
// the host stated (GL checks the real sizes and the index values when it wraps the buffers).
core::Result read_host_geometry(const core::Context* ctx, rhi::BackendKind kind, const void* chained,
                                uint32_t vertex_count, runtime::HostGeometry* out) {
    opal_prt_host_geometry g;
    // Version 0.1 of the struct ended before the host resources.
    OPAL_TRY(core::read_struct(ctx, chained, OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY,
                               offsetof(opal_prt_host_geometry, position_resource), "desc's opal_prt_host_geometry", &g));
    const char* what = "host_geometry";
    OPAL_TRY(core::walk_chain(ctx, g.header.next, "host_geometry->header.next", nullptr, 0, nullptr));
    if ((g.position_resource == nullptr) != (g.index_resource == nullptr))
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_MIXED, "%s->%s is NULL but %s is not; give both buffers as host resources or neither", what,
                          g.position_resource ? "index_resource" : "position_resource",
                          g.position_resource ? "position_resource" : "index_resource");
    if (g.position_resource) {
        if (g.position_buffer || g.position_buffer_size || g.index_buffer || g.index_buffer_size)
            return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_MIXED, "%s: with position_resource and index_resource, position_buffer, index_buffer and "
                              "their sizes must be 0", what);
        rhi::HostBufferDesc position, index;
        OPAL_TRY(rhi::read_host_buffer(*ctx, kind, g.position_resource, "host_geometry->position_resource",
                                       rhi::kBufferVertex, &position));
        OPAL_TRY(rhi::read_host_buffer(*ctx, kind, g.index_resource, "host_geometry->index_resource", rhi::kBufferIndex,
                                       &index));
        g.position_buffer = position.handle;
        g.position_buffer_size = position.size;
        g.index_buffer = index.handle;
        g.index_buffer_size = index.size;
    }
    if (g.position_buffer == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s->position_buffer is 0; a GL buffer name or VkBuffer is required", what);
    if (g.index_buffer == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s->index_buffer is 0; a GL buffer name or VkBuffer is required", what);
    if (g.position_stride < 12 || g.position_stride > 2048 || g.position_stride % 4 != 0)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_STRIDE, "%s->position_stride is %u; it must be 12..2048 and a multiple of 4", what,
                          g.position_stride);
    if (g.position_offset % 4 != 0)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT, "%s->position_offset is %llu; it must be a multiple of 4", what,
                          (unsigned long long)g.position_offset);
    OPAL_TRY(core::check_enum(ctx, g.index_type, 2, "host_geometry->index_type"));
    const uint64_t index_bytes = g.index_type == OPAL_PRT_INDEX_TYPE_UINT16 ? 2 : 4;
    if (g.index_offset % index_bytes != 0)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT, "%s->index_offset is %llu; it must be a multiple of the %llu-byte index size", what,
                          (unsigned long long)g.index_offset, (unsigned long long)index_bytes);
    if (g.index_count == 0 || g.index_count % 3 != 0)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_COUNT, "%s->index_count is %u; it must be > 0 and a multiple of 3 (a triangle list)", what,
                          g.index_count);
    if (g.index_type == OPAL_PRT_INDEX_TYPE_UINT16 && vertex_count > 65536)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_TYPE, "%s->index_type is UINT16 but desc->vertex_count %u needs 32-bit indices", what,
                          vertex_count);
    if (g.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "%s->reserved is %u; it must be 0", what, g.reserved);
    // Ranges against the stated sizes (64-bit sums: offsets up to 2^63 cannot wrap here).
    const uint64_t kLimit = uint64_t(1) << 62;
    if (g.position_offset > kLimit || g.index_offset > kLimit)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "%s: offsets %llu / %llu are beyond any buffer", what,
                          (unsigned long long)g.position_offset, (unsigned long long)g.index_offset);
    const uint64_t vertex_end = g.position_offset + uint64_t(vertex_count - 1) * g.position_stride + 12;
    if (g.position_buffer_size != 0 && vertex_end > g.position_buffer_size)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "%s: %u vertices at offset %llu, stride %u end at byte %llu, past position_buffer_size "
                          "%llu", what, vertex_count, (unsigned long long)g.position_offset, g.position_stride,
                          (unsigned long long)vertex_end, (unsigned long long)g.position_buffer_size);
    const uint64_t index_end = g.index_offset + uint64_t(g.index_count) * index_bytes;
    if (g.index_buffer_size != 0 && index_end > g.index_buffer_size)
        return fail_value(ctx, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "%s: %u indices at offset %llu end at byte %llu, past index_buffer_size %llu", what,
                          g.index_count, (unsigned long long)g.index_offset, (unsigned long long)index_end,
                          (unsigned long long)g.index_buffer_size);
    out->position_buffer = g.position_buffer;
    out->position_buffer_size = g.position_buffer_size;
    out->position_offset = g.position_offset;
    out->position_stride = g.position_stride;
    out->index_buffer = g.index_buffer;
    out->index_buffer_size = g.index_buffer_size;
    out->index_offset = g.index_offset;
    out->index_count = g.index_count;
    out->index_type = g.index_type == OPAL_PRT_INDEX_TYPE_UINT16 ? rhi::IndexType::Uint16 : rhi::IndexType::Uint32;
    return OPAL_OK;
}

// `host_geometry`: positions, indices and triangle_count come from the host's buffers instead.
core::Result check_mesh(const core::Context* ctx, const opal_prt_lighting_desc& d, bool host_geometry) {
    if (!host_geometry) {
        OPAL_TRY(core::check_not_null(ctx, d.positions, "desc->positions"));
        OPAL_TRY(core::check_not_null(ctx, d.indices, "desc->indices"));
    }
    const bool diffuse = d.transfer != nullptr || d.glossy == nullptr;
    if (diffuse) OPAL_TRY(core::check_not_null(ctx, d.transfer, "desc->transfer"));
    if (d.vertex_count == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->vertex_count is 0; it must be > 0");
    if (!host_geometry && d.triangle_count == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "desc->triangle_count is 0; it must be > 0");
    if (!host_geometry && uint64_t(d.triangle_count) * 3 > UINT32_MAX)
        return fail_value(ctx, OPAL_MESSAGE_PRT_TOO_MANY_TRIANGLES, "desc->triangle_count is %u; at most %u triangles fit one draw", d.triangle_count,
                          UINT32_MAX / 3);
    OPAL_TRY(check_order(ctx, d.order, "desc->order"));
    if (diffuse) {
        if (d.channels != 1 && d.channels != 3)
            return fail_value(ctx, OPAL_MESSAGE_PRT_CHANNELS, "desc->channels is %u; it must be 1 or 3", d.channels);
        const uint64_t need = uint64_t(d.vertex_count) * d.channels * d.order * d.order;
        if (d.transfer_count != need)
            return fail_value(ctx, OPAL_MESSAGE_PRT_TRANSFER_COUNT, "desc->transfer_count is %llu but %u vertices x %u channel(s) x order %u^2 are %llu "
                              "floats (is desc->order the order the transfer was baked at?)",
                              (unsigned long long)d.transfer_count, d.vertex_count, d.channels, d.order,
                              (unsigned long long)need);
        OPAL_TRY(check_finite_array(ctx, d.transfer, need, "desc->transfer"));
    } else if (d.transfer_count != 0 || d.channels != 0) {
        return fail_value(ctx, OPAL_MESSAGE_PRT_UNUSED_FIELDS, "desc->transfer is NULL (glossy only) but desc->transfer_count is %llu and "
                          "desc->channels %u; both must be 0", (unsigned long long)d.transfer_count, d.channels);
    }
    if (!host_geometry) OPAL_TRY(check_finite_array(ctx, d.positions, uint64_t(d.vertex_count) * 3, "desc->positions"));
    if (d.albedos) {
        OPAL_TRY(check_finite_array(ctx, d.albedos, uint64_t(d.vertex_count) * 3, "desc->albedos"));
        for (uint64_t i = 0; i < uint64_t(d.vertex_count) * 3; ++i)
            if (d.albedos[i] < 0.0f)
                return fail_value(ctx, OPAL_MESSAGE_PRT_ALBEDO, "desc->albedos: vertex %llu channel %d is %g; it must be >= 0",
                                  (unsigned long long)(i / 3), int(i % 3), double(d.albedos[i]));
    }
    for (uint64_t t = 0; !host_geometry && t < d.triangle_count; ++t)
        for (int c = 0; c < 3; ++c) {
            const uint32_t index = d.indices[3 * t + c];
            if (index >= d.vertex_count)
                return fail_value(ctx, OPAL_MESSAGE_PRT_TRIANGLE_INDEX, "desc->indices: triangle %llu corner %d is %u; it must be < desc->vertex_count %u",
                                  (unsigned long long)t, c, index, d.vertex_count);
        }
    if (d.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved is %u; it must be 0", d.reserved);
    if (d.glossy) return check_glossy(ctx, d);
    bool glossy_fields = d.glossy_order != 0 || d.glossy_channels != 0;
    for (float x : d.specular_color) glossy_fields = glossy_fields || x != 0.0f;
    for (float x : d.glossy_band_factors) glossy_fields = glossy_fields || x != 0.0f;
    if (glossy_fields)
        return fail_value(ctx, OPAL_MESSAGE_PRT_UNUSED_FIELDS, "desc->glossy is NULL but desc->glossy_order (%u), glossy_channels (%u), "
                          "specular_color or glossy_band_factors are set; they must be 0", d.glossy_order,
                          d.glossy_channels);
    return OPAL_OK;
}

// The model matrix: finite, last row (0, 0, 0, 1), upper 3x3 a rotation times a positive
// per-axis scale. Writes the normalised rotation (column-major).
core::Result read_model(const core::Context* ctx, const float values[16], core::Mat4* model, double rotation[9]) {
    OPAL_TRY(core::check_finite(ctx, values, 16, "desc->model"));
    *model = core::mat4_from(values);
    const float* m = model->m;
    if (m[3] != 0.0f || m[7] != 0.0f || m[11] != 0.0f || m[15] != 1.0f)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_MODEL_NOT_AFFINE,
                          "desc->model's last row is (%g, %g, %g, %g); it must be (0, 0, 0, 1) (an affine transform)",
                          double(m[3]), double(m[7]), double(m[11]), double(m[15]));
    for (int c = 0; c < 3; ++c) {
        const double x = m[c * 4], y = m[c * 4 + 1], z = m[c * 4 + 2];
        const double length = std::sqrt(x * x + y * y + z * z);
        if (!(length > 0.0))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE,
                              "desc->model's column %d is zero; the upper 3x3 must be a rotation times a positive scale",
                              c);
        rotation[c * 3] = x / length;
        rotation[c * 3 + 1] = y / length;
        rotation[c * 3 + 2] = z / length;
    }
    double worst = 0;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += rotation[a * 3 + k] * rotation[b * 3 + k];
            worst = std::fmax(worst, std::fabs(dot - (a == b ? 1.0 : 0.0)));
        }
    const double* r = rotation;
    const double det = r[0] * (r[4] * r[8] - r[7] * r[5]) - r[3] * (r[1] * r[8] - r[7] * r[2]) +
                       r[6] * (r[1] * r[5] - r[4] * r[2]);
    if (worst > 1e-3 || std::fabs(det - 1.0) > 1e-3)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE,
                          "desc->model's upper 3x3 is not a rotation times a positive per-axis scale (normalised "
                          "columns off orthonormal by %g, determinant %g): shear and mirroring cannot rotate SH",
                          worst, det);
    return OPAL_OK;
}

// Stores a projected or given RGB light (3 * order^2 floats at `order`).
void store_light(opal_prt_lighting lighting, uint32_t order, const float* coefficients) {
    double light[3 * sh::kMaxCoefficients];
    const uint32_t n = 3 * order * order;
    for (uint32_t i = 0; i < n; ++i) light[i] = coefficients[i];
    lighting->impl->set_world_light(int(order), light);
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_prt_lighting_create(opal_backend backend, const opal_prt_lighting_desc* desc,
                                              opal_prt_lighting* out) {
    return capi::guarded("opal_prt_lighting_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_backend(backend, "backend"));
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_prt_lighting_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(opal_prt_lighting_desc),
                                   "desc", &d));
        const uint32_t allowed[1] = {OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY};
        const void* chained[1] = {nullptr};
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", allowed, 1, chained));
        OPAL_TRY(check_mesh(ctx, d, chained[0] != nullptr));
        runtime::HostGeometry host;
        if (chained[0]) OPAL_TRY(read_host_geometry(ctx, backend->device->kind(), chained[0], d.vertex_count, &host));

        rhi::Device& device = *backend->device;
        rhi::HostCallScope scope(device);
        return capi::create_handle(context.allocator(), ctx, kLightingHandle, backend, out,
                                   [&](opal_prt_lighting_t& lighting) -> core::Result {
            lighting.backend = backend;
            lighting.impl = core::make_owned<runtime::Lighting>(context.allocator(), context, device);
            if (!lighting.impl)
                return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                                  "out of host memory for the PRT lighting object");
            runtime::LightingMesh mesh;
            mesh.positions = d.positions;
            mesh.normals = d.normals;
            mesh.glossy = d.glossy;
            mesh.glossy_order = int(d.glossy_order);
            mesh.glossy_channels = int(d.glossy_channels);
            bool default_color = true, default_bands = true;
            for (float x : d.specular_color) default_color = default_color && x == 0.0f;
            for (float x : d.glossy_band_factors) default_bands = default_bands && x == 0.0f;
            for (int c = 0; c < 3; ++c) mesh.specular_color[c] = default_color ? 1.0f : d.specular_color[c];
            for (int l = 0; l < OPAL_SH_MAX_ORDER; ++l) mesh.band_factors[l] = default_bands ? 1.0f : d.glossy_band_factors[l];
            mesh.indices = d.indices;
            if (chained[0]) {
                mesh.positions = nullptr;
                mesh.indices = nullptr;
                mesh.host = &host;
            }
            mesh.transfer = d.transfer;
            mesh.albedos = d.albedos;
            mesh.vertex_count = d.vertex_count;
            mesh.triangle_count = d.triangle_count;
            mesh.order = int(d.order);
            mesh.channels = int(d.channels);
            return lighting.impl->upload(mesh);
        });
    });
}

OPAL_API opal_result opal_prt_lighting_destroy(opal_prt_lighting lighting) {
    return capi::guarded("opal_prt_lighting_destroy", [&]() -> opal_result {
        OPAL_TRY(check_lighting(lighting, "lighting"));
        capi::destroy_backend_object(lighting);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_lighting_set_sh(opal_prt_lighting lighting, uint32_t order, const float* coefficients,
                                              uint32_t count) {
    return capi::guarded("opal_prt_lighting_set_sh", [&]() -> opal_result {
        OPAL_TRY(check_lighting(lighting, "lighting"));
        const core::Context* ctx = &lighting->backend->context->core;
        OPAL_TRY(check_order(ctx, order, "order"));
        OPAL_TRY(core::check_not_null(ctx, coefficients, "coefficients"));
        const uint32_t need = 3 * order * order;
        if (count < need)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                              "count is %u but RGB coefficients of order %u are %u floats", count, order, need);
        OPAL_TRY(core::check_finite(ctx, coefficients, need, "coefficients"));
        store_light(lighting, order, coefficients);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_lighting_set_equirect(opal_prt_lighting lighting, const opal_sh_equirect_desc* desc) {
    return capi::guarded("opal_prt_lighting_set_equirect", [&]() -> opal_result {
        OPAL_TRY(check_lighting(lighting, "lighting"));
        const core::Context* ctx = &lighting->backend->context->core;
        opal_sh_equirect_desc copy;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(opal_sh_equirect_desc),
                                   "desc", &copy));
        if (copy.order == 0) copy.order = uint32_t(lighting->impl->order());
        OPAL_TRY(check_order(ctx, copy.order, "desc->order"));
        copy.header.size = sizeof(copy);
        float light[3 * sh::kMaxCoefficients];
        OPAL_TRY(opal_sh_project_equirect(&copy, light, 3 * sh::kMaxCoefficients));
        store_light(lighting, copy.order, light);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_lighting_set_cubemap(opal_prt_lighting lighting, const opal_sh_cubemap_desc* desc) {
    return capi::guarded("opal_prt_lighting_set_cubemap", [&]() -> opal_result {
        OPAL_TRY(check_lighting(lighting, "lighting"));
        const core::Context* ctx = &lighting->backend->context->core;
        opal_sh_cubemap_desc copy;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC, sizeof(opal_sh_cubemap_desc),
                                   "desc", &copy));
        if (copy.order == 0) copy.order = uint32_t(lighting->impl->order());
        OPAL_TRY(check_order(ctx, copy.order, "desc->order"));
        copy.header.size = sizeof(copy);
        float light[3 * sh::kMaxCoefficients];
        OPAL_TRY(opal_sh_project_cubemap(&copy, light, 3 * sh::kMaxCoefficients));
        store_light(lighting, copy.order, light);
        return OPAL_OK;
    });
}

OPAL_DEFINE_DEFAULTS(opal_prt_render_desc_defaults, opal_prt_render_desc, OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC,
                     sizeof(opal_prt_render_desc), [](opal_prt_render_desc& d) {
                         const core::Mat4 identity = core::mat4_identity();
                         std::memcpy(d.model, identity.m, sizeof(d.model));
                         d.exposure = 1.0f;
                     })

OPAL_API opal_result opal_prt_lighting_render(opal_prt_lighting lighting, const opal_frame_desc* frame,
                                              const opal_prt_render_desc* desc) {
    return capi::guarded("opal_prt_lighting_render", [&]() -> opal_result {
        OPAL_TRY(check_lighting(lighting, "lighting"));
        opal_backend_t* backend = lighting->backend;
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_prt_render_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC, sizeof(opal_prt_render_desc), "desc",
                                   &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        core::Mat4 model;
        double rotation[9];
        OPAL_TRY(read_model(ctx, d.model, &model, rotation));
        OPAL_TRY(core::check_finite(ctx, &d.exposure, 1, "desc->exposure"));
        if (d.exposure < 0.0f)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_EXPOSURE,
                              "desc->exposure is %g; it must be >= 0 (0 = the default 1)", double(d.exposure));
        if (d.reserved != 0)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved must be 0");
        const float exposure = d.exposure == 0.0f ? 1.0f : d.exposure;

        rhi::Device& device = *backend->device;
        opal_frame_desc frame_copy;
        rhi::FrameView view;
        OPAL_TRY(rhi::validate_frame_desc(context, device.kind(), frame, &frame_copy, &view));
        if (!lighting->impl->has_light())
            return core::fail(ctx, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_PRT_NO_LIGHT,
                              "opal_prt_lighting_render: no lighting set yet; call opal_prt_lighting_set_sh, "
                              "_set_equirect or _set_cubemap first");
        return capi::record_frame(backend, frame_copy, view, "opal_prt_lighting_render", [&](const rhi::FrameView& v) {
            return lighting->impl->render(v, model, rotation, exposure);
        });
    });
}

}  // extern "C"
