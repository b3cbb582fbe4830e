// RHI tests of what only the GL backend does, on the headless GL host (EGL or OSMesa, GL 4.5
// core): loaders that lack functions or a current context, the driver's info log, the clip-depth
// range, and the host's own texture parameters. The tests every backend shares are in
// rhi_test.cpp, instantiated here as Gl/RhiTest. Every test asserts exact known answers and that
// KHR_debug reported no GL error.
#include "rhi_test_fixture.h"

#include "backends/gl/gl_functions.h"

#include <GL/osmesa.h>
#define EGL_NO_X11
#include <EGL/egl.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace opal::test {
namespace {

INSTANTIATE_TEST_SUITE_P(Gl, RhiTest, ::testing::Values(rhi::BackendKind::GL));

class GlRhiTest : public RhiFixture {
protected:
    GlRhiTest() : RhiFixture(rhi::BackendKind::GL) {}
};

// Releases the GL context current on this thread, EGL's or OSMesa's, until restore().
class ReleasedContext {
public:
    ReleasedContext() {
        egl_context_ = eglGetCurrentContext();
        if (egl_context_ != EGL_NO_CONTEXT) {
            egl_display_ = eglGetCurrentDisplay();
            released_ = eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            return;
        }
        osmesa_context_ = OSMesaGetCurrentContext();
        if (osmesa_context_ && OSMesaGetColorBuffer(osmesa_context_, &width_, &height_, &format_, &buffer_))
            released_ = OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    }
    ~ReleasedContext() { restore(); }
    bool released() const { return released_; }
    bool restore() {
        if (!released_) return true;
        released_ = false;
        if (egl_context_ != EGL_NO_CONTEXT)
            return eglMakeCurrent(egl_display_, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context_) == EGL_TRUE;
        return OSMesaMakeCurrent(osmesa_context_, buffer_, GL_UNSIGNED_BYTE, width_, height_) == GL_TRUE;
    }

private:
    bool released_ = false;
    EGLDisplay egl_display_ = EGL_NO_DISPLAY;
    EGLContext egl_context_ = EGL_NO_CONTEXT;
    OSMesaContext osmesa_context_ = nullptr;
    GLint width_ = 0, height_ = 0, format_ = 0;
    void* buffer_ = nullptr;
};

// The host is the kind OPAL_GL_HOST asks for (create_gl_host fails rather than fall back).
TEST_F(GlRhiTest, RunsOnTheHostKindOpalGlHostAsksFor) {
    const std::string kind = std::getenv("OPAL_GL_HOST") ? std::getenv("OPAL_GL_HOST") : "";
    const std::string marker = kind == "egl" ? " / EGL " : kind == "osmesa" ? " / OSMesa" : " / ";
    EXPECT_NE(host().description().find(marker), std::string::npos) << host().description();
}

TEST_F(GlRhiTest, RejectsMissingFunctionsAndMissingContext) {
    Owned<rhi::Device> other;
    opal_gl_backend_desc broken = gl_desc();
    broken.get_proc_address = [](const char* name, void* user) -> void* {
        return std::strcmp(name, "glClipControl") == 0 ? nullptr : RhiFixture::gl_desc().get_proc_address(name, user);
    };
    EXPECT_EQ(backends::create_gl_device(context(), broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_MISSING_FUNCTION));
    EXPECT_NE(std::string(core::last_error_message()).find("glClipControl"), std::string::npos) << core::last_error_message();
    EXPECT_EQ(other, nullptr);

    broken.get_proc_address = nullptr;
    EXPECT_EQ(backends::create_gl_device(context(), broken, &other), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_NULL_ARGUMENT));

    // No current context: release the host's (through its own API), try, and make it current again.
    ReleasedContext released;
    ASSERT_TRUE(released.released());
    const core::Result result = backends::create_gl_device(context(), gl_desc(), &other);
    const std::string message = core::last_error_message();
    ASSERT_TRUE(released.restore());
    EXPECT_EQ(result, OPAL_ERROR_UNSUPPORTED);
    EXPECT_NE(message.find("no GL context is current"), std::string::npos) << message;
    EXPECT_EQ(other, nullptr);
}

// A driver that rejects the GLSL: the loader hands Opal a glShaderSource that swaps in broken
// source, so the real compiler fails with a real info log.
PFNGLSHADERSOURCEPROC g_real_shader_source = nullptr;
void GLAPIENTRY broken_shader_source(GLuint shader, GLsizei, const GLchar* const*, const GLint*) {
    const GLchar* source = "#version 450\nvoid main() { this_is_not_glsl(); }\n";
    g_real_shader_source(shader, 1, &source, nullptr);
}

