// RHI-level tests of the GL backend on the headless GL host (EGL or OSMesa, GL 4.5 core). Every
// test asserts exact known answers and that KHR_debug reported no GL error.
#include "backends/gl/gl_functions.h"
#include "core/context.h"
#include "rhi/rhi.h"

#include "hosts/host.h"

#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <GL/osmesa.h>
#define EGL_NO_X11
#include <EGL/egl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using namespace opal;
using core::Owned;

uint32_t hash(uint32_t x) {  // integer_hash.comp's hash
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float half_to_float(uint16_t half) {
    const uint32_t exponent = (half >> 10) & 31, mantissa = half & 1023;
    const float magnitude = exponent ? std::ldexp(float(mantissa + 1024), int(exponent) - 25) : std::ldexp(float(mantissa), -24);
    return (half & 0x8000) ? -magnitude : magnitude;
}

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

class GlRhiTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        std::string error;
        host_ = hosts::create_gl_host(&error).release();
        ASSERT_NE(host_, nullptr) << error;
        opal_context_desc context_desc = {};
        context_desc.header = {OPAL_STRUCTURE_TYPE_CONTEXT_DESC, sizeof(context_desc), nullptr};
        context_desc.header_version = OPAL_HEADER_VERSION;
        context_ = new core::Context(context_desc);
        ASSERT_TRUE(hosts::gl_host_backend_desc(*host_, &desc_));
        ASSERT_EQ(backends::gl::load_gl_functions(nullptr, desc_.get_proc_address, nullptr, &gl_), OPAL_OK);
        Owned<rhi::Device> created;
        ASSERT_EQ(backends::create_gl_device(*context_, desc_, &created), OPAL_OK) << core::last_error_message();
        deleter_ = created.get_deleter();
        device_ = created.release();
    }
    static void TearDownTestSuite() {
        if (device_) deleter_(device_);
        device_ = nullptr;
        delete context_;
        delete host_;
    }
    void SetUp() override {
        ASSERT_NE(device_, nullptr);
        host_->clear_debug_messages();
    }
    void TearDown() override { EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages(); }

    rhi::Device& device() { return *device_; }

    Owned<rhi::Texture> texture(const rhi::TextureDesc& desc, const void* data = nullptr, size_t size = 0) {
        Owned<rhi::Texture> out;
        rhi::TextureData initial{data, size};
        EXPECT_EQ(device().create_texture(desc, data ? &initial : nullptr, &out), OPAL_OK) << core::last_error_message();
        return out;
    }

    static rhi::TextureDesc target_desc(rhi::Format format, uint32_t width, uint32_t height) {
        rhi::TextureDesc desc;
        desc.format = format;
        desc.width = width;
        desc.height = height;
        desc.usage = (rhi::is_depth_format(format) ? rhi::kTextureDepthTarget : rhi::kTextureColorTarget) | rhi::kTextureSampled;
        return desc;
    }

    // fullscreen.vert + hdr_gradient.frag, optionally writing depth with an ALWAYS test.
    Owned<rhi::Pipeline> gradient_pipeline(rhi::Format format, rhi::CullMode cull = rhi::CullMode::None,
                                           rhi::Format depth = rhi::Format::Undefined) {
        rhi::GraphicsPipelineDesc desc;
        desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
        desc.fragment_shader = "diagnostics/shaders/hdr_gradient.frag";
        desc.color_formats[0] = format;
        desc.cull = cull;
        desc.depth_format = depth;
        desc.depth_test = desc.depth_write = depth != rhi::Format::Undefined;
        desc.depth_compare = rhi::CompareOp::Always;
        desc.bindings.push_constant_bytes = 32;
        desc.bindings.push_constant_stages = rhi::kStageFragment;
        Owned<rhi::Pipeline> pipeline;
        EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
        return pipeline;
    }

    static hosts::Host* host_;
    static core::Context* context_;
    static opal_gl_backend_desc desc_;
    static backends::gl::GlFunctions gl_;
    static rhi::Device* device_;
    static core::OwnedDeleter deleter_;
};

hosts::Host* GlRhiTest::host_ = nullptr;
core::Context* GlRhiTest::context_ = nullptr;
opal_gl_backend_desc GlRhiTest::desc_ = {};
backends::gl::GlFunctions GlRhiTest::gl_;
rhi::Device* GlRhiTest::device_ = nullptr;
core::OwnedDeleter GlRhiTest::deleter_;

