#include "capi/particle_sim_checks.h"

#include "core/structs.h"

#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cstring>

namespace opal::capi {
namespace {

using core::Context;
using core::Result;
namespace sim = particles::sim;

constexpr float kPi = 3.14159265358979f;
constexpr float kMaxRate = 1e9f;
constexpr uint32_t kDynamicsNegative = OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE;
constexpr uint32_t kShapeSize = OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE;

// `id`: the opal_particle_message_id of the failure.
Result invalid(const Context* context, uint32_t id, const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
Result invalid(const Context* context, uint32_t id, const char* format, ...) {
    va_list args;
    va_start(args, format);
    core::fail_v(context, OPAL_ERROR_INVALID_ARGUMENT, id, format, args);
    va_end(args);
    return OPAL_ERROR_INVALID_ARGUMENT;
}

Result finite(const Context* context, float value, const char* name) {
    if (std::isfinite(value)) return OPAL_OK;
    return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s is not finite (%g)", name,
                      double(value));
}

Result at_least(const Context* context, float value, float minimum, uint32_t id, const char* name) {
    OPAL_TRY(finite(context, value, name));
    if (value >= minimum) return OPAL_OK;
    return invalid(context, id, "%s is %g; it must be >= %g", name, double(value), double(minimum));
}

Result positive(const Context* context, float value, uint32_t id, const char* name) {
    OPAL_TRY(finite(context, value, name));
    if (value > 0.0f) return OPAL_OK;
    return invalid(context, id, "%s is %g; it must be > 0", name, double(value));
}

Result within(const Context* context, float value, float low, float high, uint32_t id, const char* name) {
    OPAL_TRY(finite(context, value, name));
    if (value >= low && value <= high) return OPAL_OK;
    return invalid(context, id, "%s is %g; it must be in [%g, %g]", name, double(value), double(low), double(high));
}

Result reserved_zero(const Context* context, uint32_t value, const char* name) {
    if (value == 0) return OPAL_OK;
    return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "%s is %u; it must be 0",
                      name, value);
}

bool is_zero(const float* v, int n) {
    for (int i = 0; i < n; ++i)
        if (v[i] != 0.0f) return false;
    return true;
}

// Normalises v (not zero) in double.
void normalise(const float in[3], float out[3]) {
    const double length = std::sqrt(double(in[0]) * in[0] + double(in[1]) * in[1] + double(in[2]) * in[2]);
    for (int a = 0; a < 3; ++a) out[a] = float(in[a] / length);
}

double length3(const float v[3]) { return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]); }

// A vector that must be finite; all zero takes `fallback`; otherwise normalised.
Result direction(const Context* context, const float in[3], const float fallback[3], const char* name,
                 float out[3]) {
    OPAL_TRY(core::check_finite(context, in, 3, name));
    if (is_zero(in, 3)) {
        for (int a = 0; a < 3; ++a) out[a] = fallback[a];
        return OPAL_OK;
    }
    if (!(length3(in) > 1e-30))
        return invalid(context, OPAL_MESSAGE_PARTICLE_DIRECTION_TOO_SHORT, "%s is too short to give a direction", name);
    normalise(in, out);
    return OPAL_OK;
}

const float kPlusY[3] = {0.0f, 1.0f, 0.0f};

struct RangeRule {
    const char* name;  // "desc->speed"
    float minimum;     // lowest allowed value (-inf: none)
    float maximum;     // highest allowed value (+inf: none)
    uint32_t id;       // the message id of a value outside [minimum, maximum]
};