TEST_F(GlRhiTest, ShaderFailuresNameTheShaderAndCarryTheInfoLog) {
    g_real_shader_source = reinterpret_cast<PFNGLSHADERSOURCEPROC>(gl_desc().get_proc_address("glShaderSource", nullptr));
    opal_gl_backend_desc broken = gl_desc();
    broken.get_proc_address = [](const char* name, void* user) -> void* {
        if (std::strcmp(name, "glShaderSource") == 0) return reinterpret_cast<void*>(&broken_shader_source);
        return RhiFixture::gl_desc().get_proc_address(name, user);
    };
    Owned<rhi::Device> other;
    ASSERT_EQ(backends::create_gl_device(context(), broken, &other), OPAL_OK) << core::last_error_message();
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
    desc.fragment_shader = "diagnostics/shaders/hdr_gradient.frag";
    desc.color_formats[0] = rhi::Format::RGBA32Float;
    desc.bindings.push_constant_bytes = 32;
    Owned<rhi::Pipeline> pipeline;
    EXPECT_EQ(other->create_graphics_pipeline(desc, &pipeline), OPAL_ERROR_BACKEND_ERROR);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_SHADER_FAILED));
    const std::string message = core::last_error_message();
    EXPECT_NE(message.find("diagnostics/shaders/fullscreen.vert"), std::string::npos) << message;
    EXPECT_NE(message.find("this_is_not_glsl"), std::string::npos) << message;  // the driver's log
    EXPECT_EQ(pipeline, nullptr);
    other.reset();
    host().clear_debug_messages();  // the driver may report the failed compile itself

    // On the working device (unknown names and wrong stages are in RhiTest): the same pipeline
    // compiles, and image bindings outside GL's image units 0..7 are refused.
    EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    rhi::ComputePipelineDesc compute;
    compute.compute_shader = "diagnostics/shaders/integer_hash.comp";
    compute.bindings.slots[0] = {9, rhi::BindingType::StorageTexture, rhi::kStageCompute, rhi::Format::RGBA32Float};
    compute.bindings.slot_count = 1;
    EXPECT_EQ(device().create_compute_pipeline(compute, &pipeline), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(pipeline, nullptr);

    // Debug names longer than GL_MAX_LABEL_LENGTH are cut, not a GL error.
    const std::string long_name(5000, 'x');
    Owned<rhi::Buffer> buffer;
    EXPECT_EQ(device().create_buffer({16, rhi::kBufferUniform, long_name.c_str()}, nullptr, &buffer), OPAL_OK)
        << core::last_error_message();
}

TEST_F(GlRhiTest, ClipDepthSelectsTheDepthRange) {
    // fullscreen.vert writes z = 0: window depth 0.5 for [-1, 1] clip depth, 0 for [0, 1].
    Owned<rhi::Texture> color = texture(target_desc(rhi::Format::RGBA32Float, 4, 2));
    Owned<rhi::Texture> depth = texture(target_desc(rhi::Format::Depth32Float, 4, 2));
    Owned<rhi::Pipeline> pipeline = gradient_pipeline(rhi::Format::RGBA32Float, rhi::CullMode::None, rhi::Format::Depth32Float);
    ASSERT_TRUE(color && depth && pipeline);
    const struct {
        opal_clip_depth clip;
        float expected;
    } cases[] = {{OPAL_CLIP_DEPTH_BACKEND_DEFAULT, 0.5f}, {OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE, 0.5f},
                 {OPAL_CLIP_DEPTH_ZERO_TO_ONE, 0.0f}};
    for (const auto& c : cases) {
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {color.get(), rhi::LoadOp::Clear, {}};
        pass.depth = {depth.get(), rhi::LoadOp::Clear, 1.0f, false};
        pass.clip_depth = c.clip;
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        const float constants[8] = {};
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        float values[8];
        ASSERT_EQ(device().read_texture(*depth, 0, 0, values, sizeof(values)), OPAL_OK);
        for (float value : values) EXPECT_EQ(value, c.expected) << "clip depth " << int(c.clip);
    }
}

// The host's own texture parameters on its depth texture (a swizzle that zeroes it, and stencil
// sampling of a depth-stencil texture) are the host's: Opal samples the depth as written, and
// leaves the parameters as the host set them (or as they were).
TEST_F(GlRhiTest, SamplesHostDepthWhateverTheHostsTextureParameters) {
    backends::gl::GlFunctions gl;
    ASSERT_EQ(backends::gl::load_gl_functions(nullptr, gl_desc().get_proc_address, nullptr, &gl), OPAL_OK);
    const auto texture_parameter =
        reinterpret_cast<PFNGLTEXTUREPARAMETERIPROC>(gl_desc().get_proc_address("glTextureParameteri", gl_desc().user_data));
    ASSERT_NE(texture_parameter, nullptr);
    for (bool host_parameters : {false, true})
        for (hosts::DepthFormat depth_format : {hosts::DepthFormat::Depth32F, hosts::DepthFormat::Depth24Stencil8}) {
            SCOPED_TRACE(int(depth_format));
            SCOPED_TRACE(host_parameters ? "host texture parameters" : "default texture parameters");
            GLuint host_depth = 0;
            linearize_host_depth(depth_format, DepthRange::NegativeOneToOne, [&] {
                host_depth = static_cast<const opal_gl_frame_targets*>(host().begin_frame())->depth_texture;
                if (!host_parameters) return;
                const GLenum swizzles[] = {GL_TEXTURE_SWIZZLE_R, GL_TEXTURE_SWIZZLE_G, GL_TEXTURE_SWIZZLE_B, GL_TEXTURE_SWIZZLE_A};
                for (GLenum swizzle : swizzles) texture_parameter(host_depth, swizzle, GL_ZERO);
                if (depth_format == hosts::DepthFormat::Depth24Stencil8)
                    texture_parameter(host_depth, GL_DEPTH_STENCIL_TEXTURE_MODE, GL_STENCIL_INDEX);
                ASSERT_EQ(gl.GetError(), GLenum(GL_NO_ERROR));
            });
            if (HasFatalFailure()) return;
            GLint swizzle_r = 0;
            gl.GetTextureParameteriv(host_depth, GL_TEXTURE_SWIZZLE_R, &swizzle_r);
            EXPECT_EQ(swizzle_r, host_parameters ? GL_ZERO : GL_RED);  // the host's texture keeps its parameters
        }
}