// Every product and sum of the gradient is a multiple of 1/128 below 2^10: exact in float.
const float kBase[4] = {1.0f, 2.0f, 0.5f, 4.0f};
const float kOffset[4] = {-3.0f, 0.25f, 8.0f, 1.0f};
float gradient(int channel, uint32_t x, uint32_t y, uint32_t width, uint32_t height) {
    const float u = (float(x) + 0.5f) / float(width), v = (float(y) + 0.5f) / float(height);
    return kBase[channel] * (1.0f + 15.0f * u) + kOffset[channel] * v;
}

TEST_F(GlRhiTest, ReportsDeviceInfo) {
    EXPECT_EQ(device().info().kind, rhi::BackendKind::GL);
    EXPECT_GE(device().info().api_version, 450u);  // llvmpipe offers exactly 4.5, GPUs 4.6
    EXPECT_NE(host_->description().find(device().info().device_name), std::string::npos) << device().info().device_name;
    // The host is the kind OPAL_GL_HOST asks for (create_gl_host fails rather than fall back).
    const std::string kind = std::getenv("OPAL_GL_HOST") ? std::getenv("OPAL_GL_HOST") : "";
    const std::string marker = kind == "egl" ? " / EGL " : kind == "osmesa" ? " / OSMesa" : " / ";
    EXPECT_NE(host_->description().find(marker), std::string::npos) << host_->description();
}

TEST_F(GlRhiTest, RejectsMissingFunctionsAndMissingContext) {
    Owned<rhi::Device> other;
    opal_gl_backend_desc broken = desc_;
    broken.get_proc_address = [](const char* name, void* user) -> void* {
        return std::strcmp(name, "glClipControl") == 0 ? nullptr : GlRhiTest::desc_.get_proc_address(name, user);
    };
    EXPECT_EQ(backends::create_gl_device(*context_, broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_MISSING_FUNCTION));
    EXPECT_NE(std::string(core::last_error_message()).find("glClipControl"), std::string::npos) << core::last_error_message();
    EXPECT_EQ(other, nullptr);

    broken.get_proc_address = nullptr;
    EXPECT_EQ(backends::create_gl_device(*context_, broken, &other), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_NULL_ARGUMENT));

    // No current context: release the host's (through its own API), try, and make it current again.
    ReleasedContext released;
    ASSERT_TRUE(released.released());
    const core::Result result = backends::create_gl_device(*context_, desc_, &other);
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
    g_real_shader_source = reinterpret_cast<PFNGLSHADERSOURCEPROC>(desc_.get_proc_address("glShaderSource", nullptr));
    opal_gl_backend_desc broken = desc_;
    broken.get_proc_address = [](const char* name, void* user) -> void* {
        if (std::strcmp(name, "glShaderSource") == 0) return reinterpret_cast<void*>(&broken_shader_source);
        return GlRhiTest::desc_.get_proc_address(name, user);
    };
    Owned<rhi::Device> other;
    ASSERT_EQ(backends::create_gl_device(*context_, broken, &other), OPAL_OK) << core::last_error_message();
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
    host_->clear_debug_messages();  // the driver may report the failed compile itself

    // On the working device: unknown names, wrong stages, and image bindings outside 0..7.
    EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    desc.fragment_shader = "diagnostics/shaders/no_such_shader.frag";
    EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_SHADER_FAILED));
    desc.fragment_shader = "diagnostics/shaders/fullscreen.vert";
    EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(core::last_error_message()).find("vertex shader, used as the fragment stage"), std::string::npos);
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

TEST_F(GlRhiTest, BufferRoundTripAndAccounting) {
    const rhi::MemoryUsage before = device().memory_usage();
    std::vector<uint32_t> data(256);
    for (uint32_t i = 0; i < data.size(); ++i) data[i] = hash(i);
    Owned<rhi::Buffer> buffer;
    ASSERT_EQ(device().create_buffer({data.size() * 4, rhi::kBufferStorage, "round trip"}, data.data(), &buffer), OPAL_OK)
        << core::last_error_message();
    EXPECT_EQ(device().memory_usage().buffer_bytes, before.buffer_bytes + 1024);
    EXPECT_EQ(device().memory_usage().buffer_count, before.buffer_count + 1);
    std::vector<uint32_t> read(256);
    ASSERT_EQ(device().read_buffer(*buffer, 0, read.data(), 1024), OPAL_OK);
    EXPECT_EQ(read, data);
    const uint32_t patch[3] = {7, 8, 9};
    ASSERT_EQ(device().write_buffer(*buffer, 40, patch, sizeof(patch)), OPAL_OK);
    ASSERT_EQ(device().read_buffer(*buffer, 36, read.data(), 20), OPAL_OK);
    EXPECT_EQ(read[0], data[9]);
    EXPECT_EQ(read[1], 7u);
    EXPECT_EQ(read[3], 9u);
    EXPECT_EQ(read[4], data[13]);

    EXPECT_EQ(device().write_buffer(*buffer, 1020, patch, 8), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(device().read_buffer(*buffer, ~0ull, read.data(), 4), OPAL_ERROR_INVALID_ARGUMENT);
    Owned<rhi::Buffer> empty;
    EXPECT_EQ(device().create_buffer({0, rhi::kBufferStorage, "empty"}, nullptr, &empty), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_ZERO_SIZE));
    buffer.reset();
    EXPECT_EQ(device().memory_usage().buffer_bytes, before.buffer_bytes);
    EXPECT_EQ(device().memory_usage().buffer_count, before.buffer_count);
}