Result read_range(const Context* context, const opal_particle_range& r, const RangeRule& rule, sim::Range* out) {
    char name[96];
    std::snprintf(name, sizeof name, "%s.min", rule.name);
    OPAL_TRY(finite(context, r.min, name));
    std::snprintf(name, sizeof name, "%s.max", rule.name);
    OPAL_TRY(finite(context, r.max, name));
    std::snprintf(name, sizeof name, "%s.distribution", rule.name);
    OPAL_TRY(core::check_enum(context, r.distribution, 3, name));
    std::snprintf(name, sizeof name, "%s.reserved", rule.name);
    OPAL_TRY(reserved_zero(context, r.reserved, name));
    if (r.max < r.min)
        return invalid(context, OPAL_MESSAGE_PARTICLE_RANGE_INVERTED, "%s.max is %g, below %s.min %g", rule.name,
                       double(r.max), rule.name, double(r.min));
    if (r.min < rule.minimum)
        return invalid(context, rule.id, "%s.min is %g; it must be >= %g", rule.name, double(r.min),
                       double(rule.minimum));
    if (r.max > rule.maximum)
        return invalid(context, rule.id, "%s.max is %g; it must be <= %g", rule.name, double(r.max),
                       double(rule.maximum));
    if (r.distribution == OPAL_PARTICLE_DISTRIBUTION_LOG_UNIFORM && !(r.min > 0.0f))
        return invalid(context, OPAL_MESSAGE_PARTICLE_LOG_UNIFORM_MIN_NOT_POSITIVE,
                       "%s.min is %g; a LOG_UNIFORM range needs min > 0", rule.name, double(r.min));
    *out = sim::Range{r.min, r.max, sim::Distribution(r.distribution)};
    return OPAL_OK;
}

Result read_mesh(const Context* context, const opal_particle_emitter_desc& d, EmitterInput* out) {
    if (!d.mesh_positions)
        return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "desc->mesh_positions must not be NULL for a MESH_SURFACE emitter");
    if (!d.mesh_indices)
        return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "desc->mesh_indices must not be NULL for a MESH_SURFACE emitter");
    const uint32_t limit = OPAL_PARTICLE_MAX_MESH_ELEMENTS;
    if (d.mesh_vertex_count == 0 || d.mesh_vertex_count > limit)
        return invalid(context, OPAL_MESSAGE_PARTICLE_MESH_SIZE_OUT_OF_RANGE,
                       "desc->mesh_vertex_count is %u; it must be 1..%u", d.mesh_vertex_count, limit);
    if (d.mesh_triangle_count == 0 || d.mesh_triangle_count > limit)
        return invalid(context, OPAL_MESSAGE_PARTICLE_MESH_SIZE_OUT_OF_RANGE,
                       "desc->mesh_triangle_count is %u; it must be 1..%u", d.mesh_triangle_count, limit);
    for (uint64_t i = 0; i < 3 * uint64_t(d.mesh_vertex_count); ++i)
        if (!std::isfinite(d.mesh_positions[i]))
            return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                              "desc->mesh_positions[%llu] (vertex %llu) is not finite", (unsigned long long)i,
                              (unsigned long long)(i / 3));
    double area = 0.0;
    for (uint32_t t = 0; t < d.mesh_triangle_count; ++t) {
        const uint32_t* tri = d.mesh_indices + 3 * size_t(t);
        for (int k = 0; k < 3; ++k)
            if (tri[k] >= d.mesh_vertex_count)
                return invalid(context, OPAL_MESSAGE_PARTICLE_MESH_INDEX_OUT_OF_RANGE,
                               "desc->mesh_indices[%llu] (triangle %u) is %u, not below mesh_vertex_count %u",
                               (unsigned long long)(3 * uint64_t(t) + k), t, tri[k], d.mesh_vertex_count);
        const float* a = d.mesh_positions + 3 * size_t(tri[0]);
        const float* b = d.mesh_positions + 3 * size_t(tri[1]);
        const float* c = d.mesh_positions + 3 * size_t(tri[2]);
        const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
        const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
        const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        area += std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    if (!(area > 0.0) || !std::isfinite(area))
        return invalid(context, OPAL_MESSAGE_PARTICLE_MESH_AREA_INVALID,
                       "desc->mesh_indices: the mesh's total area is %g; it must be finite and > 0", 0.5 * area);
    out->mesh_positions = d.mesh_positions;
    out->mesh_indices = d.mesh_indices;
    out->mesh_vertex_count = d.mesh_vertex_count;
    out->mesh_triangle_count = d.mesh_triangle_count;
    return OPAL_OK;
}

}  // namespace

