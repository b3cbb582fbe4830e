// Bad input to every ParticleFX rendering entry point (opal_particles.h, RENDERING), on the
// null backend: NULLs, wrong struct type/size, chained structs, stale handles, enums, counts,
// NaN/inf and out-of-range array elements (named with their index). Each must return the
// documented error with a message naming the argument, write nothing to outputs, and leave
// the renderer usable.
#include "capi/handles.h"
#include "particles/render/renderer.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_particles.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace {

class ParticleRenderBadInput : public ::testing::Test {
protected:
    void SetUp() override {
        opal_context_desc desc;
        ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
        opal_null_backend_desc null_desc;
        opal_null_backend_desc_defaults(&null_desc);
        ASSERT_EQ(opal_backend_create_null(context_, &null_desc, &backend_), OPAL_OK);
        renderer_desc_ = {};
        renderer_desc_.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(renderer_desc_), nullptr};
        renderer_desc_.max_particles = 4;
        opal_frame_desc_defaults(&frame_);
        ASSERT_EQ(opal_particle_draw_desc_defaults(&draw_), OPAL_OK);
        draw_.count = 2;
        draw_.position_x = x_;
        draw_.position_y = y_;
        draw_.position_z = z_;
        draw_.radius = radius_;
        draw_.extinction = extinction_;
        draw_.albedo = albedo_;
    }
    void TearDown() override {
        if (renderer_) {
            EXPECT_EQ(opal_particle_renderer_destroy(renderer_), OPAL_OK);
        }
        EXPECT_EQ(opal_backend_destroy(backend_), OPAL_OK);
        EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
    }

    static void expect_rejected(opal_result result, uint32_t id, const char* argument) {
        EXPECT_EQ(result, OPAL_ERROR_INVALID_ARGUMENT) << argument;
        EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
            << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
    }

    void expect_create_rejected(const opal_particle_renderer_desc& desc, uint32_t id, const char* argument) {
        opal_particle_renderer out = reinterpret_cast<opal_particle_renderer>(this);
        expect_rejected(opal_particle_renderer_create(backend_, &desc, &out), id, argument);
        EXPECT_EQ(out, nullptr) << argument;
    }

    void create() {
        ASSERT_EQ(opal_particle_renderer_create(backend_, &renderer_desc_, &renderer_), OPAL_OK)
            << opal_get_last_error_message();
    }

    void expect_render_rejected(const opal_particle_draw_desc& desc, uint32_t id, const char* argument) {
        expect_rejected(opal_particle_renderer_render(renderer_, &frame_, &desc), id, argument);
    }

    opal_context context_ = nullptr;
    opal_backend backend_ = nullptr;
    opal_particle_renderer renderer_ = nullptr;
    opal_particle_renderer_desc renderer_desc_;
    opal_frame_desc frame_;
    opal_particle_draw_desc draw_;
    float x_[2] = {0.0f, 0.5f}, y_[2] = {0.0f, 0.2f}, z_[2] = {-5.0f, -6.0f};
    float radius_[2] = {1.0f, 0.5f}, extinction_[2] = {1.0f, 0.4f}, albedo_[2] = {0.5f, 0.9f};
    float temperature_[2] = {2000.0f, 3000.0f};
};