TEST_F(GlRhiTest, TexturesUploadAndReadBackExactly) {
    struct Case {
        rhi::TextureType type;
        rhi::Format format;
        uint32_t width, height, depth, mips;
    } cases[] = {
        {rhi::TextureType::Texture2D, rhi::Format::RGBA8Unorm, 13, 7, 1, 3},
        {rhi::TextureType::Texture2D, rhi::Format::BGRA8Unorm, 5, 3, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA8Srgb, 6, 2, 1, 1},  // raw bytes: no sRGB decode
        {rhi::TextureType::Texture2D, rhi::Format::BGRA8Srgb, 2, 6, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA16Float, 8, 5, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA32Float, 4, 9, 1, 2},
        {rhi::TextureType::Texture2D, rhi::Format::R32Float, 17, 3, 1, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA8Unorm, 5, 4, 3, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA16Float, 3, 2, 5, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA32Float, 2, 3, 2, 1},
        {rhi::TextureType::Texture3D, rhi::Format::R32Float, 4, 4, 4, 3},
        {rhi::TextureType::Cube, rhi::Format::RGBA8Unorm, 3, 3, 1, 1},
        {rhi::TextureType::Cube, rhi::Format::RGBA16Float, 4, 4, 1, 1},
        {rhi::TextureType::Cube, rhi::Format::RGBA32Float, 2, 2, 1, 2},
        {rhi::TextureType::Cube, rhi::Format::R32Float, 5, 5, 1, 1},
    };
    const rhi::MemoryUsage before = device().memory_usage();
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(rhi::format_name(c.format)) + " type " + std::to_string(int(c.type)));
        const uint32_t layers = c.type == rhi::TextureType::Cube ? 6 : 1;
        const size_t layer_bytes = size_t(c.width) * c.height * c.depth * rhi::readback_texel_bytes(c.format);
        // Finite bit patterns for float formats (NaN payloads need not survive), any byte for unorm.
        std::vector<unsigned char> data(layer_bytes * layers);
        for (size_t i = 0; i < data.size(); i += 4) {
            uint32_t word = hash(uint32_t(i) + 11u);
            if (c.format == rhi::Format::RGBA16Float) word &= 0xBBFFBBFFu;
            if (c.format == rhi::Format::RGBA32Float || c.format == rhi::Format::R32Float) word &= 0xBFFFFFFFu;
            std::memcpy(&data[i], &word, 4);
        }
        rhi::TextureDesc desc;
        desc.type = c.type;
        desc.format = c.format;
        desc.width = c.width;
        desc.height = c.height;
        desc.depth = c.depth;
        desc.mip_levels = c.mips;
        Owned<rhi::Texture> tex = texture(desc, data.data(), data.size());
        ASSERT_NE(tex, nullptr);
        for (uint32_t layer = 0; layer < layers; ++layer) {
            std::vector<unsigned char> read(layer_bytes);
            ASSERT_EQ(device().read_texture(*tex, 0, layer, read.data(), read.size()), OPAL_OK) << core::last_error_message();
            EXPECT_EQ(0, std::memcmp(read.data(), data.data() + layer * layer_bytes, layer_bytes)) << "layer " << layer;
        }
        std::vector<unsigned char> wrong(layer_bytes + 4);
        EXPECT_EQ(device().read_texture(*tex, 0, 0, wrong.data(), wrong.size()), OPAL_ERROR_INVALID_ARGUMENT);
        EXPECT_EQ(device().read_texture(*tex, c.mips, 0, wrong.data(), layer_bytes), OPAL_ERROR_INVALID_ARGUMENT);
        EXPECT_EQ(device().read_texture(*tex, 0, layers, wrong.data(), layer_bytes), OPAL_ERROR_INVALID_ARGUMENT);
        // Accounting: every mip of every layer at storage size.
        uint64_t bytes = 0;
        for (uint32_t m = 0; m < c.mips; ++m)
            bytes += uint64_t(std::max(1u, c.width >> m)) * std::max(1u, c.height >> m) * std::max(1u, c.depth >> m) *
                     layers * rhi::storage_texel_bytes(c.format);
        EXPECT_EQ(device().memory_usage().texture_bytes, before.texture_bytes + bytes);
        EXPECT_EQ(device().memory_usage().texture_count, before.texture_count + 1);
        EXPECT_EQ(device().create_texture(desc, nullptr, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    }
    EXPECT_EQ(device().memory_usage().texture_bytes, before.texture_bytes);
    rhi::TextureDesc bad;
    bad.type = rhi::TextureType::Cube;
    bad.width = 4;
    bad.height = 2;
    Owned<rhi::Texture> none;
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
    bad = target_desc(rhi::Format::RGBA8Unorm, 4, 4);
    bad.mip_levels = 4;  // a 4-texel side has 3 levels
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
    bad.mip_levels = 1;
    bad.format = rhi::Format::RGBA8Srgb;
    bad.usage = rhi::kTextureStorage;
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FORMAT));
    EXPECT_EQ(none, nullptr);
}

