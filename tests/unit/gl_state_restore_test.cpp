// The GL state contract of opal_gl.h: the host sets every documented state to a value that is
// not GL's default, calls every Opal entry point that touches GL through the public C ABI, and
// every value is unchanged afterwards, with no GL error and the same picture as with default
// state. The entries come from the one table the backend restores from (gl_state.h), and the
// test first proves it really moved every entry away from its default.
#include "backends/gl/gl_functions.h"
#include "backends/gl/gl_state.h"
#include "core/math.h"

#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace opal;
using backends::gl::GlFunctions;
using backends::gl::StateLimits;
using backends::gl::StateSnapshot;

constexpr uint32_t kWidth = 64, kHeight = 48;

// Warnings Opal logs (host errors it found pending).
std::vector<std::string> g_warnings;
std::vector<uint32_t> g_warning_ids;
void capture_warnings(uint32_t severity, uint32_t id, const char* message, void*) {
    if (severity != OPAL_LOG_SEVERITY_WARNING) return;
    g_warnings.emplace_back(message);
    g_warning_ids.push_back(id);
}
const float kSky[4] = {0.16f, 0.22f, 0.32f, 1.0f};

// Every value of `b` that differs from `a`, as "Name[index].component a -> b" lines.
std::string differences(const StateSnapshot& a, const StateSnapshot& b, const StateLimits& limits) {
    std::string out;
    for (uint32_t e = 0; e < backends::gl::kStateEntryCount; ++e) {
        const auto& entry = backends::gl::state_entry(e);
        const uint32_t count = backends::gl::live_count(entry, limits);
        for (uint32_t i = 0; i < count; ++i)
            for (uint32_t c = 0; c < entry.components; ++c) {
                const uint32_t slot = entry.offset + i * entry.components + c;
                if (a.values[slot] == b.values[slot]) continue;
                out += std::string(entry.name) + "[" + std::to_string(i) + "]." + std::to_string(c) + " (" +
                       entry.description + "): " + std::to_string(a.values[slot]) + " -> " +
                       std::to_string(b.values[slot]) + "\n";
            }
    }
    return out;
}

// Every value of `state` that still equals `defaults`.
std::string unchanged(const StateSnapshot& defaults, const StateSnapshot& state, const StateLimits& limits) {
    std::string out;
    for (uint32_t e = 0; e < backends::gl::kStateEntryCount; ++e) {
        const auto& entry = backends::gl::state_entry(e);
        for (uint32_t i = 0; i < backends::gl::live_count(entry, limits); ++i)
            for (uint32_t c = 0; c < entry.components; ++c) {
                const uint32_t slot = entry.offset + i * entry.components + c;
                if (defaults.values[slot] == state.values[slot])
                    out += std::string(entry.name) + "[" + std::to_string(i) + "]." + std::to_string(c) + "\n";
            }
    }
    return out;
}

class GlStateRestoreTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::string error;
        host_ = hosts::create_gl_host(&error);
        ASSERT_NE(host_, nullptr) << error;
        ASSERT_TRUE(hosts::gl_host_backend_desc(*host_, &desc_));
        ASSERT_EQ(backends::gl::load_gl_functions(nullptr, desc_.get_proc_address, nullptr, &gl_), OPAL_OK);
        limits_ = backends::gl::query_state_limits(gl_);
        backends::gl::capture_state(gl_, limits_, &defaults_);  // a fresh context: GL's defaults
        opal_context_desc context_desc;
        ASSERT_EQ(opal_context_desc_defaults(&context_desc), OPAL_OK);
        context_desc.log_callback = capture_warnings;
        g_warnings.clear();
        g_warning_ids.clear();
        ASSERT_EQ(opal_context_create(&context_desc, &context_), OPAL_OK);
        ASSERT_TRUE(host_->create_targets(kWidth, kHeight, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F));
    }
    void TearDown() override {
        if (!host_) return;
        EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages();
        for (GLuint name : textures_) gl_.DeleteTextures(1, &name);
        for (GLuint name : samplers_) gl_.DeleteSamplers(1, &name);
        for (GLuint name : buffers_) gl_.DeleteBuffers(1, &name);
        for (GLuint name : framebuffers_) gl_.DeleteFramebuffers(1, &name);
        if (vertex_array_) gl_.DeleteVertexArrays(1, &vertex_array_);
        if (program_) gl_.DeleteProgram(program_);
        if (context_) {
            EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
        }
    }

    StateSnapshot capture() {
        StateSnapshot snapshot;
        backends::gl::capture_state(gl_, limits_, &snapshot);
        return snapshot;
    }

    GLuint texture(GLenum target, GLenum format, GLsizei levels, GLsizei layers = 1) {
        GLuint name = 0;
        gl_.CreateTextures(target, 1, &name);
        if (target == GL_TEXTURE_3D || target == GL_TEXTURE_2D_ARRAY)
            gl_.TextureStorage3D(name, levels, format, 4, 4, layers);
        else
            gl_.TextureStorage2D(name, levels, format, 4, 4);
        textures_.push_back(name);
        return name;
    }
    GLuint buffer(GLsizeiptr size) {
        GLuint name = 0;
        gl_.CreateBuffers(1, &name);
        gl_.NamedBufferStorage(name, size, nullptr, GL_DYNAMIC_STORAGE_BIT);
        buffers_.push_back(name);
        return name;
    }
    GLuint shader(GLenum type, const char* source) {
        const GLuint name = gl_.CreateShader(type);
        gl_.ShaderSource(name, 1, &source, nullptr);
        gl_.CompileShader(name);
        GLint ok = 0;
        gl_.GetShaderiv(name, GL_COMPILE_STATUS, &ok);
        EXPECT_EQ(ok, GL_TRUE);
        return name;
    }

    // The host's own objects and a value other than GL's default for every documented state.
    void set_unusual_state() {
        const GLuint vs = shader(GL_VERTEX_SHADER, "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n");
        const GLuint fs = shader(GL_FRAGMENT_SHADER, "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n");
        program_ = gl_.CreateProgram();
        gl_.AttachShader(program_, vs);
        gl_.AttachShader(program_, fs);
        gl_.LinkProgram(program_);
        gl_.DeleteShader(vs);
        gl_.DeleteShader(fs);
        gl_.UseProgram(program_);
        gl_.CreateVertexArrays(1, &vertex_array_);
        gl_.BindVertexArray(vertex_array_);
        gl_.VertexArrayElementBuffer(vertex_array_, buffer(64));

        GLint ubo_align = 0, ssbo_align = 0;
        gl_.GetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &ubo_align);
        gl_.GetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &ssbo_align);
        const GLsizeiptr align = std::max(ubo_align, ssbo_align);
        for (uint32_t i = 0; i < limits_.buffer_bindings; ++i) {  // ranges, so start and size are non-zero
            gl_.BindBufferRange(GL_UNIFORM_BUFFER, i, buffer(4 * align + 256), align * (1 + i % 3), 64 + 16 * i);
            gl_.BindBufferRange(GL_SHADER_STORAGE_BUFFER, i, buffer(4 * align + 256), align * (1 + i % 2), 32 + 16 * i);
        }
        gl_.BindBuffer(GL_UNIFORM_BUFFER, buffer(16));
        gl_.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffer(16));
        gl_.BindBuffer(GL_ARRAY_BUFFER, buffer(16));
        gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, buffer(16));
        gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, buffer(16));

        for (uint32_t unit = 0; unit < limits_.texture_units; ++unit) {
            gl_.ActiveTexture(GL_TEXTURE0 + unit);
            gl_.BindTexture(GL_TEXTURE_2D, texture(GL_TEXTURE_2D, GL_RGBA8, 1));
            gl_.BindTexture(GL_TEXTURE_3D, texture(GL_TEXTURE_3D, GL_RGBA8, 1, 2));
            gl_.BindTexture(GL_TEXTURE_CUBE_MAP, texture(GL_TEXTURE_CUBE_MAP, GL_RGBA8, 1));
            gl_.BindTexture(GL_TEXTURE_2D_ARRAY, texture(GL_TEXTURE_2D_ARRAY, GL_RGBA8, 1, 2));
            GLuint sampler = 0;
            gl_.CreateSamplers(1, &sampler);
            samplers_.push_back(sampler);
            gl_.BindSampler(unit, sampler);
        }
        gl_.ActiveTexture(GL_TEXTURE5);
        for (uint32_t unit = 0; unit < limits_.image_units; ++unit)  // level 1, layered, layer 1, R32F view of RGBA8
            gl_.BindImageTexture(unit, texture(GL_TEXTURE_2D_ARRAY, GL_RGBA8, 2, 2), 1, GL_TRUE, 1, GL_WRITE_ONLY, GL_R32F);

        // The draw framebuffer has stencil bits: GL reads the stencil reference back clamped to them.
        GLuint framebuffers[2] = {0, 0};
        gl_.CreateFramebuffers(2, framebuffers);
        framebuffers_.assign(framebuffers, framebuffers + 2);
        gl_.NamedFramebufferTexture(framebuffers[0], GL_COLOR_ATTACHMENT0, texture(GL_TEXTURE_2D, GL_RGBA8, 1), 0);
        gl_.NamedFramebufferTexture(framebuffers[0], GL_DEPTH_STENCIL_ATTACHMENT, texture(GL_TEXTURE_2D, GL_DEPTH24_STENCIL8, 1), 0);
        ASSERT_EQ(gl_.CheckNamedFramebufferStatus(framebuffers[0], GL_DRAW_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
        gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffers[0]);
        gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffers[1]);
        gl_.ViewportIndexedf(0, 3, 5, 17, 19);
        gl_.DepthRangeIndexed(0, 0.25, 0.75);
        gl_.ScissorIndexed(0, 1, 2, 3, 4);
        gl_.Enable(GL_SCISSOR_TEST);

        const GLenum sources[] = {GL_SRC_ALPHA, GL_DST_COLOR, GL_ONE_MINUS_DST_ALPHA, GL_CONSTANT_COLOR};
        const GLenum equations[] = {GL_FUNC_SUBTRACT, GL_MIN, GL_MAX, GL_FUNC_REVERSE_SUBTRACT};
        for (uint32_t i = 0; i < limits_.draw_buffers; ++i) {
            gl_.Enablei(GL_BLEND, i);
            gl_.BlendFuncSeparatei(i, sources[i], sources[(i + 1) % 4], sources[(i + 2) % 4], sources[(i + 3) % 4]);
            gl_.BlendEquationSeparatei(i, equations[i], equations[(i + 1) % 4]);
            gl_.ColorMaski(i, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        }
        gl_.BlendColor(0.25f, 0.5f, 0.75f, 0.125f);
        gl_.Enable(GL_DEPTH_TEST);
        gl_.DepthFunc(GL_GEQUAL);
        gl_.DepthMask(GL_FALSE);
        gl_.Enable(GL_STENCIL_TEST);
        gl_.StencilFuncSeparate(GL_FRONT, GL_EQUAL, 3, 0x7F);
        gl_.StencilFuncSeparate(GL_BACK, GL_NOTEQUAL, 5, 0x3F);
        gl_.StencilOpSeparate(GL_FRONT, GL_INCR, GL_DECR, GL_INVERT);
        gl_.StencilOpSeparate(GL_BACK, GL_REPLACE, GL_INCR_WRAP, GL_DECR_WRAP);
        gl_.StencilMaskSeparate(GL_FRONT, 0x3C);
        gl_.StencilMaskSeparate(GL_BACK, 0xC3);
        gl_.Enable(GL_CULL_FACE);
        gl_.CullFace(GL_FRONT);
        gl_.FrontFace(GL_CW);
        gl_.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        gl_.Enable(GL_POLYGON_OFFSET_FILL);
        gl_.Enable(GL_PRIMITIVE_RESTART);
        gl_.Enable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
        gl_.Enable(GL_FRAMEBUFFER_SRGB);
        gl_.Enable(GL_RASTERIZER_DISCARD);
        gl_.Disable(GL_MULTISAMPLE);
        gl_.ClipControl(GL_UPPER_LEFT, GL_ZERO_TO_ONE);
        gl_.ClearColor(0.5f, 0.25f, 0.125f, 0.0625f);
        gl_.ClearDepth(0.5);
        gl_.ClearStencil(7);
        const GLenum pack[] = {GL_PACK_ALIGNMENT, GL_PACK_ROW_LENGTH, GL_PACK_IMAGE_HEIGHT, GL_PACK_SKIP_PIXELS,
                               GL_PACK_SKIP_ROWS, GL_PACK_SKIP_IMAGES, GL_PACK_SWAP_BYTES, GL_PACK_LSB_FIRST};
        const GLint pack_values[] = {2, 3, 4, 1, 2, 1, 1, 1};
        const GLenum unpack[] = {GL_UNPACK_ALIGNMENT, GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS,
                                 GL_UNPACK_SKIP_ROWS, GL_UNPACK_SKIP_IMAGES, GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST};
        const GLint unpack_values[] = {8, 5, 6, 2, 3, 1, 1, 1};
        for (int i = 0; i < 8; ++i) {
            gl_.PixelStorei(pack[i], pack_values[i]);
            gl_.PixelStorei(unpack[i], unpack_values[i]);
        }
        set_harmful_fixed_state();
        gl_.Disable(GL_DITHER);  // GL's default is on; off is the unusual value
        gl_.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
        gl_.PointSize(3.5f);
        gl_.LineWidth(2.0f);
        ASSERT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    }

    // Fixed-function state outside any pipeline that changes every pixel Opal writes unless Opal
    // sets it: an inverting logic op, no fragment coverage from the sample mask and coverage
    // value, smoothing, depth clamp, clip distances the shaders never write, dithering (on, GL's
    // default) and unseamless cube maps (off, GL's default).
    void set_harmful_fixed_state() {
        const auto load = [this](const char* name) { return desc_.get_proc_address(name, desc_.user_data); };
        const auto logic_op = reinterpret_cast<PFNGLLOGICOPPROC>(load("glLogicOp"));
        const auto sample_coverage = reinterpret_cast<PFNGLSAMPLECOVERAGEPROC>(load("glSampleCoverage"));
        const auto sample_mask = reinterpret_cast<PFNGLSAMPLEMASKIPROC>(load("glSampleMaski"));
        const auto min_sample_shading = reinterpret_cast<PFNGLMINSAMPLESHADINGPROC>(load("glMinSampleShading"));
        ASSERT_TRUE(logic_op && sample_coverage && sample_mask && min_sample_shading);
        gl_.Enable(GL_COLOR_LOGIC_OP);
        logic_op(GL_INVERT);
        gl_.Enable(GL_DEPTH_CLAMP);
        gl_.Enable(GL_SAMPLE_ALPHA_TO_COVERAGE);
        gl_.Enable(GL_SAMPLE_ALPHA_TO_ONE);
        gl_.Enable(GL_SAMPLE_COVERAGE);
        sample_coverage(0.0f, GL_FALSE);
        gl_.Enable(GL_SAMPLE_MASK);
        sample_mask(0, 0);
        gl_.Enable(GL_SAMPLE_SHADING);
        min_sample_shading(1.0f);
        for (uint32_t i = 0; i < limits_.clip_distances; ++i) gl_.Enable(GL_CLIP_DISTANCE0 + i);
        gl_.Enable(GL_DITHER);
        gl_.Disable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
        gl_.Enable(GL_PROGRAM_POINT_SIZE);
        gl_.Enable(GL_LINE_SMOOTH);
        gl_.Enable(GL_POLYGON_SMOOTH);
        // llvmpipe applies the line and point offsets to filled triangles too.
        gl_.Enable(GL_POLYGON_OFFSET_LINE);
        gl_.Enable(GL_POLYGON_OFFSET_POINT);
        gl_.PolygonOffset(4.0f, 4.0f);
        gl_.ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);  // GL's default is the last vertex
        ASSERT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    }

    opal_frame_desc camera() {
        const float eye[3] = {2.2f, 2.0f, 3.4f}, target[3] = {0.0f, 0.3f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
        const core::Mat4 view = core::mat4_look_at(eye, target, up);
        const core::Mat4 projection =
            core::mat4_perspective(0.8f, float(kWidth) / float(kHeight), 0.3f, 30.0f, false, false, false);
        opal_frame_desc frame;
        EXPECT_EQ(opal_frame_desc_defaults(&frame), OPAL_OK);
        frame.header.next = host_->begin_frame();
        std::memcpy(frame.view, view.m, sizeof(frame.view));
        std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
        return frame;
    }

    // Both test scenes into the host's targets: the lit mesh cleared, then the depth-tested quad
    // over it (it hides behind the mesh where the mesh is nearer than 3 units).
    void render_scenes(opal_backend backend, const char* when, const StateSnapshot* expected) {
        for (opal_test_scene which : {OPAL_TEST_SCENE_LIT_MESH, OPAL_TEST_SCENE_HOST_DEPTH_TEST}) {
            opal_test_scene_desc scene;
            ASSERT_EQ(opal_test_scene_desc_defaults(&scene), OPAL_OK);
            scene.scene = which;
            scene.clear = which == OPAL_TEST_SCENE_LIT_MESH;
            std::memcpy(scene.clear_color, kSky, sizeof(kSky));
            scene.quad_distance = 3.9f;
            const opal_frame_desc frame = camera();
            ASSERT_EQ(opal_test_scene_render(backend, &frame, &scene), OPAL_OK) << when << ": " << opal_get_last_error_message();
            ASSERT_TRUE(host_->end_frame()) << host_->error();
            if (expected) {
                EXPECT_EQ(differences(*expected, capture(), limits_), "")
                    << "opal_test_scene_render(" << (which == OPAL_TEST_SCENE_LIT_MESH ? "LIT_MESH" : "HOST_DEPTH_TEST")
                    << ") " << when << " changed the host's GL state";
            }
        }
    }

    void read_targets(std::vector<float>* color, std::vector<float>* depth) {
        ASSERT_TRUE(host_->read_color(color)) << host_->error();
        ASSERT_TRUE(host_->read_depth(depth)) << host_->error();
    }

    // Opal rendered as it does on default state: it set what it needs and depended on nothing else.
    void expect_targets(const std::vector<float>& reference_color, const std::vector<float>& reference_depth) {
        std::vector<float> color, depth;
        read_targets(&color, &depth);
        EXPECT_EQ(color, reference_color);
        EXPECT_EQ(depth, reference_depth);
    }

    // The reference picture, rendered on GL's default state.
    void render_reference(std::vector<float>* color, std::vector<float>* depth) {
        opal_backend backend = nullptr;
        ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
        render_scenes(backend, "on default state", nullptr);
        ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
        read_targets(color, depth);
        // The quad fills the view at 3.9 units; only the mesh's nearer parts show through it.
        // Unlit at the default base colour 0.8 = 204/255; GL's unorm-to-float conversion may round
        // that last bit either way.
        size_t quad = 0;
        for (size_t i = 0; i < color->size(); i += 4)
            quad += std::fabs((*color)[i] - 0.8f) < 1e-6f && std::fabs((*color)[i + 2] - 0.8f) < 1e-6f;
        ASSERT_GT(quad, 0u);
        ASSERT_LT(quad, color->size() / 4);
        const float grey[4] = {0, 0, 0, 0};
        ASSERT_TRUE(host_->clear_targets(grey, 1.0f)) << host_->error();
    }

    std::unique_ptr<hosts::Host> host_;
    opal_gl_backend_desc desc_ = {};
    GlFunctions gl_;
    StateLimits limits_;
    StateSnapshot defaults_;
    opal_context context_ = nullptr;
    std::vector<GLuint> textures_, samplers_, buffers_, framebuffers_;
    GLuint vertex_array_ = 0, program_ = 0;
};

