// C ABI of the ParticleFX optics (opal_particles.h, OPTICS section): argument checks, float
// <-> double, and the CPU core in particles/optics. The CPU reference renderers built on them
// are libopal_reference's (opal_particles_reference_api.cpp).
#include "capi/defaults.h"
#include "capi/guard.h"
#include "capi/particle_optics_checks.h"
#include "particles/optics/blackbody.h"
#include "particles/optics/depth.h"
#include "particles/optics/opacity.h"
#include "particles/optics/phase.h"
#include "particles/optics/shading.h"

#include <opal/opal_particles.h>

#include <cmath>

using namespace opal;
using namespace opal::capi::particle_optics;

namespace {

// ---- black body -------------------------------------------------------------------------------

core::Result check_temperature(double temperature, const char* argument) {
    OPAL_TRY(check_value_finite(temperature, argument));
    if (temperature >= OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE && temperature <= OPAL_PARTICLE_BLACKBODY_MAX_TEMPERATURE)
        return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE,
                      "%s is %g K; it must be in [%g, %g] K", argument, temperature,
                      double(OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE), double(OPAL_PARTICLE_BLACKBODY_MAX_TEMPERATURE));
}

struct BlackbodyTable {
    optics::BlackbodyScale scale;
    uint32_t texel_count;
    double min_temperature, max_temperature;
    double reference_luminance;  // Y of the reference temperature (RelativeLuminance)
};

core::Result read_blackbody(const opal_particle_blackbody_table_desc* desc, BlackbodyTable* out) {
    opal_particle_blackbody_table_desc d;
    OPAL_TRY(read_desc(desc, OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC, "desc", &d));
    OPAL_TRY(core::check_enum(nullptr, d.scale, 3, "desc->scale"));
    if (d.texel_count < 2 || d.texel_count > OPAL_PARTICLE_BLACKBODY_MAX_TEXELS)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_BLACKBODY_TABLE_SIZE_OUT_OF_RANGE,
                          "desc->texel_count is %u; it must be 2..%u", d.texel_count,
                          OPAL_PARTICLE_BLACKBODY_MAX_TEXELS);
    OPAL_TRY(check_temperature(d.min_temperature, "desc->min_temperature"));
    OPAL_TRY(check_temperature(d.max_temperature, "desc->max_temperature"));
    if (!(d.max_temperature > d.min_temperature))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TEMPERATURE_RANGE_INVERTED,
                          "desc->max_temperature (%g K) must be greater than desc->min_temperature (%g K)",
                          double(d.max_temperature), double(d.min_temperature));
    const auto scale = optics::BlackbodyScale(d.scale);
    double reference = d.max_temperature;
    if (scale == optics::BlackbodyScale::RelativeLuminance) {
        if (d.reference_temperature != 0.0f) {
            OPAL_TRY(check_temperature(d.reference_temperature, "desc->reference_temperature"));
            reference = d.reference_temperature;
        }
    } else if (d.reference_temperature != 0.0f) {
        return invalid(OPAL_MESSAGE_PARTICLE_REFERENCE_TEMPERATURE_UNUSED,
                       "%s is %g; it must be 0 unless scale is RELATIVE_LUMINANCE", "desc->reference_temperature",
                       d.reference_temperature);
    }
    OPAL_TRY(check_reserved(d.reserved, "desc->reserved"));
    double xyz[3];
    optics::blackbody_xyz(reference, xyz);
    *out = {scale, d.texel_count, d.min_temperature, d.max_temperature, xyz[1]};
    return OPAL_OK;
}

// ---- depth ------------------------------------------------------------------------------------