TEST_F(GlRhiTest, HdrGradientRendersExactFloatsWithRowZeroAtNdcMinusOne) {
    const uint32_t width = 16, height = 8;
    for (rhi::Format format : {rhi::Format::RGBA32Float, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        Owned<rhi::Texture> target = texture(target_desc(format, width, height));
        Owned<rhi::Pipeline> pipeline = gradient_pipeline(format);
        ASSERT_TRUE(target && pipeline);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {9, 9, 9, 9}};
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        float constants[8];
        std::memcpy(constants, kBase, 16);
        std::memcpy(constants + 4, kOffset, 16);
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);
        commands->end_render_pass();
        commands->transition(*target, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

        std::vector<float> pixels(width * height * 4);
        if (format == rhi::Format::RGBA32Float) {
            ASSERT_EQ(device().read_texture(*target, 0, 0, pixels.data(), pixels.size() * 4), OPAL_OK);
        } else {
            std::vector<uint16_t> halves(pixels.size());
            ASSERT_EQ(device().read_texture(*target, 0, 0, halves.data(), halves.size() * 2), OPAL_OK);
            for (size_t i = 0; i < halves.size(); ++i) pixels[i] = half_to_float(halves[i]);
        }
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x)
                for (int c = 0; c < 4; ++c) {
                    const float expected = gradient(c, x, y, width, height);
                    const float got = pixels[(y * width + x) * 4 + c];
                    if (format == rhi::Format::RGBA32Float)
                        ASSERT_EQ(got, expected) << x << "," << y << " channel " << c;
                    else  // 11 significant bits, rounded to nearest: half an ulp
                        ASSERT_NEAR(got, expected, std::fabs(expected) * std::ldexp(1.0f, -11) + 1e-7f)
                            << x << "," << y << " channel " << c;
                }
        EXPECT_GT(pixels[(width - 1) * 4 + 3], 1.0f);  // values above 1 survive
    }
}

TEST_F(GlRhiTest, FrontFaceIsCounterClockwiseAndMirrorsOnRequest) {
    Owned<rhi::Texture> target = texture(target_desc(rhi::Format::RGBA32Float, 4, 4));
    Owned<rhi::Pipeline> pipeline = gradient_pipeline(rhi::Format::RGBA32Float, rhi::CullMode::Back);
    ASSERT_TRUE(target && pipeline);
    for (bool mirror : {false, true}) {
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {-1, -1, -1, -1}};
        pass.mirror_winding = mirror;
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        const float constants[8] = {1, 1, 1, 1, 0, 0, 0, 0};
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);  // fullscreen.vert's triangle is CCW in NDC
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        float pixel[4 * 16];
        ASSERT_EQ(device().read_texture(*target, 0, 0, pixel, sizeof(pixel)), OPAL_OK);
        EXPECT_EQ(pixel[0], mirror ? -1.0f : 1.0f + 15.0f * 0.125f) << "mirror " << mirror;
    }
}