void particle_dynamics_defaults(opal_particle_dynamics* d) {
    std::memset(d, 0, sizeof(*d));
    d->header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS;
    d->header.size = sizeof(*d);
    d->gravity[1] = -9.81f;
    d->drag = 1.0f;
    d->up[1] = 1.0f;
    d->ambient_temperature = 293.15f;
    d->turbulence_frequency = 1.0f;
    d->turbulence_octaves = 1;
}

Result read_particle_dynamics(const Context* context, const opal_particle_dynamics* dynamics, const char* argument,
                              sim::Dynamics* out) {
    opal_particle_dynamics d;
    // extinction_time and reserved2 were appended: a struct ending before them is valid (zeroed).
    OPAL_TRY(core::read_struct(context, dynamics, OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS,
                               offsetof(opal_particle_dynamics, extinction_time), argument, &d));
    char name[96];
    auto field = [&](const char* f) {
        std::snprintf(name, sizeof name, "%s->%s", argument, f);
        return name;
    };
    OPAL_TRY(core::walk_chain(context, d.header.next, field("header.next"), nullptr, 0, nullptr));
    OPAL_TRY(core::check_finite(context, d.gravity, 3, field("gravity")));
    OPAL_TRY(at_least(context, d.drag, 0.0f, kDynamicsNegative, field("drag")));
    OPAL_TRY(core::check_finite(context, d.wind, 3, field("wind")));
    OPAL_TRY(at_least(context, d.buoyancy, 0.0f, kDynamicsNegative, field("buoyancy")));
    sim::Dynamics r;
    OPAL_TRY(direction(context, d.up, kPlusY, field("up"), r.up));
    OPAL_TRY(at_least(context, d.ambient_temperature, 0.0f, kDynamicsNegative, field("ambient_temperature")));
    OPAL_TRY(at_least(context, d.cooling_time, 0.0f, kDynamicsNegative, field("cooling_time")));
    OPAL_TRY(finite(context, d.radius_growth, field("radius_growth")));
    OPAL_TRY(at_least(context, d.turbulence_amplitude, 0.0f, kDynamicsNegative, field("turbulence_amplitude")));
    OPAL_TRY(at_least(context, d.turbulence_frequency, 0.0f, kDynamicsNegative, field("turbulence_frequency")));
    if (d.turbulence_octaves > OPAL_PARTICLE_MAX_OCTAVES)
        return invalid(context, OPAL_MESSAGE_PARTICLE_TURBULENCE_OCTAVES_OUT_OF_RANGE, "%s is %u; it must be 0..%u",
                       field("turbulence_octaves"), d.turbulence_octaves, OPAL_PARTICLE_MAX_OCTAVES);
    OPAL_TRY(reserved_zero(context, d.reserved, field("reserved")));
    OPAL_TRY(at_least(context, d.extinction_time, 0.0f, kDynamicsNegative, field("extinction_time")));
    OPAL_TRY(reserved_zero(context, d.reserved2, field("reserved2")));
    for (int a = 0; a < 3; ++a) {
        r.gravity[a] = d.gravity[a];
        r.wind[a] = d.wind[a];
    }
    r.drag = d.drag;
    r.buoyancy = d.buoyancy;
    r.ambient_temperature = d.ambient_temperature > 0.0f ? d.ambient_temperature : 293.15f;
    r.cooling_time = d.cooling_time;
    r.extinction_time = d.extinction_time;
    r.radius_growth = d.radius_growth;
    r.turbulence_amplitude = d.turbulence_amplitude;
    r.turbulence_frequency = d.turbulence_frequency > 0.0f ? d.turbulence_frequency : 1.0f;
    r.turbulence_octaves = d.turbulence_octaves > 0 ? d.turbulence_octaves : 1;
    *out = r;
    return OPAL_OK;
}

