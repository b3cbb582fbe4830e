// C ABI of the particle simulation (opal_particles.h, SIMULATION): systems owned by a context,
// argument checks (capi/particle_sim_checks.*), and the explosion preset; the simulation itself
// lives in particles/sim.
#include "capi/defaults.h"
#include "capi/guard.h"
#include "capi/particle_sim_checks.h"
#include "capi/particle_system.h"
#include "capi/threads.h"
#include "core/structs.h"
#include "particles/sim/explosion.h"
#include "particles/sim/radix_sort.h"

#include <opal/opal_particles.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <utility>
#include <vector>

using namespace opal;
namespace sim = opal::particles::sim;

namespace opal::capi {

const HandleKind kParticleSystemHandle = {"opal_particle_system",
                                          "opal_particle_system_create or opal_particle_explosion_create"};

core::Result check_particle_system(opal_particle_system system, const char* argument) {
    return check_handle(system, kParticleSystemHandle, argument);
}

}  // namespace opal::capi

namespace {

core::Result invalid(const core::Context* context, uint32_t id, const char* text) {
    return core::fail(context, OPAL_ERROR_INVALID_ARGUMENT, id, "%s", text);
}

// Allocates and constructs a system in the context's allocator; not yet registered.
core::Result new_system(opal_context context, const sim::SystemSettings& settings, uint32_t kind,
                        core::Owned<opal_particle_system_t>* out) {
    return capi::new_handle_object(context->core.allocator(), &context->core, capi::kParticleSystemHandle, out,
                                   context, settings, kind);
}

void delete_system(opal_particle_system_t* s) {
    core::OwnedDeleter{&s->context->core.allocator(), sizeof(opal_particle_system_t)}(s);
}

core::Result check_emitter_index(const opal_particle_system_t* s, uint32_t index) {
    if (index < s->system.emitter_count()) return OPAL_OK;
    return core::fail(&s->context->core, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_EMITTER_INDEX_OUT_OF_RANGE,
                      "index is %u but the system has %u emitter(s) (add them with opal_particle_system_add_emitter)",
                      index, s->system.emitter_count());
}

}  // namespace