// lit_mesh.vert/.frag with an identity transform and the light along the normal: every covered
// pixel is exactly the base colour. Exercises the vertex layout, base vertex, 16-bit indices and
// a uniform buffer, and the range checks that keep GL from reading past buffers.
TEST_F(GlRhiTest, IndexedDrawsReadVerticesIndicesAndUniforms) {
    Owned<rhi::Texture> target = texture(target_desc(rhi::Format::RGBA32Float, 4, 4));
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/lit_mesh.vert";
    desc.fragment_shader = "diagnostics/shaders/lit_mesh.frag";
    desc.vertex_layout.stride = 24;
    desc.vertex_layout.attribute_count = 2;
    desc.vertex_layout.attributes[0] = {0, rhi::VertexFormat::Float3, 0};
    desc.vertex_layout.attributes[1] = {1, rhi::VertexFormat::Float3, 12};
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex | rhi::kStageFragment};
    desc.bindings.slot_count = 1;
    desc.color_formats[0] = rhi::Format::RGBA32Float;
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    // Vertex 0 is never drawn (base vertex 1); the triangle covers the viewport.
    const float vertices[4][6] = {{9, 9, 9, 0, 0, 1}, {-1, -1, 0, 0, 0, 1}, {3, -1, 0, 0, 0, 1}, {-1, 3, 0, 0, 0, 1}};
    const uint16_t indices[4] = {7, 0, 1, 2};  // drawn from index 1
    float uniforms[40] = {};
    for (int i = 0; i < 4; ++i) uniforms[i * 5] = uniforms[16 + i * 5] = 1.0f;  // identity MVP and normal matrix
    const float base[4] = {0.25f, 0.5f, 0.75f, 1.0f}, light[4] = {0, 0, 1, 0};
    std::memcpy(uniforms + 32, base, 16);
    std::memcpy(uniforms + 36, light, 16);
    Owned<rhi::Buffer> vertex_buffer, index_buffer, uniform_buffer;
    ASSERT_EQ(device().create_buffer({sizeof(vertices), rhi::kBufferVertex, "vertices"}, vertices, &vertex_buffer), OPAL_OK);
    ASSERT_EQ(device().create_buffer({sizeof(indices), rhi::kBufferIndex, "indices"}, indices, &index_buffer), OPAL_OK);
    ASSERT_EQ(device().create_buffer({sizeof(uniforms), rhi::kBufferUniform, "uniforms"}, uniforms, &uniform_buffer), OPAL_OK);

    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {}};
    commands->bind_uniform_buffer(0, *uniform_buffer, 0, 0);  // before set_pipeline: bindings persist
    commands->begin_render_pass(pass);
    commands->set_pipeline(*pipeline);
    commands->bind_vertex_buffer(*vertex_buffer, 0);
    commands->bind_index_buffer(*index_buffer, 0, rhi::IndexType::Uint16);
    commands->draw_indexed(3, 1, 1, 1, 0);
    commands->end_render_pass();
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
    float pixels[16 * 4];
    ASSERT_EQ(device().read_texture(*target, 0, 0, pixels, sizeof(pixels)), OPAL_OK);
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) ASSERT_EQ(pixels[i * 4 + c], base[c]) << "pixel " << i << " channel " << c;

    // Reads past the index buffer (4 indices) or the vertex buffer (4 vertices) are refused.
    for (int past = 0; past < 2; ++past) {
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        commands->bind_uniform_buffer(0, *uniform_buffer, 0, 0);
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        commands->bind_vertex_buffer(*vertex_buffer, 0);
        commands->bind_index_buffer(*index_buffer, 0, rhi::IndexType::Uint16);
        if (past == 0)
            commands->draw_indexed(3, 1, 2, 0, 0);
        else
            commands->draw(3, 1, 2, 0);
        EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_ARGUMENT) << past;
        EXPECT_NE(std::string(core::last_error_message()).find("read past"), std::string::npos) << core::last_error_message();
        commands->end_render_pass();
        EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_ARGUMENT);
    }
}

// BGRA targets hold blue first in memory, and sRGB targets encode on write (as on Vulkan).
TEST_F(GlRhiTest, BgraAndSrgbTargetsMatchTheirVulkanMemoryLayout) {
    const struct {
        rhi::Format format;
        float clear[4];
        int expected[4];  // bytes in memory order
    } cases[] = {
        {rhi::Format::BGRA8Unorm, {1.0f, 0.4f, 0.0f, 0.2f}, {0, 102, 255, 51}},
        // linear 0.21586 is sRGB 128/255; unencoded it would be 55
        {rhi::Format::RGBA8Srgb, {0.21586f, 1.0f, 0.0f, 0.2f}, {128, 255, 0, 51}},
        {rhi::Format::BGRA8Srgb, {0.21586f, 1.0f, 0.0f, 0.2f}, {0, 255, 128, 51}},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(rhi::format_name(c.format));
        Owned<rhi::Texture> target = texture(target_desc(c.format, 2, 2));
        ASSERT_NE(target, nullptr);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0].texture = target.get();
        pass.colors[0].load = rhi::LoadOp::Clear;
        std::memcpy(pass.colors[0].clear_color, c.clear, sizeof(c.clear));
        commands->begin_render_pass(pass);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        unsigned char bytes[16];
        ASSERT_EQ(device().read_texture(*target, 0, 0, bytes, sizeof(bytes)), OPAL_OK);
        for (int i = 0; i < 16; ++i) EXPECT_NEAR(int(bytes[i]), c.expected[i % 4], 1) << "byte " << i;
    }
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