TEST_F(ParticleRenderBadInput, CreateRejectsBadArguments) {
    opal_particle_renderer out = nullptr;
    expect_rejected(opal_particle_renderer_create(backend_, &renderer_desc_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_particle_renderer_create(nullptr, &renderer_desc_, &out), OPAL_MESSAGE_NULL_ARGUMENT, "backend");
    EXPECT_EQ(out, nullptr);
    expect_rejected(opal_particle_renderer_create(reinterpret_cast<opal_backend>(&out), &renderer_desc_, &out),
                    OPAL_MESSAGE_INVALID_HANDLE, "backend");
    expect_rejected(opal_particle_renderer_create(backend_, nullptr, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_particle_renderer_desc d = renderer_desc_;
    d.header.type = OPAL_STRUCTURE_TYPE_FRAME_DESC;
    expect_create_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    d = renderer_desc_;
    d.header.size = 4;
    expect_create_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = renderer_desc_;
    d.header.next = &frame_;
    expect_create_rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = renderer_desc_;
    d.max_particles = OPAL_PARTICLE_RENDER_MAX_PARTICLES + 1;
    expect_create_rejected(d, OPAL_MESSAGE_PARTICLE_MAX_PARTICLES_OUT_OF_RANGE, "desc->max_particles");
    d = renderer_desc_;
    d.reserved = 1;
    expect_create_rejected(d, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    d = renderer_desc_;
    d.blackbody_scale = 7;
    expect_create_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "black-body table");
    d = renderer_desc_;
    d.min_temperature = 3000.0f;
    d.max_temperature = 2000.0f;
    expect_create_rejected(d, OPAL_MESSAGE_PARTICLE_TEMPERATURE_RANGE_INVERTED, "black-body table");
    d = renderer_desc_;
    d.min_temperature = 100.0f;  // below OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE
    d.max_temperature = 2000.0f;
    expect_create_rejected(d, OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE, "black-body table");
    d = renderer_desc_;
    d.reference_temperature = 2000.0f;  // only with RELATIVE_LUMINANCE
    expect_create_rejected(d, OPAL_MESSAGE_PARTICLE_REFERENCE_TEMPERATURE_UNUSED, "black-body table");
    // A zero desc (apart from its header) is valid, and the renderer counts as a live object.
    opal_particle_renderer_desc zero = {};
    zero.header = renderer_desc_.header;
    ASSERT_EQ(opal_particle_renderer_create(backend_, &zero, &out), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_backend_destroy(backend_), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_OBJECTS_STILL_ALIVE);
    // The message names what is alive: a particle renderer, not PRT lighting.
    const std::string message = opal_get_last_error_message();
    EXPECT_NE(message.find("1 opal_particle_renderer"), std::string::npos) << message;
    EXPECT_EQ(message.find("opal_prt_lighting"), std::string::npos) << message;
    EXPECT_EQ(opal_particle_renderer_destroy(out), OPAL_OK);
}

TEST_F(ParticleRenderBadInput, DestroyRejectsStaleHandles) {
    expect_rejected(opal_particle_renderer_destroy(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "renderer");
    create();
    opal_particle_renderer stale = renderer_;
    ASSERT_EQ(opal_particle_renderer_destroy(renderer_), OPAL_OK);
    renderer_ = nullptr;
    expect_rejected(opal_particle_renderer_destroy(stale), OPAL_MESSAGE_INVALID_HANDLE, "renderer");
    expect_rejected(opal_particle_renderer_render(stale, &frame_, &draw_), OPAL_MESSAGE_INVALID_HANDLE, "renderer");
}

TEST_F(ParticleRenderBadInput, RenderRejectsBadArguments) {
    expect_rejected(opal_particle_draw_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_particle_renderer_render(nullptr, &frame_, &draw_), OPAL_MESSAGE_NULL_ARGUMENT, "renderer");
    create();
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &draw_), OPAL_OK) << opal_get_last_error_message();
    expect_rejected(opal_particle_renderer_render(renderer_, nullptr, &draw_), OPAL_MESSAGE_NULL_ARGUMENT, "frame");
    expect_rejected(opal_particle_renderer_render(renderer_, &frame_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_frame_desc bad_frame = frame_;
    bad_frame.view[3] = NAN;
    expect_rejected(opal_particle_renderer_render(renderer_, &bad_frame, &draw_), OPAL_MESSAGE_NOT_FINITE, "view");

    opal_particle_draw_desc d = draw_;
    d.header.type = OPAL_STRUCTURE_TYPE_FRAME_DESC;
    expect_render_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    d = draw_;
    d.header.size = 8;
    expect_render_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = draw_;
    d.header.next = &frame_;
    expect_render_rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = draw_;
    d.kind = 3;
    expect_render_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->kind");
    d = draw_;
    d.billboard_mode = 4;
    expect_render_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->billboard_mode");
    d = draw_;
    d.density_profile = 3;
    expect_render_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->density_profile");
    d.density_profile = OPAL_PARTICLE_DENSITY_PROFILE_LINEAR;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    d = draw_;
    d.phase_function = 2;
    expect_render_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->phase_function");
    d = draw_;
    d.phase_g = 1.0f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "desc->phase_g");
    d.phase_g = NAN;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->phase_g");
    d = draw_;
    d.count = 5;  // the renderer holds 4
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_BATCH_TOO_LARGE, "desc->count");
    d = draw_;
    d.position_y = nullptr;
    expect_render_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->position_y");
    d = draw_;
    d.albedo = nullptr;
    expect_render_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->albedo");
    d = draw_;
    d.kind = OPAL_PARTICLE_KIND_FIRE;  // fire needs temperatures, not albedos
    d.albedo = nullptr;
    expect_render_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->temperature");
    d.temperature = temperature_;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    d = draw_;
    d.light_irradiance[1] = 1.0f;  // lit, but no direction
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_LIGHT_DIRECTION_ZERO, "desc->light_direction");
    d.light_irradiance[1] = -1.0f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE, "desc->light_irradiance[1]");
    d = draw_;
    d.light_direction[2] = INFINITY;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->light_direction");
    d = draw_;
    d.ambient_radiance[0] = NAN;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->ambient_radiance");
    d = draw_;
    d.emission_scale = -1.0f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_EMISSION_NEGATIVE, "desc->emission_scale");
    d = draw_;
    d.soft_distance = -1.0f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_SOFT_DISTANCE_NEGATIVE, "desc->soft_distance");
    d = draw_;
    d.reserved = 1;
    expect_render_rejected(d, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");

    // Array elements, named with their index.
    float bad[2] = {1.0f, NAN};
    d = draw_;
    d.position_z = bad;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->position_z[1]");
    const float far_away[2] = {1.0f, -3.2e38f};  // finite, but beyond +/-3e38
    d = draw_;
    d.position_x = far_away;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_VALUE_TOO_LARGE, "desc->position_x[1]");
    const float zero_radius[2] = {1.0f, 0.0f};
    d = draw_;
    d.radius = zero_radius;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_RADIUS_NOT_POSITIVE, "desc->radius[1]");
    const float negative[2] = {-0.5f, 1.0f};
    d = draw_;
    d.extinction = negative;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE, "desc->extinction[0]");
    const float too_bright[2] = {0.5f, 1.5f};
    d = draw_;
    d.albedo = too_bright;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE, "desc->albedo[1]");
    d = draw_;
    d.kind = OPAL_PARTICLE_KIND_FIRE;
    d.temperature = bad;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->temperature[1]");

    // Nothing above broke the renderer; count 0 draws nothing and needs no arrays.
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &draw_), OPAL_OK) << opal_get_last_error_message();
    opal_particle_draw_desc empty;
    opal_particle_draw_desc_defaults(&empty);
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &empty), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(ParticleRenderBadInput, DetailAndHeatFields) {
    create();
    opal_particle_draw_desc d = draw_;
    d.detail_mode = 2;
    expect_render_rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->detail_mode");
    d = draw_;
    d.detail_opacity = 1.5f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_OPACITY_OUT_OF_RANGE, "desc->detail_opacity");
    d.detail_opacity = NAN;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->detail_opacity");
    d = draw_;
    d.detail_temperature = INFINITY;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->detail_temperature");
    d = draw_;
    d.detail_time = NAN;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->detail_time");
    d = draw_;
    d.detail_size = -0.5f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_SIZE_NEGATIVE, "desc->detail_size");
    d = draw_;
    d.heat_weight = -1.0f;
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NEGATIVE, "desc->heat_weight");
    d.heat_weight = 1.0f;  // SCATTERING writes no heat
    expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NOT_ZERO, "desc->heat_weight");
    float phases[2] = {0.25f, NAN};
    d = draw_;
    d.detail_phase = phases;
    expect_render_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->detail_phase[1]");
    phases[1] = 0.75f;
    d.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    d.detail_opacity = 1.0f;
    d.detail_time = -3.75f;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    // FIRE with heat and HEAT (albedo and temperature not needed) draw; then the shimmer.
    d.kind = OPAL_PARTICLE_KIND_FIRE;
    d.temperature = temperature_;
    d.heat_weight = 2.0f;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    d = draw_;
    d.kind = OPAL_PARTICLE_KIND_HEAT;
    d.albedo = nullptr;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    // Heat of another size while heat is pending: INVALID_STATE, and the pending heat stays.
    d.resolution_divisor = 4;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PARTICLE_HEAT_TARGET_MISMATCH));
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "apply the shimmer first"), nullptr)
        << opal_get_last_error_message();
    opal_particle_heat_shimmer_desc shimmer;
    ASSERT_EQ(opal_particle_heat_shimmer_desc_defaults(&shimmer), OPAL_OK);
    EXPECT_EQ(shimmer.strength, 4.0f);
    EXPECT_EQ(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &shimmer), OPAL_OK)
        << opal_get_last_error_message();
    // Consumed: heat of the other size is fine now, and a shimmer without heat records nothing.
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &shimmer), OPAL_OK);
    EXPECT_EQ(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &shimmer), OPAL_OK);
    // An older desc (ending at reserved2) draws without detail or heat.
    opal_particle_draw_desc old = draw_;
    old.header.size = uint32_t(offsetof(opal_particle_draw_desc, detail_mode));
    old.detail_mode = 99;  // beyond the host's size: not read
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &old), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(ParticleRenderBadInput, ShimmerRejectsBadArguments) {
    opal_particle_heat_shimmer_desc desc;
    expect_rejected(opal_particle_heat_shimmer_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_particle_heat_shimmer_desc_defaults(&desc);
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(nullptr, &frame_, &desc), OPAL_MESSAGE_NULL_ARGUMENT,
                    "renderer");
    create();
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, nullptr, &desc), OPAL_MESSAGE_NULL_ARGUMENT,
                    "frame");
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT,
                    "desc");
    opal_particle_heat_shimmer_desc d = desc;
    d.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DRAW_DESC;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &d), OPAL_MESSAGE_WRONG_STRUCT_TYPE,
                    "desc");
    d = desc;
    d.header.next = &frame_;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &d),
                    OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = desc;
    d.strength = -1.0f;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &d), OPAL_MESSAGE_PARTICLE_SHIMMER_STRENGTH_NEGATIVE,
                    "desc->strength");
    d.strength = NAN;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &d), OPAL_MESSAGE_NOT_FINITE,
                    "desc->strength");
    d = desc;
    d.reserved = 3;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &frame_, &d), OPAL_MESSAGE_RESERVED_NOT_ZERO,
                    "desc->reserved");
    opal_frame_desc bad_frame = frame_;
    bad_frame.projection[0] = INFINITY;
    expect_rejected(opal_particle_renderer_apply_heat_shimmer(renderer_, &bad_frame, &desc), OPAL_MESSAGE_NOT_FINITE,
                    "projection");
}