core::Result read_depth(const opal_particle_depth_desc* desc, optics::DepthConvention* out) {
    opal_particle_depth_desc d;
    OPAL_TRY(read_desc(desc, OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC, "desc", &d));
    OPAL_TRY(check_value_finite(d.near_plane, "desc->near_plane"));
    if (!(d.near_plane > 0.0f))
        return invalid(OPAL_MESSAGE_PARTICLE_DEPTH_NEAR_PLANE_NOT_POSITIVE, "%s is %g; it must be > 0",
                       "desc->near_plane", d.near_plane);
    OPAL_TRY(core::check_bool(nullptr, d.infinite_far, "desc->infinite_far"));
    if (!d.infinite_far) {
        OPAL_TRY(check_value_finite(d.far_plane, "desc->far_plane"));
        if (!(d.far_plane > d.near_plane))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_DEPTH_RANGE_INVERTED,
                              "desc->far_plane (%g) must be greater than desc->near_plane (%g)", double(d.far_plane),
                              double(d.near_plane));
    }
    OPAL_TRY(core::check_enum(nullptr, d.clip_depth, 3, "desc->clip_depth"));
    if (d.clip_depth == OPAL_CLIP_DEPTH_BACKEND_DEFAULT)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_CLIP_DEPTH_NEEDS_BACKEND,
                          "desc->clip_depth is BACKEND_DEFAULT, which needs a backend to resolve; name "
                          "NEGATIVE_ONE_TO_ONE or ZERO_TO_ONE");
    OPAL_TRY(core::check_bool(nullptr, d.reversed_z, "desc->reversed_z"));
    OPAL_TRY(core::check_enum(nullptr, d.encoding, 2, "desc->encoding"));
    out->near_plane = d.near_plane;
    out->far_plane = d.far_plane;
    out->zero_to_one = d.clip_depth == OPAL_CLIP_DEPTH_ZERO_TO_ONE;
    out->reversed_z = d.reversed_z != 0;
    out->infinite_far = d.infinite_far != 0;
    out->ndc_values = d.encoding == OPAL_PARTICLE_DEPTH_ENCODING_NDC;
    return OPAL_OK;
}

core::Result check_depth_arrays(const float* in, const char* in_name, uint32_t count, const float* out,
                                const char* out_name) {
    OPAL_TRY(core::check_not_null(nullptr, in, in_name));
    OPAL_TRY(check_count(count, "count"));
    return core::check_not_null(nullptr, out, out_name);
}

}  // namespace