TEST_F(GlRhiTest, IntegerHashComputeMatchesCpuBitForBit) {
    const uint32_t count = 1000, seed = 12345, grid_width = 20, grid_height = 12;
    const float scale = 0.5f, bias = -3.25f;  // exact with or without fused multiply-add
    Owned<rhi::Buffer> values;
    ASSERT_EQ(device().create_buffer({count * 4, rhi::kBufferStorage, "hash values"}, nullptr, &values), OPAL_OK);
    rhi::TextureDesc grid_desc;
    grid_desc.format = rhi::Format::RGBA32Float;
    grid_desc.width = grid_width;
    grid_desc.height = grid_height;
    grid_desc.usage = rhi::kTextureStorage;
    Owned<rhi::Texture> grid = texture(grid_desc);
    rhi::ComputePipelineDesc desc;
    desc.compute_shader = "diagnostics/shaders/integer_hash.comp";
    desc.bindings.slots[0] = {0, rhi::BindingType::StorageBuffer, rhi::kStageCompute};
    desc.bindings.slots[1] = {1, rhi::BindingType::StorageTexture, rhi::kStageCompute, rhi::Format::RGBA32Float};
    desc.bindings.slot_count = 2;
    desc.bindings.push_constant_bytes = 32;
    desc.bindings.push_constant_stages = rhi::kStageCompute;
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_compute_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(grid);

    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->set_pipeline(*pipeline);
    commands->bind_storage_buffer(0, *values, 0, 0);
    commands->bind_storage_texture(1, *grid, 0);
    struct {
        uint32_t counts[4];
        float affine[4];
    } constants = {{count, seed, grid_width, grid_height}, {scale, bias, 0, 0}};
    commands->push_constants(&constants, sizeof(constants));
    commands->dispatch(4, 4, 1);  // 32 x 32 invocations: rows of 32 cover the 1000 values and the grid
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

    std::vector<float> got(count);
    ASSERT_EQ(device().read_buffer(*values, 0, got.data(), count * 4), OPAL_OK);
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(got[i], float(hash(i + seed) & 0xFFFFu) * scale + bias) << "value " << i;
    std::vector<float> cells(grid_width * grid_height * 4);
    ASSERT_EQ(device().read_texture(*grid, 0, 0, cells.data(), cells.size() * 4), OPAL_OK);
    for (uint32_t y = 0; y < grid_height; ++y)
        for (uint32_t x = 0; x < grid_width; ++x) {
            const float* cell = &cells[(y * grid_width + x) * 4];
            ASSERT_EQ(cell[0], float(x));
            ASSERT_EQ(cell[1], float(y));
            ASSERT_EQ(cell[2], float(x) * float(y));
            ASSERT_EQ(cell[3], float(hash(x + grid_width * y) & 0xFFu)) << x << "," << y;
        }

    // The same dispatch with the image missing, and with a storage format the texture lacks.
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->set_pipeline(*pipeline);
    commands->bind_storage_buffer(0, *values, 0, 0);
    commands->dispatch(1, 1, 1);
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::string(core::last_error_message()).find("binding 1"), std::string::npos) << core::last_error_message();
    EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_STATE);
    desc.bindings.slots[1].storage_format = rhi::Format::RGBA8Srgb;
    Owned<rhi::Pipeline> invalid;
    EXPECT_EQ(device().create_compute_pipeline(desc, &invalid), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FORMAT));
}