Result read_particle_transform(const Context* context, const float* transform, const char* argument, float out[16]) {
    OPAL_TRY(core::check_not_null(context, transform, argument));
    OPAL_TRY(core::check_finite(context, transform, 16, argument));
    if (is_zero(transform, 16)) {
        const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        std::memcpy(out, identity, sizeof identity);
        return OPAL_OK;
    }
    if (transform[3] != 0.0f || transform[7] != 0.0f || transform[11] != 0.0f || transform[15] != 1.0f)
        return invalid(context, OPAL_MESSAGE_PARTICLE_TRANSFORM_NOT_AFFINE,
                       "%s is not affine: its last row is (%g, %g, %g, %g), not (0, 0, 0, 1)", argument,
                       double(transform[3]), double(transform[7]), double(transform[11]), double(transform[15]));
    const float* x = transform;
    const float* y = transform + 4;
    const float* z = transform + 8;
    const double det = double(x[0]) * (double(y[1]) * z[2] - double(y[2]) * z[1]) -
                       double(y[0]) * (double(x[1]) * z[2] - double(x[2]) * z[1]) +
                       double(z[0]) * (double(x[1]) * y[2] - double(x[2]) * y[1]);
    const double scale = length3(x) * length3(y) * length3(z);
    if (!(std::fabs(det) > 1e-9 * scale) || !(scale > 0.0))
        return invalid(context, OPAL_MESSAGE_PARTICLE_TRANSFORM_SINGULAR,
                       "%s is singular: its 3x3 part has determinant %g", argument, det);
    std::memcpy(out, transform, 16 * sizeof(float));
    return OPAL_OK;
}