TEST_F(ParticleRenderBadInput, SetDetailVolumeRejectsBadArguments) {
    opal_particle_detail_volume_desc desc;
    expect_rejected(opal_particle_detail_volume_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_particle_detail_volume_desc_defaults(&desc);
    expect_rejected(opal_particle_renderer_set_detail_volume(nullptr, &desc), OPAL_MESSAGE_NULL_ARGUMENT, "renderer");
    create();
    expect_rejected(opal_particle_renderer_set_detail_volume(renderer_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    auto rejected = [&](const opal_particle_detail_volume_desc& d, uint32_t id, const char* argument) {
        expect_rejected(opal_particle_renderer_set_detail_volume(renderer_, &d), id, argument);
    };
    opal_particle_detail_volume_desc d = desc;
    d.header.size = 12;
    rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = desc;
    d.header.next = &frame_;
    rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = desc;
    d.width = 4;  // one size given, the others 0
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_VOLUME_SIZE_OUT_OF_RANGE, "desc->height");
    d.height = d.depth = OPAL_PARTICLE_DETAIL_MAX_SIZE + 1;
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_VOLUME_SIZE_OUT_OF_RANGE, "desc->height");
    std::vector<float> texels(4 * 4 * 6 * 3, 1.0f);
    d = desc;
    d.width = d.height = 4;
    d.depth = 6;
    d.texels = texels.data();
    d.value_count = uint32_t(texels.size());
    d.channels = 2;
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_CHANNELS_INVALID, "desc->channels");
    d.channels = 3;
    d.value_count = uint32_t(texels.size()) - 1;
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_COUNT_TOO_SMALL, "desc->value_count");
    d.value_count = uint32_t(texels.size());
    d.frames_x = 7;  // more frames across than there are
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_FRAMES_X_TOO_LARGE, "desc->frames_x");
    d.frames_x = 4;  // a 4 x 2 flipbook of 6 frames needs 8 frames of room
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_COUNT_TOO_SMALL, "desc->value_count");
    d.frames_x = 0;
    texels[40] = NAN;
    rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->texels[40]");
    texels[40] = 70000.0f;
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_TEXEL_OUT_OF_RANGE, "desc->texels[40]");
    texels[40] = -2.0f;  // a heat channel may be negative (40 = texel 13, channel 1)
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &d), OPAL_OK) << opal_get_last_error_message();
    texels[39] = -0.5f;  // v may not (texel 13, channel 0)
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_NEGATIVE, "desc->texels[39]");
    texels[39] = 0.5f;
    // A flipbook of 3 x 2 frames; procedural volumes of other sizes and seeds.
    d.frames_x = 3;
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &d), OPAL_OK) << opal_get_last_error_message();
    d = desc;
    d.width = 16;
    d.height = 8;
    d.depth = 3;
    d.seed = 99;
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &d), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &desc), OPAL_OK) << opal_get_last_error_message();
    // The renderer still draws with detail.
    opal_particle_draw_desc draw = draw_;
    draw.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    draw.detail_opacity = 0.5f;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &draw), OPAL_OK) << opal_get_last_error_message();
}

