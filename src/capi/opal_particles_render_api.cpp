// C ABI of ParticleFX rendering (opal_particles.h, RENDERING): handle checks, argument
// validation, then particles/render. Every check runs before anything is created or recorded,
// so a failing call leaves the renderer, the backend and the host's frame as they were.
#include "capi/defaults.h"
#include "capi/backend_calls.h"
#include "capi/guard.h"
#include "capi/handles.h"
#include "core/structs.h"
#include "particles/render/renderer.h"
#include "rhi/frame_view.h"
#include "rhi/host_resources.h"

#include <opal/opal_particles.h>

#include <cmath>
#include <cstddef>
#include <cstdarg>

using namespace opal;
namespace render = opal::particles::render;

struct opal_particle_renderer_t {
    opal_backend_t* backend = nullptr;
    uint32_t max_particles = 0;
    core::Owned<render::Renderer> impl;
};

namespace {

constexpr float kDefaultMinTemperature = 1000.0f;
constexpr float kDefaultMaxTemperature = 3500.0f;

const capi::HandleKind kRendererHandle = {"opal_particle_renderer", "opal_particle_renderer_create"};

core::Result check_renderer(opal_particle_renderer renderer, const char* argument) {
    return capi::check_handle(renderer, kRendererHandle, argument);
}

// `id`: the opal_particle_message_id of the failure.
core::Result fail_value(const core::Context* ctx, uint32_t id, const char* format, ...) {
    va_list args;
    va_start(args, format);
    const core::Result result = core::fail_v(ctx, OPAL_ERROR_INVALID_ARGUMENT, id, format, args);
    va_end(args);
    return result;
}

// `count` elements of a required array, each finite and in [low, high] (open ends where
// `low_open`): the message names the element, e.g. "desc->radius[3]", and has the id `low_id`
// for a value below the range, `high_id` for one above it.
core::Result check_array(const core::Context* ctx, const float* values, uint32_t count, const char* name, float low,
                         bool low_open, uint32_t low_id, float high, uint32_t high_id) {
    if (!values)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "desc->%s must not be NULL when desc->count is %u", name, count);
    for (uint32_t i = 0; i < count; ++i) {
        const float x = values[i];
        if (!std::isfinite(x))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "desc->%s[%u] is not finite (%g)",
                              name, i, double(x));
        if (low_open ? !(x > low) : !(x >= low))
            return fail_value(ctx, low_id, "desc->%s[%u] is %g; it must be %s %g", name, i, double(x),
                              low_open ? ">" : ">=", double(low));
        if (x > high)
            return fail_value(ctx, high_id, "desc->%s[%u] is %g; it must be <= %g", name, i, double(x), double(high));
    }
    return OPAL_OK;
}

core::Result check_nonnegative(const core::Context* ctx, const float* values, uint32_t count, uint32_t id,
                               const char* name) {
    OPAL_TRY(core::check_finite(ctx, values, count, name));
    for (uint32_t i = 0; i < count; ++i)
        if (values[i] < 0.0f) return fail_value(ctx, id, "%s[%u] is %g; it must be >= 0", name, i, double(values[i]));
    return OPAL_OK;
}