// A host buffer or texture whose GL object contradicts what Opal needs is refused, each rule
// with its own message id.
TEST_F(GlRhiTest, HostObjectsThatContradictTheirUseAreRefused) {
    backends::gl::GlFunctions gl;
    ASSERT_EQ(backends::gl::load_gl_functions(nullptr, gl_desc().get_proc_address, nullptr, &gl), OPAL_OK);
    const auto proc = [&](const char* name) { return gl_desc().get_proc_address(name, gl_desc().user_data); };
    const auto texture_parameter = reinterpret_cast<PFNGLTEXTUREPARAMETERIPROC>(proc("glTextureParameteri"));
    const auto tex_image_2d = reinterpret_cast<PFNGLTEXIMAGE2DPROC>(proc("glTexImage2D"));
    ASSERT_TRUE(texture_parameter && tex_image_2d);

    const std::vector<float> data(16, 1.0f);
    const uint64_t buffer = host().create_geometry_buffer(data.data(), data.size() * sizeof(float));
    ASSERT_NE(buffer, 0u);
    rhi::HostBufferDesc buffer_desc;
    buffer_desc.handle = buffer;
    buffer_desc.size = data.size() * sizeof(float) + 4;  // more than the buffer holds
    buffer_desc.usage = rhi::kBufferVertex;
    Owned<rhi::Buffer> imported;
    EXPECT_EQ(device().import_buffer(buffer_desc, &imported), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_HOST_BUFFER_TOO_SMALL)) << core::last_error_message();
    buffer_desc.size = 0;  // the whole buffer
    EXPECT_EQ(device().import_buffer(buffer_desc, &imported), OPAL_OK) << core::last_error_message();
    imported.reset();
    host().destroy_geometry_buffer(buffer);

    GLuint names[2] = {};
    gl.CreateTextures(GL_TEXTURE_2D, 1, &names[0]);
    gl.TextureStorage2D(names[0], 2, GL_RGBA8, 4, 4);
    texture_parameter(names[0], GL_TEXTURE_BASE_LEVEL, 1);
    gl.GenTextures(1, &names[1]);
    gl.BindTexture(GL_TEXTURE_2D, names[1]);
    tex_image_2d(GL_TEXTURE_2D, 0, GL_RGBA8, 4, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);  // level 0 only
    gl.BindTexture(GL_TEXTURE_2D, 0);
    ASSERT_EQ(gl.GetError(), GLenum(GL_NO_ERROR));
    const struct {
        GLuint name;
        uint32_t id;
    } cases[] = {{names[0], OPAL_MESSAGE_HOST_TEXTURE_BASE_LEVEL}, {names[1], OPAL_MESSAGE_HOST_TEXTURE_INCOMPLETE}};
    for (const auto& c : cases) {
        rhi::HostTextureDesc texture_desc;
        texture_desc.type = rhi::TextureType::Texture2D;
        texture_desc.handle = c.name;
        Owned<rhi::Texture> texture;
        EXPECT_EQ(device().import_texture(texture_desc, &texture), OPAL_ERROR_INVALID_ARGUMENT) << c.id;
        EXPECT_EQ(core::last_message_id(), c.id) << core::last_error_message();
    }
    gl.DeleteTextures(2, names);
}

// After a command of a list failed, every later command is skipped and logged as such.
TEST_F(GlRhiTest, CommandsAfterAFailureAreLoggedAsSkipped) {
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->draw(3, 1, 0, 0);  // outside a render pass
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
    commands->draw(3, 1, 0, 0);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE));  // the first failure is kept
    ASSERT_FALSE(logged_ids().empty());
    EXPECT_EQ(logged_ids().back(), uint32_t(OPAL_MESSAGE_COMMAND_SKIPPED));
    EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_STATE);
}

}  // namespace
}  // namespace opal::test
