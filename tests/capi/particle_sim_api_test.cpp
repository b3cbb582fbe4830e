// Every entry point of the particle simulation (opal_particles.h, SIMULATION) with bad input:
// NULLs, wrong struct types and sizes, unknown chained structs, out-of-range enums, NaN/inf,
// capacity, stale handles, wrong order. Each must fail with the documented result and a
// message naming the argument, change nothing, and leave outputs NULL.
#include <opal/opal_particles.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

const float kNaN = std::nanf("");
const float kInf = HUGE_VALF;

class ParticleSimBadInput : public ::testing::Test {
protected:
    void SetUp() override {
        opal_context_desc desc;
        ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
        opal_particle_system_desc_defaults(&system_desc_);
        system_desc_.capacity = 8;
        ASSERT_EQ(opal_particle_system_create(context_, &system_desc_, &system_), OPAL_OK);
        opal_particle_emitter_desc_defaults(&emitter_);
        opal_particle_dynamics_defaults(&dynamics_);
        std::memset(&data_, 0, sizeof data_);
        data_.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA;
        data_.header.size = sizeof data_;
        std::memset(&view_, 0, sizeof view_);
        view_.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
        view_.header.size = sizeof view_;
    }
    void TearDown() override {
        if (system_) {
            EXPECT_EQ(opal_particle_system_destroy(system_), OPAL_OK);
        }
        EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
    }

    static void expect_rejected(opal_result result, uint32_t id, const char* argument,
                                opal_result expected = OPAL_ERROR_INVALID_ARGUMENT) {
        EXPECT_EQ(result, expected) << argument;
        EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
            << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
    }

    opal_result create(opal_particle_system* out) { return opal_particle_system_create(context_, &system_desc_, out); }
    opal_result add() { return opal_particle_system_add_emitter(system_, &emitter_, nullptr); }
    uint32_t count() {
        EXPECT_EQ(opal_particle_system_get_view(system_, &view_), OPAL_OK);
        return view_.count;
    }
    // A system destroyed again: its handle is stale.
    opal_particle_system stale() {
        opal_particle_system s = nullptr;
        EXPECT_EQ(create(&s), OPAL_OK);
        EXPECT_EQ(opal_particle_system_destroy(s), OPAL_OK);
        return s;
    }

    opal_context context_ = nullptr;
    opal_particle_system system_ = nullptr;
    opal_particle_system_desc system_desc_;
    opal_particle_emitter_desc emitter_;
    opal_particle_dynamics dynamics_;
    opal_particle_data data_;
    opal_particle_view view_;
};