TEST_F(GlRhiTest, DepthTargetsClearAndReadBackAsFloat) {
    const struct {
        rhi::Format format;
        float tolerance;  // half a unorm step for unorm formats
    } cases[] = {{rhi::Format::Depth16, 0.5f / 65535}, {rhi::Format::Depth24Stencil8, 0.5f / 16777215},
                 {rhi::Format::Depth32Float, 0}, {rhi::Format::Depth32FloatStencil8, 0}};
    for (const auto& c : cases) {
        SCOPED_TRACE(rhi::format_name(c.format));
        Owned<rhi::Texture> depth = texture(target_desc(c.format, 6, 3));
        ASSERT_NE(depth, nullptr);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.depth = {depth.get(), rhi::LoadOp::Clear, 0.375f, false};
        commands->begin_render_pass(pass);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<float> values(18);
        ASSERT_EQ(device().read_texture(*depth, 0, 0, values.data(), values.size() * 4), OPAL_OK);
        for (float value : values) ASSERT_NEAR(value, 0.375f, c.tolerance);
    }
}

// The host's depth (written with host GL calls) sampled through a read-only depth attachment in
// a host frame and linearised with rows of the inverse of a GL [-1, 1] perspective projection.
// The host's own texture parameters on its depth texture (a swizzle that zeroes it, and stencil
// sampling of a depth-stencil texture) are the host's: Opal samples the depth as written.
TEST_F(GlRhiTest, LinearizesHostDepthInAHostFrame) {
    const uint32_t width = 8, height = 4;
    const double n = 0.5, f = 20.0;
    const float a = float((f + n) / (n - f)), b = float(2 * f * n / (n - f));  // clip z = a z + b, clip w = -z
    const auto texture_parameter =
        reinterpret_cast<PFNGLTEXTUREPARAMETERIPROC>(desc_.get_proc_address("glTextureParameteri", desc_.user_data));
    ASSERT_NE(texture_parameter, nullptr);
    for (bool host_parameters : {false, true})
    for (hosts::DepthFormat depth_format : {hosts::DepthFormat::Depth32F, hosts::DepthFormat::Depth24Stencil8}) {
        SCOPED_TRACE(int(depth_format));
        SCOPED_TRACE(host_parameters ? "host texture parameters" : "default texture parameters");
        ASSERT_TRUE(host_->create_targets(width, height, hosts::ColorFormat::RGBA32F, depth_format)) << host_->error();
        const GLuint host_depth = static_cast<const opal_gl_frame_targets*>(host_->begin_frame())->depth_texture;
        if (host_parameters) {
            const GLenum swizzles[] = {GL_TEXTURE_SWIZZLE_R, GL_TEXTURE_SWIZZLE_G, GL_TEXTURE_SWIZZLE_B, GL_TEXTURE_SWIZZLE_A};
            for (GLenum swizzle : swizzles) texture_parameter(host_depth, swizzle, GL_ZERO);
            if (depth_format == hosts::DepthFormat::Depth24Stencil8)
                texture_parameter(host_depth, GL_DEPTH_STENCIL_TEXTURE_MODE, GL_STENCIL_INDEX);
            ASSERT_EQ(gl_.GetError(), GLenum(GL_NO_ERROR));
        }
        std::vector<float> written(width * height);
        for (uint32_t i = 0; i < written.size(); ++i) written[i] = 0.05f + 0.0125f * float(i);
        ASSERT_TRUE(host_->write_depth(written)) << host_->error();
        std::vector<float> stored;
        ASSERT_TRUE(host_->read_depth(&stored)) << host_->error();

        rhi::GraphicsPipelineDesc desc;
        desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
        desc.fragment_shader = "diagnostics/shaders/linearize_depth.frag";
        desc.color_formats[0] = rhi::Format::RGBA32Float;
        desc.depth_format = depth_format == hosts::DepthFormat::Depth32F ? rhi::Format::Depth32Float : rhi::Format::Depth24Stencil8;
        desc.bindings.slots[0] = {1, rhi::BindingType::SampledTexture, rhi::kStageFragment};
        desc.bindings.slot_count = 1;
        desc.bindings.push_constant_bytes = 48;
        desc.bindings.push_constant_stages = rhi::kStageFragment;
        Owned<rhi::Pipeline> pipeline;
        ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
        rhi::SamplerDesc nearest;
        nearest.min_filter = nearest.mag_filter = rhi::Filter::Nearest;
        Owned<rhi::Sampler> sampler;
        ASSERT_EQ(device().create_sampler(nearest, &sampler), OPAL_OK);

        opal_frame_desc frame_desc = {};
        frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host_->begin_frame()};
        rhi::Frame frame;
        ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
        ASSERT_EQ(frame.targets.width, width);
        ASSERT_TRUE(frame.targets.color->is_host_target() && frame.targets.depth->is_host_target());
        EXPECT_EQ(frame.targets.depth->desc().format, desc.depth_format);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {frame.targets.color, rhi::LoadOp::DontCare, {}};
        pass.depth.texture = frame.targets.depth;
        pass.depth.read_only = true;
        frame.commands->transition(*frame.targets.depth, rhi::TextureState::DepthReadOnly);
        frame.commands->begin_render_pass(pass);
        frame.commands->set_pipeline(*pipeline);
        frame.commands->bind_texture(1, *frame.targets.depth, *sampler);
        // view z = -b / (ndc + a): rows 2 and 3 of the inverse give -b and ndc + a; ndc = 2 d - 1.
        const float constants[12] = {0, 0, 0, -b, 0, 0, 1, a, 2, -1, 0, 0};
        frame.commands->push_constants(constants, sizeof(constants));
        frame.commands->draw(3, 1, 0, 0);
        frame.commands->end_render_pass();
        ASSERT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
        ASSERT_TRUE(host_->end_frame()) << host_->error();

        std::vector<float> rgba, after;
        ASSERT_TRUE(host_->read_color(&rgba)) << host_->error();
        ASSERT_TRUE(host_->read_depth(&after)) << host_->error();
        EXPECT_EQ(after, stored);  // read-only: the host's depth is untouched
        for (uint32_t i = 0; i < width * height; ++i) {
            if (depth_format == hosts::DepthFormat::Depth32F)
                ASSERT_EQ(rgba[i * 4 + 1], stored[i]) << "sampled depth of pixel " << i;
            else
                ASSERT_NEAR(rgba[i * 4 + 1], stored[i], 1e-7f) << "sampled depth of pixel " << i;
            const double distance = double(b) / (2.0 * double(rgba[i * 4 + 1]) - 1.0 + double(a));
            ASSERT_NEAR(rgba[i * 4 + 0], distance, distance * 4e-6) << "pixel " << i;
        }
        GLint swizzle_r = 0;
        gl_.GetTextureParameteriv(host_depth, GL_TEXTURE_SWIZZLE_R, &swizzle_r);
        EXPECT_EQ(swizzle_r, host_parameters ? GL_ZERO : GL_RED);  // the host's texture keeps its parameters
    }
}

