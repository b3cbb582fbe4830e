// The GL state contract of opal_gl.h for ParticleFX rendering: the host moves the state a
// particle render touches (program, vertex array, the uniform and storage bindings 0..3 the
// billboard shaders use, texture unit 3 and its sampler, blending, depth, cull, polygon mode,
// viewport, scissor, clip control) away from GL's defaults; every opal_particle_renderer_*
// call leaves every entry of the documented state table unchanged, raises no GL error, and
// draws the same picture as on default state.
#include "gl_state_fixture.h"
#include "core/math.h"

#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_particles.h>

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace opal;

constexpr uint32_t kWidth = 40, kHeight = 36;

class ParticleRenderGlState : public test::GlStateFixture {
protected:
    ParticleRenderGlState() : GlStateFixture(kWidth, kHeight) {}

    void set_host_state() {
        use_host_program_and_vertex_array();
        GLint align = 0;
        gl_.GetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &align);
        for (uint32_t i = 0; i < 4; ++i) {
            gl_.BindBufferRange(GL_UNIFORM_BUFFER, i, make_buffer(1024 + 2 * align), align, 256);
            gl_.BindBufferRange(GL_SHADER_STORAGE_BUFFER, i, make_buffer(1024 + 2 * align), align, 128);
        }
        gl_.CreateTextures(GL_TEXTURE_2D, 1, &texture_);
        gl_.TextureStorage2D(texture_, 1, GL_RGBA8, 4, 4);
        gl_.BindTextureUnit(3, texture_);
        gl_.CreateSamplers(1, &sampler_);
        gl_.BindSampler(3, sampler_);
        gl_.ActiveTexture(GL_TEXTURE5);
        gl_.ViewportIndexedf(0, 2, 3, 11, 13);
        gl_.ScissorIndexed(0, 1, 2, 3, 4);
        gl_.Enable(GL_SCISSOR_TEST);
        gl_.Enablei(GL_BLEND, 0);
        gl_.BlendFuncSeparatei(0, GL_DST_COLOR, GL_ONE, GL_ZERO, GL_SRC_ALPHA);
        gl_.BlendEquationSeparatei(0, GL_FUNC_REVERSE_SUBTRACT, GL_MAX);
        gl_.ColorMaski(0, GL_TRUE, GL_FALSE, GL_TRUE, GL_FALSE);
        gl_.Enable(GL_DEPTH_TEST);
        gl_.DepthFunc(GL_NEVER);
        gl_.Enable(GL_CULL_FACE);
        gl_.CullFace(GL_FRONT_AND_BACK);
        gl_.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        gl_.ClipControl(GL_UPPER_LEFT, GL_ZERO_TO_ONE);
        gl_.Enable(GL_RASTERIZER_DISCARD);
        // Without Opal setting its own, these changed particle output by one half-float step
        // (provoking vertex) and moved depth (offsets llvmpipe applies to filled triangles).
        gl_.ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);
        gl_.Enable(GL_POLYGON_OFFSET_LINE);
        gl_.Enable(GL_POLYGON_OFFSET_POINT);
        gl_.PolygonOffset(4.0f, 4.0f);
        ASSERT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    }

    // A frame of the host's targets with the tests' camera (the host's frame begins here).
    opal_frame_desc begin_host_frame() {
        const core::Mat4 projection = core::mat4_perspective(0.9f, float(kWidth) / kHeight, 0.3f, 20.0f, false, false, false);
        opal_frame_desc frame;
        opal_frame_desc_defaults(&frame);
        frame.header.next = host_->begin_frame();
        std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
        return frame;
    }

    // Creates a renderer, draws two batches (new and cached pipeline; spherical and planar)
    // and destroys it; with `expected`, checks the GL state after every call.
    void run(opal_backend backend, const backends::gl::StateSnapshot* expected) {
        const auto check = [&](const char* call) {
            if (expected) {
                EXPECT_EQ(test::state_differences(*expected, capture(), limits_), "") << call << " changed the host's GL state";
            }
        };
        opal_particle_renderer_desc desc = {};
        desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(desc), nullptr};
        opal_particle_renderer renderer = nullptr;
        ASSERT_EQ(opal_particle_renderer_create(backend, &desc, &renderer), OPAL_OK) << opal_get_last_error_message();
        check("opal_particle_renderer_create");
        const float x[2] = {-0.4f, 0.5f}, y[2] = {0.1f, -0.2f}, z[2] = {-4.0f, -5.0f};
        const float radius[2] = {1.0f, 1.3f}, extinction[2] = {1.5f, 0.8f}, albedo[2] = {0.7f, 0.9f};
        const uint32_t modes[2] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_PLANAR};
        for (uint32_t mode : modes) {
            const opal_frame_desc frame = begin_host_frame();
            opal_particle_draw_desc draw;
            opal_particle_draw_desc_defaults(&draw);
            draw.count = 2;
            draw.billboard_mode = mode;
            draw.position_x = x;
            draw.position_y = y;
            draw.position_z = z;
            draw.radius = radius;
            draw.extinction = extinction;
            draw.albedo = albedo;
            const float direction[3] = {0.0f, 1.0f, 0.0f}, irradiance[3] = {3.0f, 2.0f, 1.0f};
            std::memcpy(draw.light_direction, direction, sizeof(direction));
            std::memcpy(draw.light_irradiance, irradiance, sizeof(irradiance));
            ASSERT_EQ(opal_particle_renderer_render(renderer, &frame, &draw), OPAL_OK) << opal_get_last_error_message();
            ASSERT_TRUE(host_->end_frame()) << host_->error();
            check("opal_particle_renderer_render");
        }
        // Detail, fire with heat (MRT), HEAT at half resolution, then the shimmer (which samples
        // the host's colour texture and draws back into it).
        opal_particle_detail_volume_desc volume;
        opal_particle_detail_volume_desc_defaults(&volume);
        volume.width = volume.height = 16;
        volume.depth = 8;
        volume.seed = 5;
        ASSERT_EQ(opal_particle_renderer_set_detail_volume(renderer, &volume), OPAL_OK) << opal_get_last_error_message();
        check("opal_particle_renderer_set_detail_volume");
        // Then the host's own 3D texture (made before the host state was set): its checks
        // (glIsTexture, the target and level queries) and every bind must leave the state too.
        ASSERT_TRUE(detail_texture_.valid());
        opal_particle_detail_texture_desc host_volume;
        opal_particle_detail_texture_desc_defaults(&host_volume);
        host_volume.gl_texture = detail_texture_.gl_texture;
        ASSERT_EQ(opal_particle_renderer_set_detail_texture(renderer, &host_volume), OPAL_OK)
            << opal_get_last_error_message();
        check("opal_particle_renderer_set_detail_texture");
        const float temperature[2] = {2600.0f, 3000.0f};
        for (uint32_t kind : {uint32_t(OPAL_PARTICLE_KIND_FIRE), uint32_t(OPAL_PARTICLE_KIND_HEAT)}) {
            const opal_frame_desc frame = begin_host_frame();
            opal_particle_draw_desc draw;
            opal_particle_draw_desc_defaults(&draw);
            draw.count = 2;
            draw.kind = kind;
            draw.position_x = x;
            draw.position_y = y;
            draw.position_z = z;
            draw.radius = radius;
            draw.extinction = extinction;
            draw.temperature = temperature;
            draw.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
            draw.detail_opacity = 0.8f;
            draw.detail_temperature = 300.0f;
            draw.heat_weight = 1.0f;
            ASSERT_EQ(opal_particle_renderer_render(renderer, &frame, &draw), OPAL_OK) << opal_get_last_error_message();
            ASSERT_TRUE(host_->end_frame()) << host_->error();
            check(kind == OPAL_PARTICLE_KIND_FIRE ? "opal_particle_renderer_render (fire, heat)"
                                                  : "opal_particle_renderer_render (heat)");
        }
        {
            const opal_frame_desc frame = begin_host_frame();
            opal_particle_heat_shimmer_desc shimmer;
            opal_particle_heat_shimmer_desc_defaults(&shimmer);
            ASSERT_EQ(opal_particle_renderer_apply_heat_shimmer(renderer, &frame, &shimmer), OPAL_OK)
                << opal_get_last_error_message();
            ASSERT_TRUE(host_->end_frame()) << host_->error();
            check("opal_particle_renderer_apply_heat_shimmer");
        }
        ASSERT_EQ(opal_particle_renderer_destroy(renderer), OPAL_OK);
        check("opal_particle_renderer_destroy");
    }

    hosts::HostTexture detail_texture_;  // the host's detail volume (freed with the host)
};