core::Result read_batch(const core::Context* ctx, const opal_particle_draw_desc* desc, uint32_t max_particles,
                        render::Batch* out) {
    opal_particle_draw_desc d;
    // resolution_divisor and reserved2 were appended: a desc that ends before them is valid
    // and draws at full resolution (read_struct zeroes what the host's size leaves out).
    OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_DRAW_DESC,
                               offsetof(opal_particle_draw_desc, resolution_divisor), "desc", &d));
    OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
    OPAL_TRY(core::check_enum(ctx, d.kind, 3, "desc->kind"));
    OPAL_TRY(core::check_enum(ctx, d.billboard_mode, 4, "desc->billboard_mode"));
    OPAL_TRY(core::check_enum(ctx, d.density_profile, 3, "desc->density_profile"));
    OPAL_TRY(core::check_enum(ctx, d.phase_function, 2, "desc->phase_function"));
    OPAL_TRY(core::check_finite(ctx, &d.phase_g, 1, "desc->phase_g"));
    if (!(d.phase_g > -1.0f && d.phase_g < 1.0f))
        return fail_value(ctx, OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "desc->phase_g is %g; it must be in (-1, 1)",
                          double(d.phase_g));
    if (d.count > max_particles)
        return fail_value(ctx, OPAL_MESSAGE_PARTICLE_BATCH_TOO_LARGE,
                          "desc->count is %u; this renderer was made for at most %u particles", d.count, max_particles);
    OPAL_TRY(core::check_finite(ctx, d.light_direction, 3, "desc->light_direction"));
    OPAL_TRY(
        check_nonnegative(ctx, d.light_irradiance, 3, OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE, "desc->light_irradiance"));
    OPAL_TRY(
        check_nonnegative(ctx, d.ambient_radiance, 3, OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE, "desc->ambient_radiance"));
    const double length = std::sqrt(double(d.light_direction[0]) * d.light_direction[0] +
                                    double(d.light_direction[1]) * d.light_direction[1] +
                                    double(d.light_direction[2]) * d.light_direction[2]);
    const bool lit = d.light_irradiance[0] != 0.0f || d.light_irradiance[1] != 0.0f || d.light_irradiance[2] != 0.0f;
    if (lit && length == 0.0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_LIGHT_DIRECTION_ZERO,
                          "desc->light_direction is zero but desc->light_irradiance is not");
    OPAL_TRY(
        check_nonnegative(ctx, &d.emission_scale, 1, OPAL_MESSAGE_PARTICLE_EMISSION_NEGATIVE, "desc->emission_scale"));
    OPAL_TRY(check_nonnegative(ctx, &d.soft_distance, 1, OPAL_MESSAGE_PARTICLE_SOFT_DISTANCE_NEGATIVE,
                               "desc->soft_distance"));
    if (d.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved must be 0");
    if (d.resolution_divisor != 0 && d.resolution_divisor != 1 && d.resolution_divisor != 2 &&
        d.resolution_divisor != 4)
        return fail_value(ctx, OPAL_MESSAGE_PARTICLE_RESOLUTION_DIVISOR_INVALID,
                          "desc->resolution_divisor is %u; it must be 0 or 1 (full resolution), 2 or 4",
                          d.resolution_divisor);
    if (d.reserved2 != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved2 must be 0");
    // Detail and heat (appended after reserved2; zero for an older desc).
    OPAL_TRY(core::check_enum(ctx, d.detail_mode, 2, "desc->detail_mode"));
    const float detail_values[5] = {d.detail_opacity, d.detail_temperature, d.detail_time, d.detail_size, d.heat_weight};
    const char* detail_names[5] = {"desc->detail_opacity", "desc->detail_temperature", "desc->detail_time",
                                   "desc->detail_size", "desc->heat_weight"};
    for (int k = 0; k < 5; ++k) OPAL_TRY(core::check_finite(ctx, &detail_values[k], 1, detail_names[k]));
    if (!(d.detail_opacity >= 0.0f && d.detail_opacity <= 1.0f))
        return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_OPACITY_OUT_OF_RANGE,
                          "desc->detail_opacity is %g; it must be in [0, 1]", double(d.detail_opacity));
    OPAL_TRY(
        check_nonnegative(ctx, &d.detail_size, 1, OPAL_MESSAGE_PARTICLE_DETAIL_SIZE_NEGATIVE, "desc->detail_size"));
    OPAL_TRY(
        check_nonnegative(ctx, &d.heat_weight, 1, OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NEGATIVE, "desc->heat_weight"));
    if (d.kind == OPAL_PARTICLE_KIND_SCATTERING && d.heat_weight != 0.0f)
        return fail_value(ctx, OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NOT_ZERO,
                          "desc->heat_weight is %g; only FIRE and HEAT batches write heat (it must be 0 for "
                          "SCATTERING)",
                          double(d.heat_weight));

    const uint32_t n = d.count;
    if (n > 0) {
        const float kMax = 3.0e38f;
        const uint32_t large = OPAL_MESSAGE_PARTICLE_VALUE_TOO_LARGE;
        OPAL_TRY(check_array(ctx, d.position_x, n, "position_x", -kMax, false, large, kMax, large));
        OPAL_TRY(check_array(ctx, d.position_y, n, "position_y", -kMax, false, large, kMax, large));
        OPAL_TRY(check_array(ctx, d.position_z, n, "position_z", -kMax, false, large, kMax, large));
        OPAL_TRY(check_array(ctx, d.radius, n, "radius", 0.0f, true, OPAL_MESSAGE_PARTICLE_RADIUS_NOT_POSITIVE, kMax,
                             large));
        OPAL_TRY(check_array(ctx, d.extinction, n, "extinction", 0.0f, false, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE,
                             kMax, large));
        if (d.kind == OPAL_PARTICLE_KIND_SCATTERING)
            OPAL_TRY(check_array(ctx, d.albedo, n, "albedo", 0.0f, false, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE,
                                 1.0f, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE));
        if (d.kind == OPAL_PARTICLE_KIND_FIRE)
            OPAL_TRY(check_array(ctx, d.temperature, n, "temperature", -kMax, false, large, kMax, large));
        if (d.detail_phase)
            OPAL_TRY(check_array(ctx, d.detail_phase, n, "detail_phase", -kMax, false, large, kMax, large));
    }
    render::Batch& b = *out;
    b.count = n;
    b.kind = opal_particle_kind(d.kind);
    b.mode = opal_particle_billboard_mode(d.billboard_mode);
    b.profile = opal_particle_density_profile(d.density_profile);
    b.phase = opal_particle_phase_function(d.phase_function);
    b.phase_g = d.phase_g;
    b.position[0] = d.position_x;
    b.position[1] = d.position_y;
    b.position[2] = d.position_z;
    b.radius = d.radius;
    b.extinction = d.extinction;
    b.albedo = d.kind == OPAL_PARTICLE_KIND_SCATTERING ? d.albedo : nullptr;
    b.temperature = d.kind == OPAL_PARTICLE_KIND_FIRE ? d.temperature : nullptr;
    for (int k = 0; k < 3; ++k) {
        b.light_direction[k] = length > 0 ? float(d.light_direction[k] / length) : 0.0f;
        b.light_irradiance[k] = d.light_irradiance[k];
        b.ambient_radiance[k] = d.ambient_radiance[k];
    }
    b.emission_scale = d.emission_scale == 0.0f ? 1.0f : d.emission_scale;
    b.soft_distance = d.soft_distance;
    b.divisor = d.resolution_divisor > 1 ? d.resolution_divisor : 1;
    b.detail = d.detail_mode == OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    b.detail_opacity = d.detail_opacity;
    b.detail_temperature = d.detail_temperature;
    // Reduced in double to [0, 8) loops, exactly (a float uniform of a large time would lose the
    // fraction); the shader takes the fraction of what is left.
    b.detail_time = float(double(d.detail_time) - 8.0 * std::floor(double(d.detail_time) / 8.0));
    if (!(b.detail_time < 8.0f)) b.detail_time = 0.0f;  // just below 8 loops, rounded up
    b.detail_size = d.detail_size == 0.0f ? 0.5f : d.detail_size;
    b.heat_weight = d.kind == OPAL_PARTICLE_KIND_HEAT && d.heat_weight == 0.0f ? 1.0f : d.heat_weight;
    b.detail_phase = n > 0 ? d.detail_phase : nullptr;
    return OPAL_OK;
}