TEST_F(GlStateRestoreTest, EveryDocumentedStateSurvivesEveryEntryPoint) {
    std::vector<float> reference_color, reference_depth;
    render_reference(&reference_color, &reference_depth);
    ASSERT_EQ(differences(defaults_, capture(), limits_), "") << "the reference render changed default state";

    set_unusual_state();
    const StateSnapshot host_state = capture();
    EXPECT_EQ(unchanged(defaults_, host_state, limits_), "") << "these entries were not moved off their defaults";
    EXPECT_EQ(limits_.buffer_bindings, backends::gl::kSavedBufferBindings);  // llvmpipe has all documented units
    EXPECT_EQ(limits_.image_units, backends::gl::kSavedImageUnits);

    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(differences(host_state, capture(), limits_), "") << "opal_backend_create_gl changed the host's GL state";
    opal_backend_info info = {};
    info.header = {OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(info), nullptr};
    ASSERT_EQ(opal_backend_get_info(backend, &info), OPAL_OK);
    EXPECT_EQ(info.backend_type, uint32_t(OPAL_BACKEND_TYPE_GL));
    EXPECT_EQ(info.api_version, 450u);
    EXPECT_EQ(differences(host_state, capture(), limits_), "") << "opal_backend_get_info changed the host's GL state";

    render_scenes(backend, "on unusual state", &host_state);
    render_scenes(backend, "a second time (cached pipelines)", &host_state);

    opal_memory_usage usage = {};
    usage.header = {OPAL_STRUCTURE_TYPE_MEMORY_USAGE, sizeof(usage), nullptr};
    ASSERT_EQ(opal_backend_get_memory_usage(backend, &usage), OPAL_OK);
    EXPECT_GT(usage.buffer_count, 0u);
    EXPECT_EQ(usage.texture_count, 0u);  // host targets are the host's memory
    EXPECT_EQ(differences(host_state, capture(), limits_), "") << "opal_backend_get_memory_usage changed the host's GL state";

    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(differences(host_state, capture(), limits_), "") << "opal_backend_destroy changed the host's GL state";
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));

    expect_targets(reference_color, reference_depth);
}