TEST_F(ParticleRenderGlState, EveryEntryPointRestoresTheHostsState) {
    const float clear[4] = {0.5f, 0.5f, 0.5f, 1.0f};
    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    ASSERT_TRUE(host_->clear_targets(clear, 1.0f));
    std::vector<float> texels(8 * 8 * 4 * 4);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = i % 4 == 0 ? 0.5f + float(i % 7) / 8.0f : 0.25f;
    detail_texture_ = host_->create_texture_3d(8, 8, 4, hosts::VolumeFormat::RGBA16F, texels.data());
    ASSERT_TRUE(detail_texture_.valid()) << host_->error();
    run(backend, nullptr);
    std::vector<float> reference, color;
    ASSERT_TRUE(host_->read_color(&reference));
    size_t covered = 0;
    for (size_t i = 0; i < reference.size(); i += 4) covered += reference[i] != clear[0];
    ASSERT_GT(covered, reference.size() / 4 / 10) << "the particles cover a part of the picture";

    set_host_state();
    const backends::gl::StateSnapshot host_state = capture();
    ASSERT_TRUE(host_->clear_targets(clear, 1.0f));
    EXPECT_EQ(test::state_differences(host_state, capture(), limits_), "") << "the host's own clear changed its state";
    run(backend, &host_state);
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
    ASSERT_TRUE(host_->read_color(&color));
    EXPECT_EQ(color, reference) << "the picture under the host's state";
}