Result read_particle_emitter(const Context* context, const opal_particle_emitter_desc* desc, EmitterInput* out) {
    opal_particle_emitter_desc d;
    OPAL_TRY(core::read_struct(context, desc, OPAL_STRUCTURE_TYPE_PARTICLE_EMITTER_DESC,
                               sizeof(opal_particle_emitter_desc), "desc", &d));
    OPAL_TRY(core::walk_chain(context, d.header.next, "desc->header.next", nullptr, 0, nullptr));
    EmitterInput input;
    sim::EmitterSettings& s = input.settings;
    OPAL_TRY(core::check_enum(context, d.shape, 4, "desc->shape"));
    if (d.flags & ~uint32_t(OPAL_PARTICLE_EMITTER_SURFACE_ONLY))
        return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "desc->flags is 0x%x; only OPAL_PARTICLE_EMITTER_SURFACE_ONLY (0x1) is defined", d.flags);
    OPAL_TRY(read_particle_transform(context, d.transform, "desc->transform", s.transform));
    OPAL_TRY(finite(context, d.sphere_radius, "desc->sphere_radius"));
    OPAL_TRY(core::check_finite(context, d.box_half_extents, 3, "desc->box_half_extents"));
    s.shape = sim::Shape(d.shape);
    s.surface_only = (d.flags & OPAL_PARTICLE_EMITTER_SURFACE_ONLY) != 0;
    switch (d.shape) {
        case OPAL_PARTICLE_EMITTER_SHAPE_SPHERE:
            OPAL_TRY(positive(context, d.sphere_radius, kShapeSize, "desc->sphere_radius"));
            break;
        case OPAL_PARTICLE_EMITTER_SHAPE_BOX:
            OPAL_TRY(positive(context, d.box_half_extents[0], kShapeSize, "desc->box_half_extents[0]"));
            OPAL_TRY(positive(context, d.box_half_extents[1], kShapeSize, "desc->box_half_extents[1]"));
            OPAL_TRY(positive(context, d.box_half_extents[2], kShapeSize, "desc->box_half_extents[2]"));
            break;
        case OPAL_PARTICLE_EMITTER_SHAPE_MESH_SURFACE: OPAL_TRY(read_mesh(context, d, &input)); break;
        default: break;
    }
    s.sphere_radius = d.sphere_radius;
    for (int a = 0; a < 3; ++a) s.box_half_extents[a] = d.box_half_extents[a];

    OPAL_TRY(core::check_enum(context, d.mode, 2, "desc->mode"));
    if (!std::isfinite(d.start_time))
        return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                          "desc->start_time is not finite (%g)", d.start_time);
    if (d.start_time < 0.0)
        return invalid(context, OPAL_MESSAGE_PARTICLE_START_TIME_NEGATIVE, "desc->start_time is %g; it must be >= 0",
                       d.start_time);
    OPAL_TRY(within(context, d.rate, 0.0f, kMaxRate, OPAL_MESSAGE_PARTICLE_RATE_OUT_OF_RANGE, "desc->rate"));
    OPAL_TRY(at_least(context, d.duration, 0.0f, OPAL_MESSAGE_PARTICLE_DURATION_NEGATIVE, "desc->duration"));
    s.mode = sim::EmissionMode(d.mode);
    s.count = d.count;
    s.max_count = d.max_count;
    s.start_time = d.start_time;
    s.rate = d.rate;
    s.duration = d.duration;

    OPAL_TRY(core::check_enum(context, d.direction_mode, 2, "desc->direction_mode"));
    OPAL_TRY(direction(context, d.direction, kPlusY, "desc->direction", s.direction));
    OPAL_TRY(
        within(context, d.cone_angle, 0.0f, kPi, OPAL_MESSAGE_PARTICLE_CONE_ANGLE_OUT_OF_RANGE, "desc->cone_angle"));
    OPAL_TRY(core::check_finite(context, d.velocity_offset, 3, "desc->velocity_offset"));
    s.direction_mode = sim::DirectionMode(d.direction_mode);
    s.cone_angle = d.cone_angle;
    for (int a = 0; a < 3; ++a) s.velocity_offset[a] = d.velocity_offset[a];

    const float inf = HUGE_VALF;
    OPAL_TRY(read_range(context, d.speed, {"desc->speed", -inf, inf, OPAL_MESSAGE_NONE}, &s.speed));  // no limits
    OPAL_TRY(
        read_range(context, d.radius, {"desc->radius", 0.0f, inf, OPAL_MESSAGE_PARTICLE_RADIUS_NEGATIVE}, &s.radius));
    OPAL_TRY(read_range(context, d.extinction, {"desc->extinction", 0.0f, inf, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE},
                        &s.extinction));
    OPAL_TRY(read_range(context, d.albedo, {"desc->albedo", 0.0f, 1.0f, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE},
                        &s.albedo));
    OPAL_TRY(read_range(context, d.temperature,
                        {"desc->temperature", 0.0f, inf, OPAL_MESSAGE_PARTICLE_TEMPERATURE_NEGATIVE}, &s.temperature));
    OPAL_TRY(read_range(context, d.lifetime, {"desc->lifetime", 0.0f, inf, OPAL_MESSAGE_PARTICLE_LIFETIME_NEGATIVE},
                        &s.lifetime));
    OPAL_TRY(reserved_zero(context, d.reserved, "desc->reserved"));
    *out = input;
    return OPAL_OK;
}