// Imports the host's texture (the backend checks the rest) and makes it the detail volume.
core::Result import_detail_texture(opal_particle_renderer renderer, const rhi::HostTextureDesc& host) {
    opal_backend_t* backend = renderer->backend;
    if (backend->in_frame)
        return core::fail(&backend->context->core, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_PARTICLE_DETAIL_SET_IN_FRAME,
                          "opal_particle_renderer_set_detail_texture called while this backend is inside a frame");
    rhi::Device& device = *backend->device;
    rhi::HostCallScope scope(device);
    core::Owned<rhi::Texture> texture;
    OPAL_TRY(device.import_texture(host, &texture));
    renderer->impl->set_detail_texture(std::move(texture));
    return OPAL_OK;
}

}  // namespace

extern "C" {

OPAL_DEFINE_DEFAULTS(opal_particle_draw_desc_defaults, opal_particle_draw_desc, OPAL_STRUCTURE_TYPE_PARTICLE_DRAW_DESC,
                     sizeof(opal_particle_draw_desc), capi::NoDefaults())

OPAL_DEFINE_DEFAULTS(opal_particle_detail_volume_desc_defaults, opal_particle_detail_volume_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_VOLUME_DESC, sizeof(opal_particle_detail_volume_desc),
                     capi::NoDefaults())

// Version 0.1 of the struct ended before `texture`.
OPAL_DEFINE_DEFAULTS(opal_particle_detail_texture_desc_defaults, opal_particle_detail_texture_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_TEXTURE_DESC, offsetof(opal_particle_detail_texture_desc, texture),
                     capi::NoDefaults())

OPAL_DEFINE_DEFAULTS(opal_particle_heat_shimmer_desc_defaults, opal_particle_heat_shimmer_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_HEAT_SHIMMER_DESC, sizeof(opal_particle_heat_shimmer_desc),
                     [](opal_particle_heat_shimmer_desc& d) { d.strength = 4.0f; })

OPAL_API opal_result opal_particle_renderer_create(opal_backend backend, const opal_particle_renderer_desc* desc,
                                                   opal_particle_renderer* out) {
    return capi::guarded("opal_particle_renderer_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_backend(backend, "backend"));
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_particle_renderer_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC,
                                   sizeof(opal_particle_renderer_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        if (d.max_particles > OPAL_PARTICLE_RENDER_MAX_PARTICLES)
            return fail_value(ctx, OPAL_MESSAGE_PARTICLE_MAX_PARTICLES_OUT_OF_RANGE,
                              "desc->max_particles is %u; it must be at most %u (0 = the maximum)", d.max_particles,
                              OPAL_PARTICLE_RENDER_MAX_PARTICLES);
        if (d.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved must be 0");
        // The fire table: opal_particle_blackbody_table checks the range, the scale and the
        // reference temperature with its own rules (its messages name its desc's fields).
        opal_particle_blackbody_table_desc table = {};
        table.header = {OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC, sizeof(table), nullptr};
        table.scale = d.blackbody_scale;
        table.texel_count = OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS;
        const bool default_range = d.min_temperature == 0.0f && d.max_temperature == 0.0f;
        table.min_temperature = default_range ? kDefaultMinTemperature : d.min_temperature;
        table.max_temperature = default_range ? kDefaultMaxTemperature : d.max_temperature;
        table.reference_temperature = d.reference_temperature;
        core::Vector<float> texels(&context.allocator());
        texels.resize(size_t(OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS) * 3);
        if (opal_particle_blackbody_table(&table, texels.data(), uint32_t(texels.size())) != OPAL_OK)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, uint32_t(opal_get_last_message_id()),
                              "desc: the black-body table (blackbody_scale, min/max/reference_temperature) is "
                              "invalid: %s",
                              opal_get_last_error_message());

        rhi::Device& device = *backend->device;
        rhi::HostCallScope scope(device);
        return capi::create_handle(context.allocator(), ctx, kRendererHandle, backend, out,
                                   [&](opal_particle_renderer_t& renderer) -> core::Result {
            renderer.backend = backend;
            renderer.max_particles = d.max_particles == 0 ? OPAL_PARTICLE_RENDER_MAX_PARTICLES : d.max_particles;
            renderer.impl = core::make_owned<render::Renderer>(context.allocator(), context, device);
            if (!renderer.impl)
                return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                                  "out of host memory for the particle renderer");
            return renderer.impl->create(renderer.max_particles, texels.data(), OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS,
                                         table.min_temperature, table.max_temperature);
        });
    });
}

