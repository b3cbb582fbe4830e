#include "capi/particle_optics_checks.h"

#include <cmath>

namespace opal::capi::particle_optics {

namespace {

// Scene depth: >= 0 or +infinity; NaN is rejected.
core::Result check_scene_depth(float depth, const char* argument) {
    if (std::isnan(depth)) return invalid(OPAL_MESSAGE_NOT_FINITE, "%s is not a number (%g)", argument, depth);
    if (depth >= 0.0f) return OPAL_OK;
    return invalid(OPAL_MESSAGE_PARTICLE_SCENE_DEPTH_NEGATIVE, "%s is %g; a scene depth must be >= 0 (+infinity: no geometry)",
                   argument, depth);
}

}  // namespace

core::Result invalid(uint32_t id, const char* format, const char* argument, double value) {
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, id, format, argument, value);
}

core::Result check_value_finite(double value, const char* argument) {
    if (std::isfinite(value)) return OPAL_OK;
    return invalid(OPAL_MESSAGE_NOT_FINITE, "%s is not finite (%g)", argument, value);
}

core::Result check_non_negative(double value, uint32_t id, const char* argument) {
    OPAL_TRY(check_value_finite(value, argument));
    if (value >= 0.0) return OPAL_OK;
    return invalid(id, "%s is %g; it must be >= 0", argument, value);
}

core::Result check_non_negative_rgb(const float* rgb, uint32_t id, const char* argument) {
    OPAL_TRY(core::check_finite(nullptr, rgb, 3, argument));
    for (int c = 0; c < 3; ++c)
        if (rgb[c] < 0.0f)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, id,
                              "%s[%d] is %g; it must be >= 0", argument, c, double(rgb[c]));
    return OPAL_OK;
}

core::Result check_phase_g(double g, const char* argument) {
    OPAL_TRY(check_value_finite(g, argument));
    if (g > -1.0 && g < 1.0) return OPAL_OK;
    return invalid(OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "%s is %g; it must be in (-1, 1)", argument, g);
}

core::Result check_count(uint64_t count, const char* argument) {
    if (count > 0) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "%s is 0; it must be > 0", argument);
}

core::Result check_capacity(uint64_t have, uint64_t need, const char* argument) {
    if (have >= need) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL,
                      "%s is %llu but the result needs %llu floats", argument, (unsigned long long)have,
                      (unsigned long long)need);
}

core::Result check_reserved(uint32_t reserved, const char* argument) {
    if (reserved == 0) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "%s is %u; it must be 0",
                      argument, reserved);
}

core::Result read_particle(const opal_particle_sphere_optics& p, const char* base, uint32_t index, bool indexed,
                           optics::ParticleOptics* out) {
    auto name = [&](const char* field) { return indexed ? Name(base, index, field) : Name(base, field); };
    OPAL_TRY(core::check_finite(nullptr, p.center, 3, name("center")));
    OPAL_TRY(check_value_finite(p.radius, name("radius")));
    if (!(p.radius > 0.0f))
        return invalid(OPAL_MESSAGE_PARTICLE_RADIUS_NOT_POSITIVE, "%s is %g; it must be > 0", name("radius"), p.radius);
    OPAL_TRY(check_non_negative(p.density, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE, name("density")));
    OPAL_TRY(check_value_finite(p.albedo, name("albedo")));
    if (!(p.albedo >= 0.0f && p.albedo <= 1.0f))
        return invalid(OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE, "%s is %g; it must be in [0, 1]", name("albedo"),
                       p.albedo);
    OPAL_TRY(check_phase_g(p.phase_g, name("phase_g")));
    OPAL_TRY(check_non_negative_rgb(p.emission, OPAL_MESSAGE_PARTICLE_EMISSION_NEGATIVE, name("emission")));
    out->sphere = {vec3(p.center), p.radius, p.density};
    out->albedo = p.albedo;
    out->phase_g = p.phase_g;
    for (int c = 0; c < 3; ++c) out->emission[c] = p.emission[c];
    return OPAL_OK;
}

core::Result check_rays(const opal_particle_ray* rays, uint32_t count) {
    OPAL_TRY(core::check_not_null(nullptr, rays, "rays"));
    OPAL_TRY(check_count(count, "ray_count"));
    for (uint32_t i = 0; i < count; ++i) {
        const opal_particle_ray& ray = rays[i];
        OPAL_TRY(core::check_finite(nullptr, ray.origin, 3, Name("rays", i, "origin")));
        OPAL_TRY(core::check_finite(nullptr, ray.direction, 3, Name("rays", i, "direction")));
        if (!(ray.direction[2] < 0.0f))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_RAY_NOT_INTO_VIEW,
                              "rays[%u].direction[2] is %g; it must be < 0 (rays point into the view, down -Z)", i,
                              double(ray.direction[2]));
        OPAL_TRY(check_scene_depth(ray.scene_depth, Name("rays", i, "scene_depth")));
    }
    return OPAL_OK;
}

core::Result read_optics(const opal_particle_optics_desc* desc, const char* argument, optics::Lighting* out,
                         bool* keep_order) {
    opal_particle_optics_desc d;
    OPAL_TRY(read_desc(desc, OPAL_STRUCTURE_TYPE_PARTICLE_OPTICS_DESC, argument, &d));
    OPAL_TRY(core::check_enum(nullptr, d.ray_model, 2, Name(argument, "ray_model")));
    OPAL_TRY(core::check_enum(nullptr, d.density_profile, 3, Name(argument, "density_profile")));
    OPAL_TRY(core::check_enum(nullptr, d.phase_function, 2, Name(argument, "phase_function")));
    OPAL_TRY(core::check_bool(nullptr, d.keep_order, Name(argument, "keep_order")));
    OPAL_TRY(check_non_negative(d.near_plane, OPAL_MESSAGE_PARTICLE_NEAR_PLANE_NEGATIVE, Name(argument, "near_plane")));
    OPAL_TRY(core::check_finite(nullptr, d.light_direction, 3, Name(argument, "light_direction")));
    OPAL_TRY(check_non_negative_rgb(d.light_irradiance, OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE,
                                    Name(argument, "light_irradiance")));
    OPAL_TRY(check_non_negative_rgb(d.ambient_radiance, OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE,
                                    Name(argument, "ambient_radiance")));
    const optics::Vec3 direction = vec3(d.light_direction);
    const double length = std::sqrt(optics::dot(direction, direction));
    const bool lit = d.light_irradiance[0] > 0.0f || d.light_irradiance[1] > 0.0f || d.light_irradiance[2] > 0.0f;
    if (lit && !(length > 0.0 && std::isfinite(length)))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_LIGHT_DIRECTION_ZERO,
                          "%s->light_direction is zero but light_irradiance is not", argument);
    out->ray_model = optics::RayModel(d.ray_model);
    out->profile = optics::DensityProfile(d.density_profile);
    out->phase = optics::PhaseFunction(d.phase_function);
    out->near_plane = d.near_plane;
    out->light_direction = length > 0.0 ? direction * (1.0 / length) : optics::Vec3{};
    for (int c = 0; c < 3; ++c) {
        out->light_irradiance[c] = d.light_irradiance[c];
        out->ambient_radiance[c] = d.ambient_radiance[c];
    }
    *keep_order = d.keep_order != 0;
    return OPAL_OK;
}

}  // namespace opal::capi::particle_optics