// The detail volume and texture are replaced only between frames: a host callback that runs while
// the backend records (here simulated by the backend's flag) gets INVALID_STATE and nothing changes.
TEST_F(ParticleRenderBadInput, DetailIsNotSetInsideAFrame) {
    create();
    opal_particle_detail_volume_desc volume;
    ASSERT_EQ(opal_particle_detail_volume_desc_defaults(&volume), OPAL_OK);
    opal_particle_detail_texture_desc texture;
    ASSERT_EQ(opal_particle_detail_texture_desc_defaults(&texture), OPAL_OK);
    texture.gl_texture = 7;
    texture.width = texture.height = texture.depth = 2;
    backend_->in_frame = true;
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &volume), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PARTICLE_DETAIL_SET_IN_FRAME));
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer_, &texture), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PARTICLE_DETAIL_SET_IN_FRAME));
    backend_->in_frame = false;
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &volume), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer_, &texture), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(ParticleRenderBadInput, ResolutionDivisor) {
    create();
    // 0, 1, 2 and 4 draw; 2 and 4 through the reduced-resolution targets (made on first use).
    const uint32_t good[4] = {0, 1, 2, 4};
    for (uint32_t k : good) {
        opal_particle_draw_desc d = draw_;
        d.resolution_divisor = k;
        EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &d), OPAL_OK)
            << k << ": " << opal_get_last_error_message();
    }
    const uint32_t bad[5] = {3, 5, 8, 16, 0xFFFFFFFFu};
    for (uint32_t k : bad) {
        opal_particle_draw_desc d = draw_;
        d.resolution_divisor = k;
        expect_render_rejected(d, OPAL_MESSAGE_PARTICLE_RESOLUTION_DIVISOR_INVALID, "desc->resolution_divisor");
    }
    opal_particle_draw_desc d = draw_;
    d.resolution_divisor = 2;
    d.reserved2 = 1;
    expect_render_rejected(d, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved2");

    // A desc from before the fields were appended (header.size ends at `reserved`) is valid and
    // draws at full resolution; the bytes beyond its size are not read.
    struct {
        opal_particle_draw_desc desc;
        uint32_t poison = 0xFFFFFFFFu;
    } old = {draw_};
    old.desc.header.size = uint32_t(offsetof(opal_particle_draw_desc, resolution_divisor));
    old.desc.resolution_divisor = 3;
    old.desc.reserved2 = 7;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &old.desc), OPAL_OK) << opal_get_last_error_message();
    // One byte short of that is still rejected.
    d = draw_;
    d.header.size = uint32_t(offsetof(opal_particle_draw_desc, resolution_divisor)) - 4;
    expect_render_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
}