OPAL_API opal_result opal_particle_renderer_destroy(opal_particle_renderer renderer) {
    return capi::guarded("opal_particle_renderer_destroy", [&]() -> opal_result {
        OPAL_TRY(check_renderer(renderer, "renderer"));
        capi::destroy_backend_object(renderer);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_renderer_render(opal_particle_renderer renderer, const opal_frame_desc* frame,
                                                   const opal_particle_draw_desc* desc) {
    return capi::guarded("opal_particle_renderer_render", [&]() -> opal_result {
        OPAL_TRY(check_renderer(renderer, "renderer"));
        opal_backend_t* backend = renderer->backend;
        core::Context& context = backend->context->core;
        render::Batch batch;
        OPAL_TRY(read_batch(&context, desc, renderer->max_particles, &batch));
        rhi::Device& device = *backend->device;
        opal_frame_desc frame_copy;
        rhi::FrameView view;
        OPAL_TRY(rhi::validate_frame_desc(context, device.kind(), frame, &frame_copy, &view));
        return capi::record_frame(backend, frame_copy, view, "opal_particle_renderer_render",
                                  [&](const rhi::FrameView& v) { return renderer->impl->render(v, batch); });
    });
}

OPAL_API opal_result opal_particle_renderer_set_detail_volume(opal_particle_renderer renderer,
                                                              const opal_particle_detail_volume_desc* desc) {
    return capi::guarded("opal_particle_renderer_set_detail_volume", [&]() -> opal_result {
        OPAL_TRY(check_renderer(renderer, "renderer"));
        opal_backend_t* backend = renderer->backend;
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_particle_detail_volume_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_VOLUME_DESC,
                                   sizeof(opal_particle_detail_volume_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        if (d.width == 0 && d.height == 0 && d.depth == 0) {
            d.width = OPAL_PARTICLE_DETAIL_PROCEDURAL_WIDTH;
            d.height = OPAL_PARTICLE_DETAIL_PROCEDURAL_HEIGHT;
            d.depth = OPAL_PARTICLE_DETAIL_PROCEDURAL_DEPTH;
        }
        const uint32_t sizes[3] = {d.width, d.height, d.depth};
        const char* size_names[3] = {"width", "height", "depth"};
        for (int k = 0; k < 3; ++k)
            if (sizes[k] < 1 || sizes[k] > OPAL_PARTICLE_DETAIL_MAX_SIZE)
                return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_VOLUME_SIZE_OUT_OF_RANGE,
                                  "desc->%s is %u; it must be in 1..%u (all three 0: the procedural size)",
                                  size_names[k], sizes[k], OPAL_PARTICLE_DETAIL_MAX_SIZE);
        uint32_t channels = 1;
        if (d.texels) {
            channels = d.channels;
            if (channels != 1 && channels != 3)
                return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_CHANNELS_INVALID,
                                  "desc->channels is %u; it must be 1 (v) or 3 (v, heat x, heat y)", channels);
            if (d.frames_x > d.depth)
                return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_FRAMES_X_TOO_LARGE,
                                  "desc->frames_x is %u; a flipbook has at most depth (%u) frames across", d.frames_x,
                                  d.depth);
            const uint64_t frames = d.frames_x == 0 ? d.depth : uint64_t(d.frames_x) * ((d.depth + d.frames_x - 1) / d.frames_x);
            const uint64_t needed = uint64_t(d.width) * d.height * channels * frames;
            if (d.value_count < needed)
                return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_COUNT_TOO_SMALL,
                                  "desc->value_count is %u; %ux%u texels of %u channel(s) in %llu frame(s) need %llu "
                                  "floats",
                                  d.value_count, d.width, d.height, channels, static_cast<unsigned long long>(frames),
                                  static_cast<unsigned long long>(needed));
            for (uint64_t i = 0; i < needed; ++i) {
                const float x = d.texels[i];
                if (!std::isfinite(x))
                    return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                      "desc->texels[%llu] is not finite (%g)", static_cast<unsigned long long>(i), double(x));
                if (std::fabs(x) > 65504.0f)
                    return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_TEXEL_OUT_OF_RANGE,
                                      "desc->texels[%llu] is %g; values must be within the half-float range "
                                      "+/-65504",
                                      static_cast<unsigned long long>(i), double(x));
                if (i % channels == 0 && x < 0.0f)
                    return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_NEGATIVE,
                                      "desc->texels[%llu] is %g; the detail value v must be >= 0",
                                      static_cast<unsigned long long>(i), double(x));
            }
        }
        if (backend->in_frame)
            return core::fail(ctx, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_PARTICLE_DETAIL_SET_IN_FRAME,
                              "opal_particle_renderer_set_detail_volume called while this backend is inside a frame");
        rhi::HostCallScope scope(*backend->device);
        return renderer->impl->set_detail_volume(d.width, d.height, d.depth, d.seed, d.texels, channels, d.frames_x);
    });
}