TEST_F(GlStateRestoreTest, SkipStateRestoreLeavesOpalsStateButRendersTheSame) {
    std::vector<float> reference_color, reference_depth;
    render_reference(&reference_color, &reference_depth);
    set_unusual_state();
    const StateSnapshot host_state = capture();

    opal_gl_backend_desc desc;
    ASSERT_EQ(opal_gl_backend_desc_defaults(&desc), OPAL_OK);
    desc.get_proc_address = desc_.get_proc_address;
    desc.skip_state_restore = 1;
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_gl(context_, &desc, &backend), OPAL_OK) << opal_get_last_error_message();
    render_scenes(backend, "with skip_state_restore", nullptr);
    const StateSnapshot after = capture();
    // Opal's program, framebuffer and pass state are left for the host to overwrite.
    EXPECT_NE(after.get(backends::gl::StateId::CurrentProgram), host_state.get(backends::gl::StateId::CurrentProgram));
    EXPECT_NE(after.get(backends::gl::StateId::DrawFramebuffer), host_state.get(backends::gl::StateId::DrawFramebuffer));
    EXPECT_EQ(after.get(backends::gl::StateId::RasterizerDiscard), 0.0);
    EXPECT_EQ(after.get(backends::gl::StateId::ScissorTest), 0.0);
    EXPECT_EQ(after.get(backends::gl::StateId::PolygonMode), double(GL_FILL));
    EXPECT_EQ(after.get(backends::gl::StateId::ColorLogicOp), 0.0);
    EXPECT_EQ(after.get(backends::gl::StateId::DepthClamp), 0.0);
    EXPECT_EQ(after.get(backends::gl::StateId::ClipDistance, 7), 0.0);
    EXPECT_EQ(after.get(backends::gl::StateId::TextureCubeMapSeamless), 1.0);
    EXPECT_EQ(after.get(backends::gl::StateId::PointSize), 1.0);
    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));

    expect_targets(reference_color, reference_depth);

    desc.skip_state_restore = 2;
    EXPECT_EQ(opal_backend_create_gl(context_, &desc, &backend), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(backend, nullptr);
}