extern "C" {

OPAL_DEFINE_DEFAULTS(opal_particle_optics_desc_defaults, opal_particle_optics_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_OPTICS_DESC, sizeof(opal_particle_optics_desc), capi::NoDefaults())

OPAL_API opal_result opal_particle_opacity(const opal_particle_optics_desc* desc,
                                           const opal_particle_sphere_optics* particle,
                                           const opal_particle_ray* rays, uint32_t ray_count, float* alphas) {
    return capi::guarded("opal_particle_opacity", [&]() -> opal_result {
        optics::Lighting lighting;
        bool keep_order;
        OPAL_TRY(read_optics(desc, "desc", &lighting, &keep_order));
        OPAL_TRY(core::check_not_null(nullptr, particle, "particle"));
        optics::ParticleOptics p;
        OPAL_TRY(read_particle(*particle, "particle", 0, false, &p));
        OPAL_TRY(check_rays(rays, ray_count));
        OPAL_TRY(core::check_not_null(nullptr, alphas, "alphas"));
        for (uint32_t i = 0; i < ray_count; ++i)
            alphas[i] = float(optics::opacity(lighting.ray_model, lighting.profile, p.sphere, to_ray(rays[i]),
                                              lighting.near_plane));
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_billboard_bounds(const opal_particle_optics_desc* desc,
                                                    const opal_particle_sphere_optics* particle,
                                                    opal_particle_billboard* out) {
    return capi::guarded("opal_particle_billboard_bounds", [&]() -> opal_result {
        optics::Lighting lighting;
        bool keep_order;
        OPAL_TRY(read_optics(desc, "desc", &lighting, &keep_order));
        OPAL_TRY(core::check_not_null(nullptr, particle, "particle"));
        optics::ParticleOptics p;
        OPAL_TRY(read_particle(*particle, "particle", 0, false, &p));
        OPAL_TRY(core::check_output_struct(nullptr, out, OPAL_STRUCTURE_TYPE_PARTICLE_BILLBOARD,
                                           sizeof(opal_particle_billboard), "out"));
        const optics::Billboard b = optics::billboard_bounds(lighting.ray_model, p.sphere, lighting.near_plane);
        out->coverage = uint32_t(b.coverage);
        out->depth = float(b.depth);
        out->x_min = float(b.x_min);
        out->y_min = float(b.y_min);
        out->x_max = float(b.x_max);
        out->y_max = float(b.y_max);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_blend_over(const float* layers, uint32_t layer_count, float* destination) {
    return capi::guarded("opal_particle_blend_over", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, layers, "layers"));
        OPAL_TRY(check_count(layer_count, "layer_count"));
        OPAL_TRY(core::check_not_null(nullptr, destination, "destination"));
        for (uint64_t e = 0; e < uint64_t(layer_count) * 4; ++e) {
            const float value = layers[e];
            if (!std::isfinite(value))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                  "layers[%llu] is not finite (%g)", (unsigned long long)e, double(value));
            if (e % 4 == 3 && !(value >= 0.0f && value <= 1.0f))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_ALPHA_OUT_OF_RANGE,
                                  "layers[%llu] (the alpha of layer %llu) is %g; it must be in [0, 1]",
                                  (unsigned long long)e, (unsigned long long)(e / 4), double(value));
        }
        OPAL_TRY(core::check_finite(nullptr, destination, 4, "destination"));
        double result[4];
        for (int c = 0; c < 4; ++c) result[c] = destination[c];
        for (uint32_t i = 0; i < layer_count; ++i) {
            double layer[4];
            for (int c = 0; c < 4; ++c) layer[c] = layers[size_t(i) * 4 + c];
            optics::blend_over(layer, result);
        }
        store_rgba(result, destination);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_phase_evaluate(uint32_t phase_function, float g, const float* cos_theta,
                                                  uint32_t count, float* out) {
    return capi::guarded("opal_particle_phase_evaluate", [&]() -> opal_result {
        OPAL_TRY(core::check_enum(nullptr, phase_function, 2, "phase_function"));
        OPAL_TRY(check_phase_g(g, "g"));
        OPAL_TRY(core::check_not_null(nullptr, cos_theta, "cos_theta"));
        OPAL_TRY(check_count(count, "count"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(core::check_finite(nullptr, cos_theta, count, "cos_theta"));
        for (uint32_t i = 0; i < count; ++i)
            if (!(cos_theta[i] >= -1.0f && cos_theta[i] <= 1.0f))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_COS_THETA_OUT_OF_RANGE,
                                  "cos_theta[%u] is %g; it must be in [-1, 1]", i, double(cos_theta[i]));
        const auto function = optics::PhaseFunction(phase_function);
        for (uint32_t i = 0; i < count; ++i) out[i] = float(optics::phase(function, cos_theta[i], g));
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_phase_table(const opal_particle_phase_table_desc* desc, float* out,
                                               uint32_t out_count) {
    return capi::guarded("opal_particle_phase_table", [&]() -> opal_result {
        opal_particle_phase_table_desc d;
        OPAL_TRY(read_desc(desc, OPAL_STRUCTURE_TYPE_PARTICLE_PHASE_TABLE_DESC, "desc", &d));
        OPAL_TRY(core::check_enum(nullptr, d.phase_function, 2, "desc->phase_function"));
        const uint32_t limit = OPAL_PARTICLE_PHASE_TABLE_MAX_SIZE;
        if (d.cos_count < 2 || d.cos_count > limit)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE,
                              "desc->cos_count is %u; it must be 2..%u", d.cos_count, limit);
        if (d.g_count < 1 || d.g_count > limit)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE,
                              "desc->g_count is %u; it must be 1..%u", d.g_count, limit);
        OPAL_TRY(check_phase_g(d.g_min, "desc->g_min"));
        OPAL_TRY(check_phase_g(d.g_max, "desc->g_max"));
        if (d.g_count == 1 ? d.g_max != d.g_min : !(d.g_max > d.g_min))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_PHASE_G_RANGE_INVERTED,
                              "desc->g_max (%g) must be %s desc->g_min (%g) with desc->g_count %u", double(d.g_max),
                              d.g_count == 1 ? "equal to" : "greater than", double(d.g_min), d.g_count);
        OPAL_TRY(check_reserved(d.reserved, "desc->reserved"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_capacity(out_count, uint64_t(d.cos_count) * d.g_count, "out_count"));
        optics::phase_table(optics::PhaseFunction(d.phase_function), d.cos_count, d.g_count, d.g_min, d.g_max, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_blackbody_xyz(float temperature, float* xyz, float* xy) {
    return capi::guarded("opal_particle_blackbody_xyz", [&]() -> opal_result {
        OPAL_TRY(check_temperature(temperature, "temperature"));
        if (!xyz && !xy)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                              "xyz and xy are both NULL; at least one output is required");
        double value[3];
        optics::blackbody_xyz(temperature, value);
        if (xyz)
            for (int c = 0; c < 3; ++c) xyz[c] = float(value[c]);
        if (xy) {
            const double sum = value[0] + value[1] + value[2];
            xy[0] = float(value[0] / sum);
            xy[1] = float(value[1] / sum);
        }
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_blackbody_color(const opal_particle_blackbody_table_desc* desc, float temperature,
                                                   float* rgb) {
    return capi::guarded("opal_particle_blackbody_color", [&]() -> opal_result {
        BlackbodyTable table;
        OPAL_TRY(read_blackbody(desc, &table));
        OPAL_TRY(check_temperature(temperature, "temperature"));
        OPAL_TRY(core::check_not_null(nullptr, rgb, "rgb"));
        double color[3];
        optics::blackbody_rgb(temperature, table.scale, table.reference_luminance, color);
        for (int c = 0; c < 3; ++c) rgb[c] = float(color[c]);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_blackbody_table(const opal_particle_blackbody_table_desc* desc, float* out_rgb,
                                                   uint32_t out_count) {
    return capi::guarded("opal_particle_blackbody_table", [&]() -> opal_result {
        BlackbodyTable table;
        OPAL_TRY(read_blackbody(desc, &table));
        OPAL_TRY(core::check_not_null(nullptr, out_rgb, "out_rgb"));
        OPAL_TRY(check_capacity(out_count, uint64_t(table.texel_count) * 3, "out_count"));
        optics::blackbody_table(table.scale, table.texel_count, table.min_temperature, table.max_temperature,
                                table.reference_luminance, out_rgb);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_blackbody_table_coordinates(const opal_particle_blackbody_table_desc* desc,
                                                               float temperature_bias, float temperature_scale,
                                                               float* coordinate_bias, float* coordinate_scale) {
    return capi::guarded("opal_particle_blackbody_table_coordinates", [&]() -> opal_result {
        BlackbodyTable table;
        OPAL_TRY(read_blackbody(desc, &table));
        OPAL_TRY(check_value_finite(temperature_bias, "temperature_bias"));
        OPAL_TRY(check_value_finite(temperature_scale, "temperature_scale"));
        OPAL_TRY(core::check_not_null(nullptr, coordinate_bias, "coordinate_bias"));
        OPAL_TRY(core::check_not_null(nullptr, coordinate_scale, "coordinate_scale"));
        // u = (0.5 + (n - 1) (T - T_min) / (T_max - T_min)) / n with T = T0 + T1 v.
        const double n = table.texel_count, span = table.max_temperature - table.min_temperature;
        *coordinate_bias = float((0.5 + (n - 1.0) * (temperature_bias - table.min_temperature) / span) / n);
        *coordinate_scale = float((n - 1.0) * temperature_scale / (span * n));
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_depth_linearize(const opal_particle_depth_desc* desc, const float* depths,
                                                   uint32_t count, float* view_depths) {
    return capi::guarded("opal_particle_depth_linearize", [&]() -> opal_result {
        optics::DepthConvention convention;
        OPAL_TRY(read_depth(desc, &convention));
        OPAL_TRY(check_depth_arrays(depths, "depths", count, view_depths, "view_depths"));
        OPAL_TRY(core::check_finite(nullptr, depths, count, "depths"));
        double lowest, highest;
        optics::stored_range(convention, &lowest, &highest);
        for (uint32_t i = 0; i < count; ++i)
            if (!(depths[i] >= lowest && depths[i] <= highest))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_STORED_DEPTH_OUT_OF_RANGE,
                                  "depths[%u] is %g; stored depths of this convention lie in [%g, %g]", i,
                                  double(depths[i]), lowest, highest);
        for (uint32_t i = 0; i < count; ++i) view_depths[i] = float(optics::linearize_depth(convention, depths[i]));
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_depth_encode(const opal_particle_depth_desc* desc, const float* view_depths,
                                                uint32_t count, float* depths) {
    return capi::guarded("opal_particle_depth_encode", [&]() -> opal_result {
        optics::DepthConvention convention;
        OPAL_TRY(read_depth(desc, &convention));
        OPAL_TRY(check_depth_arrays(view_depths, "view_depths", count, depths, "depths"));
        const double far_plane = convention.infinite_far ? INFINITY : convention.far_plane;
        for (uint32_t i = 0; i < count; ++i) {
            const float z = view_depths[i];
            if (std::isnan(z))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                  "view_depths[%u] is not a number", i);
            if (!(z >= convention.near_plane && z <= far_plane))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_VIEW_DEPTH_OUT_OF_RANGE,
                                  "view_depths[%u] is %g; it must be in [near_plane %g, far_plane %g]", i, double(z),
                                  convention.near_plane, far_plane);
        }
        for (uint32_t i = 0; i < count; ++i) depths[i] = float(optics::encode_depth(convention, view_depths[i]));
        return OPAL_OK;
    });
}

}  // extern "C"