OPAL_API opal_result opal_particle_renderer_set_detail_texture(opal_particle_renderer renderer,
                                                               const opal_particle_detail_texture_desc* desc) {
    return capi::guarded("opal_particle_renderer_set_detail_texture", [&]() -> opal_result {
        OPAL_TRY(check_renderer(renderer, "renderer"));
        opal_backend_t* backend = renderer->backend;
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_particle_detail_texture_desc d;
        // Version 0.1 of the struct ended before `texture`.
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_TEXTURE_DESC,
                                   offsetof(opal_particle_detail_texture_desc, texture), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        if (d.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved must be 0");
        rhi::Device& device = *backend->device;
        const rhi::BackendKind kind = device.kind();
        rhi::HostTextureDesc host;
        if (d.texture) {
            if (d.gl_texture || d.vk_image || d.vk_image_view || d.vk_format || d.vk_layout || d.width || d.height ||
                d.depth)
                return fail_value(ctx, OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_AMBIGUOUS,
                                  "desc->texture is given, so desc's other fields (gl_texture, vk_*, width, "
                                  "height, depth) must be 0");
            OPAL_TRY(rhi::read_host_texture(context, kind, d.texture, "desc->texture", rhi::TextureType::Texture3D,
                                            &host));
            return import_detail_texture(renderer, host);
        }
        host.type = rhi::TextureType::Texture3D;
        host.width = d.width;
        host.height = d.height;
        host.depth = d.depth;
        if (kind == rhi::BackendKind::GL) {
            // The Vulkan fields must be 0: a host that fills them is on the wrong backend.
            const char* vulkan_field = d.vk_image ? "desc->vk_image" : d.vk_image_view ? "desc->vk_image_view"
                                       : d.vk_format ? "desc->vk_format" : d.vk_layout ? "desc->vk_layout" : nullptr;
            if (vulkan_field)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND,
                                  "%s must be 0 on a GL backend (give the texture's name in desc->gl_texture)",
                                  vulkan_field);
            if (d.gl_texture == 0)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                                  "desc->gl_texture must not be 0 on a GL backend");
            host.handle = d.gl_texture;
            host.debug_name = "desc->gl_texture";
        } else if (kind == rhi::BackendKind::Vulkan) {
            if (d.gl_texture != 0)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND,
                                  "desc->gl_texture must be 0 on a Vulkan backend (give desc->vk_image and "
                                  "desc->vk_image_view)");
            if (d.vk_image == 0 || d.vk_image_view == 0)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                                  "%s must not be VK_NULL_HANDLE on a Vulkan backend",
                                  d.vk_image == 0 ? "desc->vk_image" : "desc->vk_image_view");
            if (d.vk_format == 0)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT,
                                  OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_FORMAT_UNDEFINED,
                                  "desc->vk_format must not be VK_FORMAT_UNDEFINED (0) on a Vulkan backend: give the "
                                  "view's format");
            host.handle = d.vk_image;
            host.view = d.vk_image_view;
            host.vk_format = d.vk_format;
            host.vk_layout = d.vk_layout;
            host.debug_name = "desc";  // the Vulkan backend's messages name the field: "desc->vk_layout"
        } else {
            if (d.gl_texture == 0 && d.vk_image == 0)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                                  "desc->gl_texture and desc->vk_image are both 0; one must name the host's texture");
            host.handle = d.gl_texture ? d.gl_texture : d.vk_image;
            host.debug_name = "desc";
        }
        if (kind != rhi::BackendKind::GL) {
            const uint32_t sizes[3] = {d.width, d.height, d.depth};
            const char* size_names[3] = {"width", "height", "depth"};
            for (int k = 0; k < 3; ++k)
                if (sizes[k] == 0)
                    return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                                      "desc->%s is 0; the texture's size must be given on a %s backend", size_names[k],
                                      kind == rhi::BackendKind::Vulkan ? "Vulkan" : "null");
        }
        return import_detail_texture(renderer, host);
    });
}