TEST_F(ParticleSimBadInput, DefaultsRejectNull) {
    expect_rejected(opal_particle_system_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_particle_dynamics_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "dynamics");
    expect_rejected(opal_particle_emitter_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_particle_explosion_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
}

TEST_F(ParticleSimBadInput, SystemCreate) {
    opal_particle_system out = reinterpret_cast<opal_particle_system>(1);
    expect_rejected(opal_particle_system_create(context_, &system_desc_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_particle_system_create(nullptr, &system_desc_, &out), OPAL_MESSAGE_NULL_ARGUMENT, "context");
    EXPECT_EQ(out, nullptr);
    expect_rejected(opal_particle_system_create(reinterpret_cast<opal_context>(&out), &system_desc_, &out),
                    OPAL_MESSAGE_INVALID_HANDLE, "context");
    expect_rejected(opal_particle_system_create(context_, nullptr, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    system_desc_.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS;
    expect_rejected(create(&out), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc->header.type");
    opal_particle_system_desc_defaults(&system_desc_);
    system_desc_.header.size = 8;
    expect_rejected(create(&out), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc->header.size");
    opal_particle_system_desc_defaults(&system_desc_);
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    system_desc_.header.next = &unknown;
    expect_rejected(create(&out), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    opal_particle_system_desc_defaults(&system_desc_);
    system_desc_.capacity = 0;
    expect_rejected(create(&out), OPAL_MESSAGE_PARTICLE_CAPACITY_OUT_OF_RANGE, "desc->capacity");
    system_desc_.capacity = OPAL_PARTICLE_MAX_CAPACITY + 1;
    expect_rejected(create(&out), OPAL_MESSAGE_PARTICLE_CAPACITY_OUT_OF_RANGE, "desc->capacity");
    opal_particle_system_desc_defaults(&system_desc_);
    system_desc_.kind = 2;
    expect_rejected(create(&out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->kind");
    opal_particle_system_desc_defaults(&system_desc_);
    system_desc_.max_substep = kNaN;
    expect_rejected(create(&out), OPAL_MESSAGE_NOT_FINITE, "desc->max_substep");
    system_desc_.max_substep = -0.01f;
    expect_rejected(create(&out), OPAL_MESSAGE_PARTICLE_MAX_SUBSTEP_NEGATIVE, "desc->max_substep");
    EXPECT_EQ(out, nullptr);
}

TEST_F(ParticleSimBadInput, Dynamics) {
    struct Case {
        void (*mutate)(opal_particle_dynamics*);
        uint32_t id;
        const char* argument;
    };
    const Case cases[] = {
        {[](opal_particle_dynamics* d) { d->header.type = 0; }, OPAL_MESSAGE_WRONG_STRUCT_TYPE, "dynamics"},
        {[](opal_particle_dynamics* d) { d->header.size = 20; }, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "dynamics"},
        {[](opal_particle_dynamics* d) { d->gravity[2] = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "dynamics->gravity[2]"},
        {[](opal_particle_dynamics* d) { d->drag = -1.0f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE, "dynamics->drag"},
        {[](opal_particle_dynamics* d) { d->drag = kInf; }, OPAL_MESSAGE_NOT_FINITE, "dynamics->drag"},
        {[](opal_particle_dynamics* d) { d->wind[0] = kInf; }, OPAL_MESSAGE_NOT_FINITE, "dynamics->wind[0]"},
        {[](opal_particle_dynamics* d) { d->buoyancy = -0.1f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE, "dynamics->buoyancy"},
        {[](opal_particle_dynamics* d) { d->up[1] = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "dynamics->up[1]"},
        {[](opal_particle_dynamics* d) {
             d->up[0] = 1e-35f;
             d->up[1] = 0.0f;
         },
         OPAL_MESSAGE_PARTICLE_DIRECTION_TOO_SHORT, "dynamics->up is too short"},
        {[](opal_particle_dynamics* d) { d->ambient_temperature = -3.0f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE,
         "dynamics->ambient_temperature"},
        {[](opal_particle_dynamics* d) { d->cooling_time = -1.0f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE,
         "dynamics->cooling_time"},
        {[](opal_particle_dynamics* d) { d->radius_growth = kNaN; }, OPAL_MESSAGE_NOT_FINITE,
         "dynamics->radius_growth"},
        {[](opal_particle_dynamics* d) { d->turbulence_amplitude = -1.0f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE,
         "dynamics->turbulence_amplitude"},
        {[](opal_particle_dynamics* d) { d->turbulence_frequency = -1.0f; }, OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE,
         "dynamics->turbulence_frequency"},
        {[](opal_particle_dynamics* d) { d->turbulence_octaves = OPAL_PARTICLE_MAX_OCTAVES + 1; },
         OPAL_MESSAGE_PARTICLE_TURBULENCE_OCTAVES_OUT_OF_RANGE, "dynamics->turbulence_octaves"},
        {[](opal_particle_dynamics* d) { d->reserved = 1; }, OPAL_MESSAGE_RESERVED_NOT_ZERO, "dynamics->reserved"},
    };
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    for (const Case& c : cases) {
        opal_particle_dynamics_defaults(&dynamics_);
        c.mutate(&dynamics_);
        expect_rejected(opal_particle_system_set_dynamics(system_, &dynamics_), c.id, c.argument);
        system_desc_.dynamics = &dynamics_;
        opal_particle_system out = nullptr;
        const std::string nested = std::string("desc->") + c.argument;
        expect_rejected(create(&out), c.id, nested.c_str());
        EXPECT_EQ(out, nullptr);
    }
    opal_particle_dynamics_defaults(&dynamics_);
    dynamics_.header.next = &unknown;
    expect_rejected(opal_particle_system_set_dynamics(system_, &dynamics_), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                    "dynamics->header.next");
    expect_rejected(opal_particle_system_set_dynamics(system_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "dynamics");
    expect_rejected(opal_particle_system_set_dynamics(nullptr, &dynamics_), OPAL_MESSAGE_NULL_ARGUMENT, "system");
}

TEST_F(ParticleSimBadInput, StaleAndNullHandles) {
    const opal_particle_system gone = stale();
    const float m[16] = {};
    const float point[3] = {0, 0, 0};
    float out[3];
    uint32_t order[8];
    const uint32_t index = 0;
    opal_particle_collider collider;
    std::memset(&collider, 0, sizeof collider);
    for (opal_particle_system s : {gone, static_cast<opal_particle_system>(nullptr)}) {
        const uint32_t id = s ? OPAL_MESSAGE_INVALID_HANDLE : OPAL_MESSAGE_NULL_ARGUMENT;
        expect_rejected(opal_particle_system_destroy(s), id, "system");
        expect_rejected(opal_particle_system_reset(s), id, "system");
        expect_rejected(opal_particle_system_set_dynamics(s, &dynamics_), id, "system");
        expect_rejected(opal_particle_system_add_emitter(s, &emitter_, nullptr), id, "system");
        expect_rejected(opal_particle_system_set_emitter(s, 0, &emitter_), id, "system");
        expect_rejected(opal_particle_system_set_emitter_transform(s, 0, m), id, "system");
        expect_rejected(opal_particle_system_emit(s, 0, 1), id, "system");
        expect_rejected(opal_particle_system_set_colliders(s, &collider, 1), id, "system");
        expect_rejected(opal_particle_system_step(s, 0.1f), id, "system");
        expect_rejected(opal_particle_system_sample_air_velocity(s, point, 1, out), id, "system");
        expect_rejected(opal_particle_system_spawn(s, nullptr, 1, nullptr), id, "system");
        expect_rejected(opal_particle_system_write(s, 0, 0, &data_), id, "system");
        expect_rejected(opal_particle_system_kill(s, &index, 1), id, "system");
        expect_rejected(opal_particle_system_get_view(s, &view_), id, "system");
        expect_rejected(opal_particle_system_sort_back_to_front(s, m, order, 8), id, "system");
    }
}

TEST_F(ParticleSimBadInput, Emitters) {
    expect_rejected(opal_particle_system_add_emitter(system_, nullptr, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    struct Case {
        void (*mutate)(opal_particle_emitter_desc*);
        uint32_t id;
        const char* argument;
    };
    static const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    static const float line[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    static const float bad_positions[9] = {0, 0, 0, 1, 0, 0, 0, kNaN, 0};
    static const uint32_t triangle[3] = {0, 1, 2};
    static const uint32_t out_of_range[3] = {0, 1, 3};
    auto mesh = [](opal_particle_emitter_desc* e) {
        e->shape = OPAL_PARTICLE_EMITTER_SHAPE_MESH_SURFACE;
        e->mesh_positions = positions;
        e->mesh_indices = triangle;
        e->mesh_vertex_count = 3;
        e->mesh_triangle_count = 1;
    };
    static void (*const make_mesh)(opal_particle_emitter_desc*) = mesh;
    const Case cases[] = {
        {[](opal_particle_emitter_desc* e) { e->header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA; },
         OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc->header.type"},
        {[](opal_particle_emitter_desc* e) { e->header.size = 16; }, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
         "desc->header.size"},
        {[](opal_particle_emitter_desc* e) { e->shape = 4; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->shape"},
        {[](opal_particle_emitter_desc* e) { e->flags = 2; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->flags"},
        {[](opal_particle_emitter_desc* e) { e->transform[5] = kNaN; }, OPAL_MESSAGE_NOT_FINITE,
         "desc->transform[5]"},
        {[](opal_particle_emitter_desc* e) { e->transform[3] = 0.5f; }, OPAL_MESSAGE_PARTICLE_TRANSFORM_NOT_AFFINE,
         "desc->transform"},
        {[](opal_particle_emitter_desc* e) { e->transform[5] = 0.0f; }, OPAL_MESSAGE_PARTICLE_TRANSFORM_SINGULAR,
         "desc->transform"},
        {[](opal_particle_emitter_desc* e) {
             e->shape = OPAL_PARTICLE_EMITTER_SHAPE_SPHERE;
             e->sphere_radius = 0.0f;
         },
         OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE, "desc->sphere_radius"},
        {[](opal_particle_emitter_desc* e) { e->sphere_radius = kInf; }, OPAL_MESSAGE_NOT_FINITE,
         "desc->sphere_radius"},
        {[](opal_particle_emitter_desc* e) {
             e->shape = OPAL_PARTICLE_EMITTER_SHAPE_BOX;
             e->box_half_extents[1] = -1.0f;
         },
         OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE, "desc->box_half_extents[1]"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_positions = nullptr;
         },
         OPAL_MESSAGE_NULL_ARGUMENT, "desc->mesh_positions"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_indices = nullptr;
         },
         OPAL_MESSAGE_NULL_ARGUMENT, "desc->mesh_indices"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_vertex_count = 0;
         },
         OPAL_MESSAGE_PARTICLE_MESH_SIZE_OUT_OF_RANGE, "desc->mesh_vertex_count"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_triangle_count = 0;
         },
         OPAL_MESSAGE_PARTICLE_MESH_SIZE_OUT_OF_RANGE, "desc->mesh_triangle_count"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_indices = out_of_range;
         },
         OPAL_MESSAGE_PARTICLE_MESH_INDEX_OUT_OF_RANGE, "desc->mesh_indices[2] (triangle 0)"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_positions = bad_positions;
         },
         OPAL_MESSAGE_NOT_FINITE, "desc->mesh_positions[7]"},
        {[](opal_particle_emitter_desc* e) {
             make_mesh(e);
             e->mesh_positions = line;
         },
         OPAL_MESSAGE_PARTICLE_MESH_AREA_INVALID, "total area"},
        {[](opal_particle_emitter_desc* e) { e->mode = 2; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->mode"},
        {[](opal_particle_emitter_desc* e) { e->start_time = -1.0; }, OPAL_MESSAGE_PARTICLE_START_TIME_NEGATIVE,
         "desc->start_time"},
        {[](opal_particle_emitter_desc* e) { e->start_time = double(kNaN); }, OPAL_MESSAGE_NOT_FINITE,
         "desc->start_time"},
        {[](opal_particle_emitter_desc* e) { e->rate = -5.0f; }, OPAL_MESSAGE_PARTICLE_RATE_OUT_OF_RANGE, "desc->rate"},
        {[](opal_particle_emitter_desc* e) { e->rate = 2e9f; }, OPAL_MESSAGE_PARTICLE_RATE_OUT_OF_RANGE, "desc->rate"},
        {[](opal_particle_emitter_desc* e) { e->duration = kInf; }, OPAL_MESSAGE_NOT_FINITE, "desc->duration"},
        {[](opal_particle_emitter_desc* e) { e->duration = -1.0f; }, OPAL_MESSAGE_PARTICLE_DURATION_NEGATIVE,
         "desc->duration"},
        {[](opal_particle_emitter_desc* e) { e->direction_mode = 2; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
         "desc->direction_mode"},
        {[](opal_particle_emitter_desc* e) { e->direction[0] = kNaN; }, OPAL_MESSAGE_NOT_FINITE,
         "desc->direction[0]"},
        {[](opal_particle_emitter_desc* e) { e->cone_angle = 4.0f; }, OPAL_MESSAGE_PARTICLE_CONE_ANGLE_OUT_OF_RANGE,
         "desc->cone_angle"},
        {[](opal_particle_emitter_desc* e) { e->velocity_offset[2] = kInf; }, OPAL_MESSAGE_NOT_FINITE,
         "desc->velocity_offset[2]"},
        {[](opal_particle_emitter_desc* e) { e->speed.min = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "desc->speed.min"},
        {[](opal_particle_emitter_desc* e) { e->speed.max = -2.0f; }, OPAL_MESSAGE_PARTICLE_RANGE_INVERTED, "desc->speed.max"},
        {[](opal_particle_emitter_desc* e) { e->speed.distribution = 3; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
         "desc->speed.distribution"},
        {[](opal_particle_emitter_desc* e) { e->speed.reserved = 1; }, OPAL_MESSAGE_RESERVED_NOT_ZERO,
         "desc->speed.reserved"},
        {[](opal_particle_emitter_desc* e) { e->radius.min = -0.5f; }, OPAL_MESSAGE_PARTICLE_RADIUS_NEGATIVE,
         "desc->radius.min"},
        {[](opal_particle_emitter_desc* e) {
             e->radius = {0.0f, 1.0f, OPAL_PARTICLE_DISTRIBUTION_LOG_UNIFORM, 0};
         },
         OPAL_MESSAGE_PARTICLE_LOG_UNIFORM_MIN_NOT_POSITIVE, "desc->radius.min"},
        {[](opal_particle_emitter_desc* e) { e->extinction.min = -0.1f; }, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE,
         "desc->extinction.min"},
        {[](opal_particle_emitter_desc* e) { e->albedo.max = 1.5f; }, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE,
         "desc->albedo.max"},
        {[](opal_particle_emitter_desc* e) { e->temperature.min = -1.0f; }, OPAL_MESSAGE_PARTICLE_TEMPERATURE_NEGATIVE,
         "desc->temperature.min"},
        {[](opal_particle_emitter_desc* e) { e->lifetime.max = kInf; }, OPAL_MESSAGE_NOT_FINITE,
         "desc->lifetime.max"},
        {[](opal_particle_emitter_desc* e) { e->reserved = 1; }, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved"},
    };
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    ASSERT_EQ(add(), OPAL_OK);
    for (const Case& c : cases) {
        opal_particle_emitter_desc_defaults(&emitter_);
        c.mutate(&emitter_);
        expect_rejected(add(), c.id, c.argument);
        expect_rejected(opal_particle_system_set_emitter(system_, 0, &emitter_), c.id, c.argument);
    }
    opal_particle_emitter_desc_defaults(&emitter_);
    emitter_.header.next = &unknown;
    expect_rejected(add(), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    EXPECT_EQ(count(), 0u);
    EXPECT_EQ(view_.emitter_count, 1u) << "no failed call added an emitter";
    // Wrong order: emitter indices that do not exist (yet).
    opal_particle_emitter_desc_defaults(&emitter_);
    const float m[16] = {};
    expect_rejected(opal_particle_system_set_emitter(system_, 1, &emitter_), OPAL_MESSAGE_PARTICLE_EMITTER_INDEX_OUT_OF_RANGE, "index");
    expect_rejected(opal_particle_system_set_emitter_transform(system_, 1, m), OPAL_MESSAGE_PARTICLE_EMITTER_INDEX_OUT_OF_RANGE, "index");
    expect_rejected(opal_particle_system_emit(system_, 1, 3), OPAL_MESSAGE_PARTICLE_EMITTER_INDEX_OUT_OF_RANGE, "index");
    expect_rejected(opal_particle_system_set_emitter_transform(system_, 0, nullptr), OPAL_MESSAGE_NULL_ARGUMENT,
                    "transform");
    float bad[16] = {};
    bad[14] = kNaN;
    expect_rejected(opal_particle_system_set_emitter_transform(system_, 0, bad), OPAL_MESSAGE_NOT_FINITE,
                    "transform[14]");
    // The emitter limit.
    for (uint32_t i = 1; i < OPAL_PARTICLE_MAX_EMITTERS; ++i) ASSERT_EQ(add(), OPAL_OK);
    expect_rejected(add(), OPAL_MESSAGE_PARTICLE_TOO_MANY_EMITTERS, "OPAL_PARTICLE_MAX_EMITTERS");
}

TEST_F(ParticleSimBadInput, Colliders) {
    opal_particle_collider base;
    std::memset(&base, 0, sizeof base);
    base.type = OPAL_PARTICLE_COLLIDER_PLANE;
    base.normal[1] = 1.0f;
    struct Case {
        void (*mutate)(opal_particle_collider*);
        uint32_t id;
        const char* argument;
    };
    const Case cases[] = {
        {[](opal_particle_collider* c) { c->type = 3; }, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "colliders[1].type"},
        {[](opal_particle_collider* c) { c->restitution = 1.5f; }, OPAL_MESSAGE_PARTICLE_COLLIDER_COEFFICIENT_OUT_OF_RANGE,
         "colliders[1].restitution"},
        {[](opal_particle_collider* c) { c->friction = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "colliders[1].friction"},
        {[](opal_particle_collider* c) { c->particle_radius_scale = -1.0f; }, OPAL_MESSAGE_PARTICLE_COLLIDER_RADIUS_SCALE_NEGATIVE,
         "colliders[1].particle_radius_scale"},
        {[](opal_particle_collider* c) { c->center[2] = kInf; }, OPAL_MESSAGE_NOT_FINITE, "colliders[1].center[2]"},
        {[](opal_particle_collider* c) { c->normal[1] = 0.0f; }, OPAL_MESSAGE_PARTICLE_PLANE_NORMAL_ZERO, "colliders[1].normal"},
        {[](opal_particle_collider* c) {
             c->type = OPAL_PARTICLE_COLLIDER_SPHERE;
             c->radius = 0.0f;
         },
         OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE, "colliders[1].radius"},
        {[](opal_particle_collider* c) {
             c->type = OPAL_PARTICLE_COLLIDER_BOX;
             c->half_extents[0] = c->half_extents[1] = 1.0f;
         },
         OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE, "colliders[1].half_extents[2]"},
        {[](opal_particle_collider* c) {
             c->type = OPAL_PARTICLE_COLLIDER_BOX;
             c->half_extents[0] = c->half_extents[1] = c->half_extents[2] = 1.0f;
             c->axis_x[0] = 1.0f;
             c->axis_y[0] = 1.0f;
         },
         OPAL_MESSAGE_PARTICLE_BOX_AXES_NOT_ORTHONORMAL, "colliders[1].axis_x and axis_y are not orthonormal"},
        {[](opal_particle_collider* c) { c->reserved[1] = 2; }, OPAL_MESSAGE_RESERVED_NOT_ZERO,
         "colliders[1].reserved[1]"},
    };
    for (const Case& c : cases) {
        opal_particle_collider colliders[2] = {base, base};
        c.mutate(&colliders[1]);
        expect_rejected(opal_particle_system_set_colliders(system_, colliders, 2), c.id, c.argument);
    }
    expect_rejected(opal_particle_system_set_colliders(system_, nullptr, 1), OPAL_MESSAGE_NULL_ARGUMENT, "colliders");
    std::vector<opal_particle_collider> many(OPAL_PARTICLE_MAX_COLLIDERS + 1, base);
    expect_rejected(opal_particle_system_set_colliders(system_, many.data(), uint32_t(many.size())),
                    OPAL_MESSAGE_PARTICLE_TOO_MANY_COLLIDERS, "count");
    EXPECT_EQ(opal_particle_system_set_colliders(system_, nullptr, 0), OPAL_OK);
}

TEST_F(ParticleSimBadInput, Step) {
    expect_rejected(opal_particle_system_step(system_, kNaN), OPAL_MESSAGE_NOT_FINITE, "dt");
    expect_rejected(opal_particle_system_step(system_, kInf), OPAL_MESSAGE_NOT_FINITE, "dt");
    expect_rejected(opal_particle_system_step(system_, -0.1f), OPAL_MESSAGE_PARTICLE_DT_NEGATIVE, "dt");
    // 1/60 s substeps: 100 s would take 6000 of them.
    expect_rejected(opal_particle_system_step(system_, 100.0f), OPAL_MESSAGE_PARTICLE_TOO_MANY_SUBSTEPS,
                    "OPAL_PARTICLE_MAX_SUBSTEPS");
    ASSERT_EQ(opal_particle_system_get_view(system_, &view_), OPAL_OK);
    EXPECT_EQ(view_.time, 0.0) << "failed steps take no time";
    EXPECT_EQ(opal_particle_system_step(system_, 0.0f), OPAL_OK);
}

TEST_F(ParticleSimBadInput, SpawnWriteKill) {
    uint32_t first = 77;
    expect_rejected(opal_particle_system_spawn(system_, nullptr, 9, &first), OPAL_MESSAGE_PARTICLE_CAPACITY_EXCEEDED, "count");
    EXPECT_EQ(first, 77u);
    opal_particle_data wrong = data_;
    wrong.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
    expect_rejected(opal_particle_system_spawn(system_, &wrong, 1, nullptr), OPAL_MESSAGE_WRONG_STRUCT_TYPE,
                    "data->header.type");
    wrong = data_;
    wrong.header.size = 12;
    expect_rejected(opal_particle_system_spawn(system_, &wrong, 1, nullptr), OPAL_MESSAGE_WRONG_STRUCT_SIZE,
                    "data->header.size");
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    wrong = data_;
    wrong.header.next = &unknown;
    expect_rejected(opal_particle_system_spawn(system_, &wrong, 1, nullptr), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                    "data->header.next");
    struct Case {
        const float** field;
        float value;
        uint32_t id;
        const char* argument;
    };
    opal_particle_data d = data_;
    const Case cases[] = {
        {&d.position_y, kNaN, OPAL_MESSAGE_NOT_FINITE, "data->position_y[1]"},
        {&d.velocity_z, kInf, OPAL_MESSAGE_NOT_FINITE, "data->velocity_z[1]"},
        {&d.radius, -1.0f, OPAL_MESSAGE_PARTICLE_RADIUS_NEGATIVE, "data->radius[1]"},
        {&d.extinction, -0.5f, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE, "data->extinction[1]"},
        {&d.albedo, 1.25f, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE, "data->albedo[1]"},
        {&d.temperature, -2.0f, OPAL_MESSAGE_PARTICLE_TEMPERATURE_NEGATIVE, "data->temperature[1]"},
        {&d.age, kInf, OPAL_MESSAGE_NOT_FINITE, "data->age[1]"},
        {&d.age, -1.0f, OPAL_MESSAGE_PARTICLE_AGE_NEGATIVE, "data->age[1]"},
        {&d.lifetime, -kInf, OPAL_MESSAGE_NOT_FINITE, "data->lifetime[1]"},
        {&d.lifetime, -1.0f, OPAL_MESSAGE_PARTICLE_LIFETIME_NEGATIVE, "data->lifetime[1]"},
        {&d.detail_phase, kNaN, OPAL_MESSAGE_NOT_FINITE, "data->detail_phase[1]"},
    };
    ASSERT_EQ(opal_particle_system_spawn(system_, nullptr, 3, nullptr), OPAL_OK);
    for (const Case& c : cases) {
        d = data_;
        const float values[2] = {0.5f, c.value};
        *c.field = values;
        expect_rejected(opal_particle_system_spawn(system_, &d, 2, nullptr), c.id, c.argument);
        expect_rejected(opal_particle_system_write(system_, 1, 2, &d), c.id, c.argument);
    }
    EXPECT_EQ(count(), 3u);
    const float infinite[1] = {kInf};
    d = data_;
    d.lifetime = infinite;
    EXPECT_EQ(opal_particle_system_write(system_, 0, 1, &d), OPAL_OK) << "+inf lifetime: immortal";
    expect_rejected(opal_particle_system_write(system_, 0, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "data");
    expect_rejected(opal_particle_system_write(system_, 2, 2, &data_), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "first");
    expect_rejected(opal_particle_system_write(system_, 0xFFFFFFFFu, 2, &data_), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "first");
    expect_rejected(opal_particle_system_kill(system_, nullptr, 1), OPAL_MESSAGE_NULL_ARGUMENT, "indices");
    const uint32_t beyond[2] = {0, 3};
    expect_rejected(opal_particle_system_kill(system_, beyond, 2), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "indices[1]");
    const uint32_t twice[3] = {2, 0, 2};
    expect_rejected(opal_particle_system_kill(system_, twice, 3), OPAL_MESSAGE_PARTICLE_KILL_INDEX_REPEATED,
                    "indices[0] and indices[2]");
    // More indices than live particles: refused before `indices` is read past its 1 element
    // (AddressSanitizer sees any read) or anything is allocated for the count.
    const uint32_t one[1] = {0};
    expect_rejected(opal_particle_system_kill(system_, one, 4), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "count");
    expect_rejected(opal_particle_system_kill(system_, one, 0x10000000u), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "count");
    expect_rejected(opal_particle_system_kill(system_, one, 0xFFFFFFFFu), OPAL_MESSAGE_COUNT_OUT_OF_RANGE, "count");
    EXPECT_EQ(count(), 3u) << "failed kills remove nothing";
    EXPECT_EQ(opal_particle_system_kill(system_, nullptr, 0), OPAL_OK);
}

TEST_F(ParticleSimBadInput, ViewSampleAndSort) {
    expect_rejected(opal_particle_system_get_view(system_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "view");
    opal_particle_view v = view_;
    v.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA;
    expect_rejected(opal_particle_system_get_view(system_, &v), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "view");
    v = view_;
    v.header.size = 40;
    expect_rejected(opal_particle_system_get_view(system_, &v), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "view");

    const float points[6] = {0, 0, 0, 1, kNaN, 0};
    float out[6];
    expect_rejected(opal_particle_system_sample_air_velocity(system_, nullptr, 1, out), OPAL_MESSAGE_NULL_ARGUMENT,
                    "points");
    expect_rejected(opal_particle_system_sample_air_velocity(system_, points, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT,
                    "out");
    expect_rejected(opal_particle_system_sample_air_velocity(system_, points, 2, out), OPAL_MESSAGE_NOT_FINITE,
                    "points[4] (point 1)");

    float m[16] = {};
    uint32_t order[8];
    EXPECT_EQ(opal_particle_system_sort_back_to_front(system_, m, nullptr, 0), OPAL_OK) << "no particles";
    ASSERT_EQ(opal_particle_system_spawn(system_, nullptr, 4, nullptr), OPAL_OK);
    expect_rejected(opal_particle_system_sort_back_to_front(system_, nullptr, order, 8), OPAL_MESSAGE_NULL_ARGUMENT,
                    "view_matrix");
    expect_rejected(opal_particle_system_sort_back_to_front(system_, m, nullptr, 8), OPAL_MESSAGE_NULL_ARGUMENT,
                    "order");
    expect_rejected(opal_particle_system_sort_back_to_front(system_, m, order, 3), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL,
                    "order_capacity");
    m[10] = kInf;
    expect_rejected(opal_particle_system_sort_back_to_front(system_, m, order, 8), OPAL_MESSAGE_NOT_FINITE,
                    "view_matrix[10]");

    const float keys[2] = {1.0f, 2.0f};
    expect_rejected(opal_particle_sort_keys(nullptr, 2, order, 8), OPAL_MESSAGE_NULL_ARGUMENT, "keys");
    expect_rejected(opal_particle_sort_keys(keys, 2, nullptr, 8), OPAL_MESSAGE_NULL_ARGUMENT, "order");
    expect_rejected(opal_particle_sort_keys(keys, 2, order, 1), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL, "order_capacity");
}

TEST_F(ParticleSimBadInput, Explosion) {
    opal_particle_explosion_desc desc;
    opal_particle_explosion_desc_defaults(&desc);
    opal_particle_system out[3] = {system_, system_, system_};
    expect_rejected(opal_particle_explosion_create(context_, &desc, nullptr, 3), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_particle_explosion_create(context_, &desc, out, 2), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL, "out_count");
    EXPECT_EQ(out[0], nullptr);
    EXPECT_EQ(out[1], nullptr);
    expect_rejected(opal_particle_explosion_create(nullptr, &desc, out, 3), OPAL_MESSAGE_NULL_ARGUMENT, "context");
    expect_rejected(opal_particle_explosion_create(context_, nullptr, out, 3), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    struct Case {
        void (*mutate)(opal_particle_explosion_desc*);
        uint32_t id;
        const char* argument;
    };
    const Case cases[] = {
        {[](opal_particle_explosion_desc* d) { d->header.type = 1; }, OPAL_MESSAGE_WRONG_STRUCT_TYPE,
         "desc->header.type"},
        {[](opal_particle_explosion_desc* d) { d->header.size = 24; }, OPAL_MESSAGE_WRONG_STRUCT_SIZE,
         "desc->header.size"},
        {[](opal_particle_explosion_desc* d) { d->position[1] = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "desc->position[1]"},
        {[](opal_particle_explosion_desc* d) { d->scale = kInf; }, OPAL_MESSAGE_NOT_FINITE, "desc->scale"},
        {[](opal_particle_explosion_desc* d) { d->scale = -1.0f; }, OPAL_MESSAGE_PARTICLE_EXPLOSION_SCALE_NEGATIVE, "desc->scale"},
        {[](opal_particle_explosion_desc* d) { d->up[0] = kNaN; }, OPAL_MESSAGE_NOT_FINITE, "desc->up[0]"},
        {[](opal_particle_explosion_desc* d) { d->count_scale = -2.0f; }, OPAL_MESSAGE_PARTICLE_EXPLOSION_COUNT_SCALE_OUT_OF_RANGE,
         "desc->count_scale"},
        {[](opal_particle_explosion_desc* d) { d->count_scale = 1e5f; }, OPAL_MESSAGE_PARTICLE_EXPLOSION_COUNT_SCALE_OUT_OF_RANGE,
         "desc->count_scale"},
        {[](opal_particle_explosion_desc* d) { d->reserved = 3; }, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved"},
    };
    for (const Case& c : cases) {
        opal_particle_explosion_desc_defaults(&desc);
        c.mutate(&desc);
        expect_rejected(opal_particle_explosion_create(context_, &desc, out, 3), c.id, c.argument);
        for (opal_particle_system s : out) EXPECT_EQ(s, nullptr);
    }
    opal_struct_header unknown = {999, sizeof(opal_struct_header), nullptr};
    opal_particle_explosion_desc_defaults(&desc);
    desc.header.next = &unknown;
    expect_rejected(opal_particle_explosion_create(context_, &desc, out, 3), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                    "desc->header.next");
}

// A context whose allocator fails: creation reports OUT_OF_MEMORY and leaves nothing behind.
TEST(ParticleSimOutOfMemory, CreationFailsCleanly) {
    struct Budget {
        size_t left;
        size_t live;
    } budget{1u << 20, 0};
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    desc.allocate = [](size_t size, size_t alignment, void* user) -> void* {
        Budget* b = static_cast<Budget*>(user);
        if (size > b->left) return nullptr;
        b->left -= size;
        ++b->live;
        return std::aligned_alloc(alignment < 16 ? 16 : alignment, (size + 15) / 16 * 16 + 16);
    };
    desc.free = [](void* memory, size_t size, void* user) {
        Budget* b = static_cast<Budget*>(user);
        b->left += size;
        --b->live;
        std::free(memory);
    };
    desc.allocator_user_data = &budget;
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&desc, &context), OPAL_OK);
    const size_t live = budget.live;
    opal_particle_system_desc sd;
    opal_particle_system_desc_defaults(&sd);
    sd.capacity = 1u << 20;  // 72 MiB of arrays, over the 1 MiB budget
    opal_particle_system s = reinterpret_cast<opal_particle_system>(1);
    EXPECT_EQ(opal_particle_system_create(context, &sd, &s), OPAL_ERROR_OUT_OF_MEMORY);
    EXPECT_EQ(s, nullptr);
    EXPECT_EQ(budget.live, live) << "nothing left allocated";
    opal_particle_explosion_desc ed;
    opal_particle_explosion_desc_defaults(&ed);
    ed.count_scale = 5000.0f;
    opal_particle_system out[3];
    EXPECT_EQ(opal_particle_explosion_create(context, &ed, out, 3), OPAL_ERROR_OUT_OF_MEMORY);
    EXPECT_EQ(budget.live, live);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
}

}  // namespace