Result read_particle_colliders(const Context* context, const opal_particle_collider* colliders, uint32_t count,
                               sim::Collider* out) {
    char name[96];
    for (uint32_t i = 0; i < count; ++i) {
        const opal_particle_collider& c = colliders[i];
        auto field = [&](const char* f) {
            std::snprintf(name, sizeof name, "colliders[%u].%s", i, f);
            return name;
        };
        OPAL_TRY(core::check_enum(context, c.type, 3, field("type")));
        OPAL_TRY(within(context, c.restitution, 0.0f, 1.0f, OPAL_MESSAGE_PARTICLE_COLLIDER_COEFFICIENT_OUT_OF_RANGE,
                        field("restitution")));
        OPAL_TRY(within(context, c.friction, 0.0f, 1.0f, OPAL_MESSAGE_PARTICLE_COLLIDER_COEFFICIENT_OUT_OF_RANGE,
                        field("friction")));
        OPAL_TRY(at_least(context, c.particle_radius_scale, 0.0f, OPAL_MESSAGE_PARTICLE_COLLIDER_RADIUS_SCALE_NEGATIVE,
                          field("particle_radius_scale")));
        OPAL_TRY(core::check_finite(context, c.center, 3, field("center")));
        OPAL_TRY(finite(context, c.radius, field("radius")));
        OPAL_TRY(core::check_finite(context, c.normal, 3, field("normal")));
        OPAL_TRY(core::check_finite(context, c.half_extents, 3, field("half_extents")));
        OPAL_TRY(core::check_finite(context, c.axis_x, 3, field("axis_x")));
        OPAL_TRY(core::check_finite(context, c.axis_y, 3, field("axis_y")));
        OPAL_TRY(reserved_zero(context, c.reserved[0], field("reserved[0]")));
        OPAL_TRY(reserved_zero(context, c.reserved[1], field("reserved[1]")));
        sim::Collider r;
        r.type = sim::ColliderType(c.type);
        r.restitution = c.restitution;
        r.friction = c.friction;
        r.radius_scale = c.particle_radius_scale;
        for (int a = 0; a < 3; ++a) r.center[a] = c.center[a];
        switch (c.type) {
            case OPAL_PARTICLE_COLLIDER_PLANE:
                if (is_zero(c.normal, 3) || !(length3(c.normal) > 1e-30))
                    return invalid(context, OPAL_MESSAGE_PARTICLE_PLANE_NORMAL_ZERO,
                                   "%s is zero; a plane needs a normal", field("normal"));
                normalise(c.normal, r.normal);
                break;
            case OPAL_PARTICLE_COLLIDER_SPHERE:
                OPAL_TRY(positive(context, c.radius, kShapeSize, field("radius")));
                r.radius = c.radius;
                break;
            default: {
                for (int a = 0; a < 3; ++a) {
                    std::snprintf(name, sizeof name, "colliders[%u].half_extents[%d]", i, a);
                    OPAL_TRY(positive(context, c.half_extents[a], kShapeSize, name));
                    r.half_extents[a] = c.half_extents[a];
                }
                if (!(is_zero(c.axis_x, 3) && is_zero(c.axis_y, 3))) {
                    const double lx = length3(c.axis_x), ly = length3(c.axis_y);
                    const double dot = double(c.axis_x[0]) * c.axis_y[0] + double(c.axis_x[1]) * c.axis_y[1] +
                                       double(c.axis_x[2]) * c.axis_y[2];
                    if (std::fabs(lx - 1.0) > 1e-3 || std::fabs(ly - 1.0) > 1e-3 || std::fabs(dot) > 1e-3)
                        return invalid(context, OPAL_MESSAGE_PARTICLE_BOX_AXES_NOT_ORTHONORMAL,
                                       "colliders[%u].axis_x and axis_y are not orthonormal (lengths %g and %g, dot "
                                       "product %g; each within 1e-3)",
                                       i, lx, ly, dot);
                    float x[3], y[3];
                    normalise(c.axis_x, x);
                    // Gram-Schmidt, so the frame is orthonormal to float precision.
                    const float along = x[0] * c.axis_y[0] + x[1] * c.axis_y[1] + x[2] * c.axis_y[2];
                    const float rest[3] = {c.axis_y[0] - along * x[0], c.axis_y[1] - along * x[1],
                                           c.axis_y[2] - along * x[2]};
                    normalise(rest, y);
                    for (int a = 0; a < 3; ++a) {
                        r.axes[0][a] = x[a];
                        r.axes[1][a] = y[a];
                    }
                    r.axes[2][0] = x[1] * y[2] - x[2] * y[1];
                    r.axes[2][1] = x[2] * y[0] - x[0] * y[2];
                    r.axes[2][2] = x[0] * y[1] - x[1] * y[0];
                }
                break;
            }
        }
        out[i] = r;
    }
    return OPAL_OK;
}