// A mutable host texture (glTexImage3D) as the detail volume: refused while it is not mipmap
// complete for Opal's sampler, taken with GL_TEXTURE_MAX_LEVEL 0 or a full chain, and every
// render re-checks it: a base level other than 0, or level 0 redefined to another size, makes
// the render INVALID_STATE before it draws (the picture stays), without a GL error.
TEST_F(ParticleRenderGlState, MutableHostDetailTextureIsCheckedAtImportAndEveryRender) {
    using TexImage3D = void(APIENTRYP)(GLenum, GLint, GLint, GLsizei, GLsizei, GLsizei, GLint, GLenum, GLenum, const void*);
    using TextureParameteri = void(APIENTRYP)(GLuint, GLenum, GLint);
    const auto tex_image_3d = reinterpret_cast<TexImage3D>(desc_.get_proc_address("glTexImage3D", desc_.user_data));
    const auto texture_parameteri =
        reinterpret_cast<TextureParameteri>(desc_.get_proc_address("glTextureParameteri", desc_.user_data));
    ASSERT_NE(tex_image_3d, nullptr);
    ASSERT_NE(texture_parameteri, nullptr);
    std::vector<float> texels(8 * 8 * 8 * 4, 0.75f);
    GLuint name = 0;
    gl_.GenTextures(1, &name);
    gl_.BindTexture(GL_TEXTURE_3D, name);
    tex_image_3d(GL_TEXTURE_3D, 0, GL_RGBA16F, 4, 4, 4, 0, GL_RGBA, GL_FLOAT, texels.data());
    ASSERT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));

    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    opal_particle_renderer_desc renderer_desc = {};
    renderer_desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(renderer_desc), nullptr};
    opal_particle_renderer renderer = nullptr;
    ASSERT_EQ(opal_particle_renderer_create(backend, &renderer_desc, &renderer), OPAL_OK) << opal_get_last_error_message();
    opal_particle_detail_texture_desc desc;
    opal_particle_detail_texture_desc_defaults(&desc);
    desc.gl_texture = name;
    // Level 0 only, GL_TEXTURE_MAX_LEVEL 1000: incomplete for a mipmap filter.
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer, &desc), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_HOST_TEXTURE_INCOMPLETE));
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "not mipmap complete"), nullptr) << opal_get_last_error_message();
    texture_parameteri(name, GL_TEXTURE_MAX_LEVEL, 0);
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer, &desc), OPAL_OK) << opal_get_last_error_message();

    const float clear[4] = {0.5f, 0.5f, 0.5f, 1.0f};
    const float x[1] = {0.0f}, y[1] = {0.0f}, z[1] = {-4.0f}, radius[1] = {1.5f}, extinction[1] = {2.0f}, albedo[1] = {0.8f};
    const auto render = [&]() {
        const opal_frame_desc frame = begin_host_frame();
        opal_particle_draw_desc draw;
        opal_particle_draw_desc_defaults(&draw);
        draw.count = 1;
        draw.position_x = x;
        draw.position_y = y;
        draw.position_z = z;
        draw.radius = radius;
        draw.extinction = extinction;
        draw.albedo = albedo;
        draw.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
        draw.detail_opacity = 1.0f;
        const opal_result result = opal_particle_renderer_render(renderer, &frame, &draw);
        EXPECT_TRUE(host_->end_frame()) << host_->error();
        return result;
    };
    std::vector<float> cleared, drawn, after;
    ASSERT_TRUE(host_->clear_targets(clear, 1.0f));
    ASSERT_TRUE(host_->read_color(&cleared));
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
    ASSERT_TRUE(host_->read_color(&drawn));
    EXPECT_NE(drawn, cleared) << "the particle draws";

    // A base level other than 0, set after the import: the next render refuses, draws nothing.
    texture_parameteri(name, GL_TEXTURE_BASE_LEVEL, 1);
    ASSERT_TRUE(host_->clear_targets(clear, 1.0f));
    EXPECT_EQ(render(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "GL_TEXTURE_BASE_LEVEL 1"), nullptr) << opal_get_last_error_message();
    ASSERT_TRUE(host_->read_color(&after));
    EXPECT_EQ(after, cleared) << "a refused render leaves the frame";
    texture_parameteri(name, GL_TEXTURE_BASE_LEVEL, 0);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();

    // Level 0 redefined to 8x8x8 (still complete with max level 0): another size than imported.
    gl_.BindTexture(GL_TEXTURE_3D, name);
    tex_image_3d(GL_TEXTURE_3D, 0, GL_RGBA16F, 8, 8, 8, 0, GL_RGBA, GL_FLOAT, texels.data());
    ASSERT_TRUE(host_->clear_targets(clear, 1.0f));
    EXPECT_EQ(render(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "it was 4x4x4"), nullptr) << opal_get_last_error_message();
    ASSERT_TRUE(host_->read_color(&after));
    EXPECT_EQ(after, cleared) << "a refused render leaves the frame";

    // A full chain of 8x8x8 (4 levels) with GL_TEXTURE_MAX_LEVEL 1000: complete, taken again.
    for (GLint level = 1; level < 4; ++level)
        tex_image_3d(GL_TEXTURE_3D, level, GL_RGBA16F, 8 >> level, 8 >> level, 8 >> level, 0, GL_RGBA, GL_FLOAT,
                     texels.data());
    texture_parameteri(name, GL_TEXTURE_MAX_LEVEL, 1000);
    EXPECT_EQ(opal_particle_renderer_set_detail_texture(renderer, &desc), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();

    EXPECT_EQ(opal_particle_renderer_destroy(renderer), OPAL_OK);
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages();
    gl_.DeleteTextures(1, &name);
}

}  // namespace