// On otherwise default state, the fixed-function states outside pipelines set to values that
// would change the picture: Opal sets what it needs, renders the reference image, and puts the
// host's values back.
TEST_F(GlStateRestoreTest, HostFixedFunctionStateDoesNotChangeTheImage) {
    std::vector<float> reference_color, reference_depth;
    render_reference(&reference_color, &reference_depth);
    set_harmful_fixed_state();
    const StateSnapshot host_state = capture();
    EXPECT_EQ(host_state.get(backends::gl::StateId::Dither), 1.0);
    EXPECT_EQ(host_state.get(backends::gl::StateId::ColorLogicOp), 1.0);
    EXPECT_EQ(host_state.get(backends::gl::StateId::DepthClamp), 1.0);

    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    render_scenes(backend, "on harmful fixed-function state", &host_state);
    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));

    expect_targets(reference_color, reference_depth);
}

// Bad host targets fail with the documented result and message, and a failing call restores
// the host's state as well (the scope closes on every path).
TEST_F(GlStateRestoreTest, BadHostTargetsAreRejectedAndLeaveTheStateAlone) {
    GLuint volume = 0, rgb = 0;
    gl_.CreateTextures(GL_TEXTURE_3D, 1, &volume);
    gl_.TextureStorage3D(volume, 1, GL_RGBA8, kWidth, kHeight, 2);
    gl_.CreateTextures(GL_TEXTURE_2D, 1, &rgb);
    gl_.TextureStorage2D(rgb, 1, GL_RGB8, kWidth, kHeight);
    textures_.push_back(volume);
    textures_.push_back(rgb);
    set_unusual_state();
    const StateSnapshot host_state = capture();
    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    const opal_gl_frame_targets good = *static_cast<const opal_gl_frame_targets*>(host_->begin_frame());
    opal_test_scene_desc scene;
    ASSERT_EQ(opal_test_scene_desc_defaults(&scene), OPAL_OK);
    const struct {
        const char* what;
        void (*change)(opal_gl_frame_targets*, GLuint volume_name, GLuint rgb_name);
        opal_result result;
        uint32_t id;
        const char* names;  // a word the message must contain
    } cases[] = {
        {"zero width", [](opal_gl_frame_targets* t, GLuint, GLuint) { t->width = 0; }, OPAL_ERROR_INVALID_ARGUMENT,
         OPAL_MESSAGE_ZERO_SIZE, "width"},
        {"size mismatch", [](opal_gl_frame_targets* t, GLuint, GLuint) { t->height += 1; }, OPAL_ERROR_INVALID_ARGUMENT,
         OPAL_MESSAGE_TARGET_MISMATCH, "color_texture"},
        {"not a texture", [](opal_gl_frame_targets* t, GLuint, GLuint rgb_name) { t->color_texture = rgb_name + 1000; },
         OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE, "not a GL texture"},
        {"texture 0", [](opal_gl_frame_targets* t, GLuint, GLuint) { t->depth_texture = 0; }, OPAL_ERROR_INVALID_ARGUMENT,
         OPAL_MESSAGE_INVALID_HANDLE, "depth_texture"},
        {"3D texture", [](opal_gl_frame_targets* t, GLuint volume_name, GLuint) { t->color_texture = volume_name; },
         OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_NOT_2D, "GL_TEXTURE_3D"},
        {"GL_RGB8 colour", [](opal_gl_frame_targets* t, GLuint, GLuint rgb_name) { t->color_texture = rgb_name; },
         OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "GL_RGB8"},
        {"colour texture as depth", [](opal_gl_frame_targets* t, GLuint, GLuint) { t->depth_texture = t->color_texture; },
         OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "GL_RGBA8"},
    };
    for (const auto& c : cases) {
        opal_gl_frame_targets targets = good;
        c.change(&targets, volume, rgb);
        opal_frame_desc frame = camera();
        frame.header.next = &targets;
        EXPECT_EQ(opal_test_scene_render(backend, &frame, &scene), c.result) << c.what;
        EXPECT_EQ(opal_get_last_message_id(), uint32_t(c.id)) << c.what << ": " << opal_get_last_error_message();
        EXPECT_NE(std::string(opal_get_last_error_message()).find(c.names), std::string::npos)
            << c.what << ": " << opal_get_last_error_message();
        EXPECT_EQ(differences(host_state, capture(), limits_), "") << c.what;
    }
    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(differences(host_state, capture(), limits_), "");
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
}

// GL errors the host left pending are the host's: the call succeeds and logs them as warnings.
TEST_F(GlStateRestoreTest, PendingHostErrorsAreLoggedAsWarningsNotReturned) {
    opal_backend backend = nullptr;
    ASSERT_EQ(host_->create_backend(context_, &backend), OPAL_OK) << opal_get_last_error_message();
    gl_.Enable(0x1234);  // the host's own mistake: GL_INVALID_ENUM, now pending
    ASSERT_EQ(host_->debug_message_count(), 1u);
    host_->clear_debug_messages();
    opal_test_scene_desc scene;
    ASSERT_EQ(opal_test_scene_desc_defaults(&scene), OPAL_OK);
    scene.clear = 1;
    const opal_frame_desc frame = camera();
    EXPECT_EQ(opal_test_scene_render(backend, &frame, &scene), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(g_warnings.size(), 1u);
    EXPECT_NE(g_warnings[0].find("GL_INVALID_ENUM"), std::string::npos) << g_warnings[0];
    EXPECT_EQ(g_warning_ids[0], uint32_t(OPAL_MESSAGE_BACKEND_CALL_FAILED));
    EXPECT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
    ASSERT_EQ(opal_backend_destroy(backend), OPAL_OK);
}

}  // namespace