extern "C" {

OPAL_DEFINE_DEFAULTS(opal_particle_dynamics_defaults, opal_particle_dynamics, OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS,
                     sizeof(opal_particle_dynamics), [](opal_particle_dynamics& d) {
                         const opal_struct_header header = d.header;
                         capi::particle_dynamics_defaults(&d);
                         d.header = header;
                     })

OPAL_DEFINE_DEFAULTS(opal_particle_system_desc_defaults, opal_particle_system_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_SYSTEM_DESC, sizeof(opal_particle_system_desc),
                     [](opal_particle_system_desc& d) {
                         d.capacity = 4096;
                         d.kind = OPAL_PARTICLE_KIND_SCATTERING;
                         d.max_substep = 1.0f / 60.0f;
                     })

OPAL_DEFINE_DEFAULTS(opal_particle_emitter_desc_defaults, opal_particle_emitter_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_EMITTER_DESC, sizeof(opal_particle_emitter_desc),
                     [](opal_particle_emitter_desc& d) {
                         d.shape = OPAL_PARTICLE_EMITTER_SHAPE_POINT;
                         for (int i = 0; i < 4; ++i) d.transform[5 * i] = 1.0f;
                         d.sphere_radius = 1.0f;
                         for (float& h : d.box_half_extents) h = 1.0f;
                         d.mode = OPAL_PARTICLE_EMISSION_BURST;
                         d.count = 16;
                         d.direction_mode = OPAL_PARTICLE_DIRECTION_RADIAL;
                         d.direction[1] = 1.0f;
                         d.cone_angle = 0.5f;
                         d.speed = {1.0f, 1.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
                         d.radius = {0.5f, 0.5f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
                         d.extinction = {0.4f, 0.4f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
                         d.albedo = {0.5f, 0.5f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
                         d.lifetime = {2.0f, 2.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
                     })

OPAL_API opal_result opal_particle_system_create(opal_context context, const opal_particle_system_desc* desc,
                                                 opal_particle_system* out) {
    return capi::guarded("opal_particle_system_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_context(context, "context"));
        const core::Context* ctx = &context->core;
        opal_particle_system_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_SYSTEM_DESC,
                                   sizeof(opal_particle_system_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        if (d.capacity == 0 || d.capacity > OPAL_PARTICLE_MAX_CAPACITY)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_CAPACITY_OUT_OF_RANGE,
                              "desc->capacity is %u; it must be 1..%u", d.capacity, OPAL_PARTICLE_MAX_CAPACITY);
        OPAL_TRY(core::check_enum(ctx, d.kind, 2, "desc->kind"));  // SCATTERING, FIRE (RENDERING)
        if (!std::isfinite(d.max_substep))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                              "desc->max_substep is not finite (%g)", double(d.max_substep));
        if (d.max_substep < 0.0f)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_MAX_SUBSTEP_NEGATIVE,
                              "desc->max_substep is %g; it must be >= 0", double(d.max_substep));
        sim::SystemSettings settings;
        if (d.dynamics) {
            OPAL_TRY(capi::read_particle_dynamics(ctx, d.dynamics, "desc->dynamics", &settings.dynamics));
        } else {
            opal_particle_dynamics defaults;
            capi::particle_dynamics_defaults(&defaults);
            OPAL_TRY(capi::read_particle_dynamics(ctx, &defaults, "desc->dynamics", &settings.dynamics));
        }
        settings.capacity = d.capacity;
        settings.seed = d.seed;
        settings.threads = capi::resolve_thread_count(d.thread_count);
        settings.max_substep = d.max_substep;
        core::Owned<opal_particle_system_t> s;
        OPAL_TRY(new_system(context, settings, d.kind, &s));
        *out = capi::publish_handle(std::move(s), capi::kParticleSystemHandle, context);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_destroy(opal_particle_system system) {
    return capi::guarded("opal_particle_system_destroy", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        capi::unregister_handle(system);
        delete_system(system);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_reset(opal_particle_system system) {
    return capi::guarded("opal_particle_system_reset", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        system->system.reset();
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_set_dynamics(opal_particle_system system,
                                                       const opal_particle_dynamics* dynamics) {
    return capi::guarded("opal_particle_system_set_dynamics", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        sim::Dynamics d;
        OPAL_TRY(capi::read_particle_dynamics(&system->context->core, dynamics, "dynamics", &d));
        system->system.set_dynamics(d);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_add_emitter(opal_particle_system system,
                                                      const opal_particle_emitter_desc* desc, uint32_t* index) {
    return capi::guarded("opal_particle_system_add_emitter", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        capi::EmitterInput input;
        OPAL_TRY(capi::read_particle_emitter(ctx, desc, &input));
        if (system->system.emitter_count() >= OPAL_PARTICLE_MAX_EMITTERS)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TOO_MANY_EMITTERS,
                              "system already has OPAL_PARTICLE_MAX_EMITTERS (%u) emitters",
                              OPAL_PARTICLE_MAX_EMITTERS);
        const uint32_t added =
            system->system.add_emitter(input.settings, input.mesh_positions, input.mesh_vertex_count,
                                       input.mesh_indices, input.mesh_triangle_count);
        if (index) *index = added;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_set_emitter(opal_particle_system system, uint32_t index,
                                                      const opal_particle_emitter_desc* desc) {
    return capi::guarded("opal_particle_system_set_emitter", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        OPAL_TRY(check_emitter_index(system, index));
        capi::EmitterInput input;
        OPAL_TRY(capi::read_particle_emitter(&system->context->core, desc, &input));
        system->system.set_emitter(index, input.settings, input.mesh_positions, input.mesh_vertex_count,
                                   input.mesh_indices, input.mesh_triangle_count);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_set_emitter_transform(opal_particle_system system, uint32_t index,
                                                                const float* transform) {
    return capi::guarded("opal_particle_system_set_emitter_transform", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        OPAL_TRY(check_emitter_index(system, index));
        float m[16];
        OPAL_TRY(capi::read_particle_transform(&system->context->core, transform, "transform", m));
        system->system.set_emitter_transform(index, m);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_emit(opal_particle_system system, uint32_t index, uint32_t count) {
    return capi::guarded("opal_particle_system_emit", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        OPAL_TRY(check_emitter_index(system, index));
        system->system.emit(index, count);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_set_colliders(opal_particle_system system,
                                                        const opal_particle_collider* colliders, uint32_t count) {
    return capi::guarded("opal_particle_system_set_colliders", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        if (count > OPAL_PARTICLE_MAX_COLLIDERS)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TOO_MANY_COLLIDERS,
                              "count is %u; a system takes at most OPAL_PARTICLE_MAX_COLLIDERS (%u) colliders", count,
                              OPAL_PARTICLE_MAX_COLLIDERS);
        if (count > 0) OPAL_TRY(core::check_not_null(ctx, colliders, "colliders"));
        sim::Collider converted[OPAL_PARTICLE_MAX_COLLIDERS];
        OPAL_TRY(capi::read_particle_colliders(ctx, colliders, count, converted));
        system->system.set_colliders(converted, count);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_step(opal_particle_system system, float dt) {
    return capi::guarded("opal_particle_system_step", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        if (!std::isfinite(dt))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "dt is not finite (%g)",
                              double(dt));
        if (dt < 0.0f)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_DT_NEGATIVE,
                              "dt is %g; it must be >= 0", double(dt));
        sim::System& s = system->system;
        const double substeps = sim::System::substep_count(dt, s.max_substep());
        if (substeps > OPAL_PARTICLE_MAX_SUBSTEPS)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TOO_MANY_SUBSTEPS,
                              "dt is %g s, which needs %.0f substeps of at most max_substep %g s; the limit is "
                              "OPAL_PARTICLE_MAX_SUBSTEPS (%u)",
                              double(dt), substeps, double(s.max_substep()), OPAL_PARTICLE_MAX_SUBSTEPS);
        s.step(dt);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_sample_air_velocity(opal_particle_system system, const float* points,
                                                              uint32_t count, float* out) {
    return capi::guarded("opal_particle_system_sample_air_velocity", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        if (count == 0) return OPAL_OK;
        const core::Context* ctx = &system->context->core;
        OPAL_TRY(core::check_not_null(ctx, points, "points"));
        OPAL_TRY(core::check_not_null(ctx, out, "out"));
        for (uint64_t i = 0; i < 3 * uint64_t(count); ++i)
            if (!std::isfinite(points[i]))
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                  "points[%llu] (point %llu) is not finite (%g)", (unsigned long long)i,
                                  (unsigned long long)(i / 3), double(points[i]));
        system->system.air_velocity(points, count, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_spawn(opal_particle_system system, const opal_particle_data* data,
                                                uint32_t count, uint32_t* first) {
    return capi::guarded("opal_particle_system_spawn", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        sim::System& s = system->system;
        sim::HostValues values;
        OPAL_TRY(capi::read_particle_data(ctx, data, count, true, &values));
        const uint32_t free = s.capacity() - s.count();
        if (count > free)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_CAPACITY_EXCEEDED,
                              "count is %u but the system has room for %u more (capacity %u, %u live)", count, free,
                              s.capacity(), s.count());
        if (first) *first = s.count();
        s.spawn(values, count);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_write(opal_particle_system system, uint32_t first, uint32_t count,
                                                const opal_particle_data* data) {
    return capi::guarded("opal_particle_system_write", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        sim::System& s = system->system;
        if (uint64_t(first) + count > s.count())
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_COUNT_OUT_OF_RANGE,
                              "first %u + count %u is beyond the %u live particles", first, count, s.count());
        sim::HostValues values;
        OPAL_TRY(capi::read_particle_data(ctx, data, count, false, &values));
        s.write(first, count, values);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_kill(opal_particle_system system, const uint32_t* indices,
                                               uint32_t count) {
    return capi::guarded("opal_particle_system_kill", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        if (count == 0) return OPAL_OK;
        const core::Context* ctx = &system->context->core;
        OPAL_TRY(core::check_not_null(ctx, indices, "indices"));
        sim::System& s = system->system;
        // Each live particle can be killed once, so a longer list is wrong before any of it is
        // read (and `count` bounds what is allocated and read below).
        if (count > s.count())
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_COUNT_OUT_OF_RANGE,
                              "count is %u, more than the %u live particles (each can be killed once)", count,
                              s.count());
        // (index, position in `indices`), sorted by index from highest to lowest.
        core::Vector<std::pair<uint32_t, uint32_t>> order(count, &system->context->core.allocator());
        for (uint32_t k = 0; k < count; ++k) {
            if (indices[k] >= s.count())
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_COUNT_OUT_OF_RANGE,
                                  "indices[%u] is %u, not below the %u live particles", k, indices[k], s.count());
            order[k] = {indices[k], k};
        }
        std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
            return a.first != b.first ? a.first > b.first : a.second < b.second;
        });
        core::Vector<uint32_t> sorted(count, &system->context->core.allocator());
        for (uint32_t k = 0; k < count; ++k) {
            if (k > 0 && order[k].first == order[k - 1].first)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_KILL_INDEX_REPEATED,
                                  "indices[%u] and indices[%u] are both %u; each particle can be killed once",
                                  order[k - 1].second, order[k].second, order[k].first);
            sorted[k] = order[k].first;
        }
        s.kill(sorted.data(), count);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_get_view(opal_particle_system system, opal_particle_view* view) {
    return capi::guarded("opal_particle_system_get_view", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        OPAL_TRY(core::check_output_struct(&system->context->core, view, OPAL_STRUCTURE_TYPE_PARTICLE_VIEW,
                                           sizeof(opal_particle_view), "view"));
        const sim::System& s = system->system;
        opal_particle_view v{};
        v.header = view->header;
        v.count = s.count();
        v.capacity = s.capacity();
        v.time = s.time();
        v.dropped = s.dropped();
        v.kind = system->kind;
        v.emitter_count = s.emitter_count();
        const float** floats[sim::kAttributeCount] = {
            &v.position_x, &v.position_y, &v.position_z, &v.velocity_x,  &v.velocity_y,
            &v.velocity_z, &v.radius,     &v.extinction, &v.albedo,      &v.temperature,
            &v.age,        &v.lifetime,   &v.detail_u,   &v.detail_v,    &v.detail_phase};
        for (uint32_t a = 0; a < sim::kAttributeCount; ++a) *floats[a] = s.attribute(sim::Attribute(a));
        v.id = s.ids();
        v.emitter = s.emitters();
        *view = v;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_system_sort_back_to_front(opal_particle_system system, const float* view_matrix,
                                                             uint32_t* order, uint32_t order_capacity) {
    return capi::guarded("opal_particle_system_sort_back_to_front", [&]() -> opal_result {
        OPAL_TRY(capi::check_particle_system(system, "system"));
        const core::Context* ctx = &system->context->core;
        OPAL_TRY(core::check_not_null(ctx, view_matrix, "view_matrix"));
        OPAL_TRY(core::check_finite(ctx, view_matrix, 16, "view_matrix"));
        sim::System& s = system->system;
        if (s.count() == 0) return OPAL_OK;
        OPAL_TRY(core::check_not_null(ctx, order, "order"));
        if (order_capacity < s.count())
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL,
                              "order_capacity is %u but %u particles are live", order_capacity, s.count());
        bool zero = true;
        for (int i = 0; i < 16; ++i) zero = zero && view_matrix[i] == 0.0f;
        // The third row of the view matrix (identity when all zero): view-space z.
        const float row[4] = {zero ? 0.0f : view_matrix[2], zero ? 0.0f : view_matrix[6],
                              zero ? 1.0f : view_matrix[10], zero ? 0.0f : view_matrix[14]};
        s.sort_by_depth(row, order);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_sort_keys(const float* keys, uint32_t count, uint32_t* order,
                                             uint32_t order_capacity) {
    return capi::guarded("opal_particle_sort_keys", [&]() -> opal_result {
        if (count == 0) return OPAL_OK;
        OPAL_TRY(core::check_not_null(nullptr, keys, "keys"));
        OPAL_TRY(core::check_not_null(nullptr, order, "order"));
        if (order_capacity < count)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL,
                              "order_capacity is %u, smaller than count %u", order_capacity, count);
        const uint32_t threads = sim::radix_sort_threads(count, capi::resolve_thread_count(0));
        std::vector<uint32_t> scratch(3 * size_t(count) + size_t(threads) * sim::kRadixBuckets);
        uint32_t* sort_keys = scratch.data();
        for (uint32_t i = 0; i < count; ++i) {
            if (std::isnan(keys[i]))
                return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                                  "keys[%u] is NaN; NaN has no place in an order", i);
            sort_keys[i] = sim::float_sort_key(keys[i]);
        }
        sim::radix_sort(sort_keys, sort_keys + count, sort_keys + 2 * size_t(count), sort_keys + 3 * size_t(count), count,
                        threads, order);
        return OPAL_OK;
    });
}

OPAL_DEFINE_DEFAULTS(opal_particle_explosion_desc_defaults, opal_particle_explosion_desc,
                     OPAL_STRUCTURE_TYPE_PARTICLE_EXPLOSION_DESC, sizeof(opal_particle_explosion_desc),
                     [](opal_particle_explosion_desc& d) {
                         d.scale = 1.0f;
                         d.up[1] = 1.0f;
                         d.count_scale = 1.0f;
                     })

OPAL_API opal_result opal_particle_explosion_create(opal_context context, const opal_particle_explosion_desc* desc,
                                                    opal_particle_system* out, uint32_t out_count) {
    return capi::guarded("opal_particle_explosion_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        for (uint32_t i = 0; i < std::min<uint32_t>(out_count, OPAL_PARTICLE_EXPLOSION_LAYER_COUNT); ++i)
            out[i] = nullptr;
        if (out_count < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL,
                              "out_count is %u; the explosion has OPAL_PARTICLE_EXPLOSION_LAYER_COUNT (%u) systems",
                              out_count, uint32_t(OPAL_PARTICLE_EXPLOSION_LAYER_COUNT));
        OPAL_TRY(capi::check_context(context, "context"));
        const core::Context* ctx = &context->core;
        opal_particle_explosion_desc d;
        OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_PARTICLE_EXPLOSION_DESC,
                                   sizeof(opal_particle_explosion_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(ctx, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        OPAL_TRY(core::check_finite(ctx, d.position, 3, "desc->position"));
        OPAL_TRY(core::check_finite(ctx, &d.scale, 1, "desc->scale"));
        OPAL_TRY(core::check_finite(ctx, d.up, 3, "desc->up"));
        OPAL_TRY(core::check_finite(ctx, &d.count_scale, 1, "desc->count_scale"));
        if (d.scale < 0.0f)
            return invalid(ctx, OPAL_MESSAGE_PARTICLE_EXPLOSION_SCALE_NEGATIVE,
                           "desc->scale is negative; it must be >= 0 (0 = 1)");
        if (d.count_scale < 0.0f || d.count_scale > 10000.0f)
            return invalid(ctx, OPAL_MESSAGE_PARTICLE_EXPLOSION_COUNT_SCALE_OUT_OF_RANGE,
                           "desc->count_scale is outside [0, 10000] (0 = 1)");
        if (d.reserved != 0)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                              "desc->reserved is %u; it must be 0", d.reserved);
        sim::ExplosionSettings e;
        for (int a = 0; a < 3; ++a) e.position[a] = d.position[a];
        e.scale = d.scale > 0.0f ? d.scale : 1.0f;
        const double up_length = std::sqrt(double(d.up[0]) * d.up[0] + double(d.up[1]) * d.up[1] +
                                           double(d.up[2]) * d.up[2]);
        if (up_length > 0.0) {
            if (!(up_length > 1e-30))
                return invalid(ctx, OPAL_MESSAGE_PARTICLE_DIRECTION_TOO_SHORT,
                               "desc->up is too short to give a direction");
            for (int a = 0; a < 3; ++a) e.up[a] = float(d.up[a] / up_length);
        }
        e.count_scale = d.count_scale > 0.0f ? d.count_scale : 1.0f;
        e.seed = d.seed;
        e.threads = capi::resolve_thread_count(d.thread_count);

        static const uint32_t kinds[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT] = {
            OPAL_PARTICLE_KIND_SCATTERING, OPAL_PARTICLE_KIND_FIRE, OPAL_PARTICLE_KIND_SCATTERING};
        // All three or none: the systems are registered only once every layer is made.
        core::Owned<opal_particle_system_t> made[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT];
        for (uint32_t layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer) {
            const sim::ExplosionLayerSettings settings = sim::explosion_layer(e, sim::ExplosionLayer(layer));
            OPAL_TRY(new_system(context, settings.system, kinds[layer], &made[layer]));
            made[layer]->system.add_emitter(settings.emitter, nullptr, 0, nullptr, 0);
            made[layer]->system.set_colliders(&settings.ground, 1);
        }
        for (uint32_t layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
            out[layer] = capi::publish_handle(std::move(made[layer]), capi::kParticleSystemHandle, context);
        return OPAL_OK;
    });
}

}  // extern "C"