TEST_F(ParticleRenderBadInput, SetDetailTextureRejectsBadArguments) {
    opal_particle_detail_texture_desc desc;
    expect_rejected(opal_particle_detail_texture_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    ASSERT_EQ(opal_particle_detail_texture_desc_defaults(&desc), OPAL_OK);
    EXPECT_EQ(desc.header.type, uint32_t(OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_TEXTURE_DESC));
    EXPECT_EQ(desc.header.size, uint32_t(sizeof(desc)));
    EXPECT_EQ(desc.gl_texture | desc.vk_image | desc.vk_image_view, 0u);
    EXPECT_EQ(desc.width + desc.height + desc.depth + desc.reserved, 0u);
    // The null backend reads nothing: a handle and the size suffice.
    desc.gl_texture = 7;
    desc.width = 8;
    desc.height = 4;
    desc.depth = 2;
    expect_rejected(opal_particle_renderer_set_detail_texture(nullptr, &desc), OPAL_MESSAGE_NULL_ARGUMENT, "renderer");
    create();
    expect_rejected(opal_particle_renderer_set_detail_texture(renderer_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    auto rejected = [&](const opal_particle_detail_texture_desc& d, uint32_t id, const char* argument) {
        expect_rejected(opal_particle_renderer_set_detail_texture(renderer_, &d), id, argument);
    };
    opal_particle_detail_texture_desc d = desc;
    d.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_VOLUME_DESC;
    rejected(d, OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    d = desc;
    d.header.size = 16;
    rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = desc;
    d.header.next = &frame_;
    rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = desc;
    d.reserved = 1;
    rejected(d, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    d = desc;
    d.gl_texture = 0;
    rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->gl_texture");
    const char* size_names[3] = {"desc->width", "desc->height", "desc->depth"};
    for (int k = 0; k < 3; ++k) {
        d = desc;
        (k == 0 ? d.width : k == 1 ? d.height : d.depth) = 0;
        rejected(d, OPAL_MESSAGE_ZERO_SIZE, size_names[k]);
    }
    // The host-resource form: an opal_host_texture with a backend struct chained.
    opal_gl_texture gl = {{OPAL_STRUCTURE_TYPE_GL_TEXTURE, sizeof(opal_gl_texture), nullptr}, 7, 0};
    opal_host_texture host = {{OPAL_STRUCTURE_TYPE_HOST_TEXTURE, sizeof(opal_host_texture), &gl},
                              OPAL_HOST_TEXTURE_TYPE_3D, 8, 4, 2};
    opal_particle_detail_texture_desc by_resource;
    ASSERT_EQ(opal_particle_detail_texture_desc_defaults(&by_resource), OPAL_OK);
    by_resource.texture = &host;
    d = by_resource;
    d.gl_texture = 7;
    rejected(d, OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_AMBIGUOUS, "desc->texture is given");
    opal_host_texture bad = host;
    bad.type = OPAL_HOST_TEXTURE_TYPE_2D;
    d = by_resource;
    d.texture = &bad;
    rejected(d, OPAL_MESSAGE_HOST_TEXTURE_TYPE, "desc->texture->type");
    bad = host;
    bad.type = 7;
    rejected(d, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->texture->type");
    bad = host;
    bad.header.next = nullptr;
    rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->texture->header.next");
    bad = host;
    bad.depth = 0;
    rejected(d, OPAL_MESSAGE_ZERO_SIZE, "desc->texture");
    opal_gl_texture unnamed = gl;
    unnamed.name = 0;
    bad = host;
    bad.header.next = &unnamed;
    rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "opal_gl_texture.name");
    bad = host;
    bad.header.next = &frame_;  // a frame desc is no texture struct
    rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->texture->header.next");
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer_, &by_resource), OPAL_OK)
        << opal_get_last_error_message();

    // A stale renderer.
    opal_particle_renderer stale = reinterpret_cast<opal_particle_renderer>(&d);
    expect_rejected(opal_particle_renderer_set_detail_texture(stale, &desc), OPAL_MESSAGE_INVALID_HANDLE, "renderer");

    // Accepted (a GL name or a VkImage: the null backend takes either), then replaced by a CPU
    // volume and back; the renderer draws with each.
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer_, &desc), OPAL_OK) << opal_get_last_error_message();
    opal_particle_draw_desc draw = draw_;
    draw.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    draw.detail_opacity = 0.5f;
    draw.heat_weight = 0.0f;
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &draw), OPAL_OK) << opal_get_last_error_message();
    opal_particle_detail_volume_desc volume;
    opal_particle_detail_volume_desc_defaults(&volume);
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &volume), OPAL_OK) << opal_get_last_error_message();
    d = desc;
    d.gl_texture = 0;
    d.vk_image = 0x1234;
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer_, &d), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_particle_renderer_render(renderer_, &frame_, &draw), OPAL_OK) << opal_get_last_error_message();
    // The host's texture is not counted as Opal's memory.
    opal_memory_usage usage = {};
    usage.header = {OPAL_STRUCTURE_TYPE_MEMORY_USAGE, sizeof(usage), nullptr};
    ASSERT_EQ(opal_backend_get_memory_usage(backend_, &usage), OPAL_OK);
    const uint64_t with_host_texture = usage.texture_bytes;
    EXPECT_EQ(opal_particle_renderer_set_detail_volume(renderer_, &volume), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_backend_get_memory_usage(backend_, &usage), OPAL_OK);
    EXPECT_EQ(usage.texture_bytes - with_host_texture,
              uint64_t(OPAL_PARTICLE_DETAIL_PROCEDURAL_WIDTH) * OPAL_PARTICLE_DETAIL_PROCEDURAL_HEIGHT *
                  OPAL_PARTICLE_DETAIL_PROCEDURAL_DEPTH * 8u);
}

}  // namespace

namespace {

// The renderer's back-to-front order (the simulation's radix sort on inverted keys) is the one
// std::stable_sort gives by depth, largest first, equal depths in array order: with repeated,
// negative, +-0 and very large depths.
TEST(ParticleRenderSort, BackToFrontEqualsAStableSortByDepth) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pick(0, 40);
    for (uint32_t count : {1u, 2u, 17u, 1000u, 65536u}) {
        std::vector<float> depths(count);
        for (uint32_t i = 0; i < count; ++i) {
            const int k = pick(rng);
            depths[i] = k == 0 ? -0.0f : k == 1 ? 0.0f : k == 2 ? 3.0e38f : k == 3 ? -2.5f : float(k % 9) * 0.75f - 1.0f;
        }
        std::vector<uint32_t> expected(count), order(count), scratch(3 * size_t(count) + 2048);
        for (uint32_t i = 0; i < count; ++i) expected[i] = i;
        std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) { return depths[a] > depths[b]; });
        opal::particles::render::back_to_front(depths.data(), count, scratch.data(), scratch.data() + count,
                                               scratch.data() + 2 * size_t(count), scratch.data() + 3 * size_t(count),
                                               order.data());
        EXPECT_EQ(order, expected) << count << " particles";
    }
}

}  // namespace