OPAL_API opal_result opal_particle_renderer_apply_heat_shimmer(opal_particle_renderer renderer,
                                                               const opal_frame_desc* frame,
                                                               const opal_particle_heat_shimmer_desc* desc) {
    return capi::guarded("opal_particle_renderer_apply_heat_shimmer", [&]() -> opal_result {
        OPAL_TRY(check_renderer(renderer, "renderer"));
        opal_backend_t* backend = renderer->backend;
        core::Context& context = backend->context->core;
        const core::Context* ctx = &context;
        opal_particle_heat_shimmer_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_HEAT_SHIMMER_DESC,
                                   sizeof(opal_particle_heat_shimmer_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        OPAL_TRY(
            check_nonnegative(ctx, &d.strength, 1, OPAL_MESSAGE_PARTICLE_SHIMMER_STRENGTH_NEGATIVE, "desc->strength"));
        if (d.reserved != 0) return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved must be 0");
        rhi::Device& device = *backend->device;
        opal_frame_desc frame_copy;
        rhi::FrameView view;
        OPAL_TRY(rhi::validate_frame_desc(context, device.kind(), frame, &frame_copy, &view));
        return capi::record_frame(backend, frame_copy, view, "opal_particle_renderer_apply_heat_shimmer",
                                  [&](const rhi::FrameView& v) { return renderer->impl->apply_shimmer(v, d.strength); });
    });
}

}  // extern "C"