TEST_F(GlRhiTest, BeginFrameChecksTheChainAndReportsRecordingErrorsAtEndFrame) {
    ASSERT_TRUE(host_->create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F));
    const auto* host_targets = static_cast<const opal_gl_frame_targets*>(host_->begin_frame());
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), nullptr};
    rhi::Frame frame;
    auto expect = [&](const void* next, core::Result result, opal_message_id id, const char* text) {
        frame_desc.header.next = next;
        EXPECT_EQ(device().begin_frame(frame_desc, &frame), result) << text;
        EXPECT_EQ(core::last_message_id(), uint32_t(id)) << text << ": " << core::last_error_message();
        EXPECT_EQ(frame.commands, nullptr) << text;
    };
    expect(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no targets");
    EXPECT_NE(std::string(core::last_error_message()).find("frame->header.next (opal_gl_frame_targets)"), std::string::npos);
    opal_vulkan_frame_targets vulkan = {};
    vulkan.header = {OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS, sizeof(vulkan), nullptr};
    expect(&vulkan, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND, "Vulkan targets");
    opal_backend_info unrelated = {};
    unrelated.header = {OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(unrelated), nullptr};
    expect(&unrelated, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "unrelated struct");

    opal_gl_frame_targets truncated = *host_targets;  // the texture cases run through the C ABI
    truncated.header.size = 8;                         // in gl_state_restore_test.cpp
    expect(&truncated, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "truncated struct");

    // A valid frame whose recording fails still runs what came before and reports at end_frame.
    frame_desc.header.next = host_targets;
    ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    rhi::Frame second;
    EXPECT_EQ(device().begin_frame(frame_desc, &second), OPAL_ERROR_INVALID_STATE);  // one frame at a time
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {0.25f, 0.5f, 0.75f, 1}};
    frame.commands->begin_render_pass(pass);
    frame.commands->draw(3, 1, 0, 0);  // no pipeline
    EXPECT_EQ(frame.commands->status(), OPAL_ERROR_INVALID_STATE);
    frame.commands->end_render_pass();
    EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_STATE);  // already ended
    std::vector<float> rgba;
    ASSERT_TRUE(host_->read_color(&rgba));
    EXPECT_EQ(rgba[0], 64.0f / 255.0f);  // the clear ran: 0.25 -> 64
    EXPECT_EQ(rgba[2], 191.0f / 255.0f);
}

}  // namespace