Result read_particle_data(const Context* context, const opal_particle_data* data, uint32_t count, bool optional,
                          sim::HostValues* out) {
    *out = sim::HostValues{};
    if (!data && optional) return OPAL_OK;
    opal_particle_data d;
    OPAL_TRY(core::read_struct(context, data, OPAL_STRUCTURE_TYPE_PARTICLE_DATA,
                               sizeof(opal_particle_data), "data", &d));
    OPAL_TRY(core::walk_chain(context, d.header.next, "data->header.next", nullptr, 0, nullptr));
    struct Rule {
        const float* values;
        const char* name;
        enum { Any, NonNegative, Unit, Lifetime } kind;
        uint32_t id;  // the message id of a value the kind rejects
    };
    const uint32_t none = OPAL_MESSAGE_NONE;
    const Rule rules[sim::kAttributeCount] = {
        {d.position_x, "data->position_x", Rule::Any, none},
        {d.position_y, "data->position_y", Rule::Any, none},
        {d.position_z, "data->position_z", Rule::Any, none},
        {d.velocity_x, "data->velocity_x", Rule::Any, none},
        {d.velocity_y, "data->velocity_y", Rule::Any, none},
        {d.velocity_z, "data->velocity_z", Rule::Any, none},
        {d.radius, "data->radius", Rule::NonNegative, OPAL_MESSAGE_PARTICLE_RADIUS_NEGATIVE},
        {d.extinction, "data->extinction", Rule::NonNegative, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE},
        {d.albedo, "data->albedo", Rule::Unit, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE},
        {d.temperature, "data->temperature", Rule::NonNegative, OPAL_MESSAGE_PARTICLE_TEMPERATURE_NEGATIVE},
        {d.age, "data->age", Rule::NonNegative, OPAL_MESSAGE_PARTICLE_AGE_NEGATIVE},
        {d.lifetime, "data->lifetime", Rule::Lifetime, OPAL_MESSAGE_PARTICLE_LIFETIME_NEGATIVE},
        {d.detail_u, "data->detail_u", Rule::Any, none},
        {d.detail_v, "data->detail_v", Rule::Any, none},
        {d.detail_phase, "data->detail_phase", Rule::Any, none},
    };
    for (uint32_t a = 0; a < sim::kAttributeCount; ++a) {
        const Rule& rule = rules[a];
        if (!rule.values) continue;
        for (uint32_t i = 0; i < count; ++i) {
            const float v = rule.values[i];
            const bool infinite_lifetime = rule.kind == Rule::Lifetime && v == HUGE_VALF;
            if (!std::isfinite(v) && !infinite_lifetime)
                return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                  "%s[%u] is not finite (%g)%s", rule.name, i, double(v),
                                  rule.kind == Rule::Lifetime ? "; only +inf is allowed (immortal)" : "");
            if ((rule.kind == Rule::NonNegative || rule.kind == Rule::Lifetime) && v < 0.0f)
                return invalid(context, rule.id, "%s[%u] is %g; it must be >= 0", rule.name, i, double(v));
            if (rule.kind == Rule::Unit && !(v >= 0.0f && v <= 1.0f))
                return invalid(context, rule.id, "%s[%u] is %g; it must be in [0, 1]", rule.name, i, double(v));
        }
        out->arrays[a] = rule.values;
    }
    return OPAL_OK;
}

}  // namespace opal::capi
