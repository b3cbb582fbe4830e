#include "rhi_test_fixture.h"

#include <vector>

namespace opal::test {

opal_gl_backend_desc RhiFixture::gl_desc_ = {};
opal_vulkan_backend_desc RhiFixture::vulkan_desc_ = {};
std::vector<uint32_t> RhiFixture::logged_ids_;

void RhiFixture::SetUp() {
    std::string error;
    const bool gl = kind_ == rhi::BackendKind::GL;
    host_ = gl ? hosts::create_gl_host(&error) : hosts::create_vulkan_host(&error);
    ASSERT_NE(host_, nullptr) << error;
    opal_context_desc context_desc = {};
    context_desc.header = {OPAL_STRUCTURE_TYPE_CONTEXT_DESC, sizeof(context_desc), nullptr};
    context_desc.header_version = OPAL_HEADER_VERSION;
    logged_ids_.clear();
    context_desc.log_callback = [](uint32_t, uint32_t id, const char*, void*) { logged_ids_.push_back(id); };
    context_ = std::make_unique<core::Context>(context_desc);
    core::Result result;
    if (gl) {
        gl_desc_ = {};
        ASSERT_TRUE(hosts::gl_host_backend_desc(*host_, &gl_desc_));
        result = backends::create_gl_device(*context_, gl_desc_, &device_);
    } else {
        vulkan_desc_ = {};
        ASSERT_TRUE(hosts::vulkan_host_backend_desc(*host_, &vulkan_desc_));
        result = backends::create_vulkan_device(*context_, vulkan_desc_, &device_);
    }
    ASSERT_EQ(result, OPAL_OK) << core::last_error_message();
    ASSERT_EQ(device_->kind(), kind_);
}

void RhiFixture::TearDown() {
    device_.reset();  // destruction is checked too
    if (host_) {
        EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages();
    }
    context_.reset();
    host_.reset();
}

Owned<rhi::Texture> RhiFixture::texture(const rhi::TextureDesc& desc, const void* data, size_t size) {
    Owned<rhi::Texture> out;
    rhi::TextureData initial{data, size};
    EXPECT_EQ(device().create_texture(desc, data ? &initial : nullptr, &out), OPAL_OK) << core::last_error_message();
    return out;
}

rhi::TextureDesc RhiFixture::target_desc(rhi::Format format, uint32_t width, uint32_t height) {
    rhi::TextureDesc desc;
    desc.format = format;
    desc.width = width;
    desc.height = height;
    desc.usage = (rhi::is_depth_format(format) ? rhi::kTextureDepthTarget : rhi::kTextureColorTarget) | rhi::kTextureSampled;
    return desc;
}

Owned<rhi::Pipeline> RhiFixture::gradient_pipeline(rhi::Format format, rhi::CullMode cull, rhi::Format depth) {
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

rhi::GraphicsPipelineDesc RhiFixture::linearize_pipeline_desc(rhi::Format depth) {
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
    desc.fragment_shader = "diagnostics/shaders/linearize_depth.frag";
    desc.color_formats[0] = rhi::Format::RGBA32Float;
    desc.depth_format = depth;
    desc.bindings.slots[0] = {1, rhi::BindingType::SampledTexture, rhi::kStageFragment};
    desc.bindings.slot_count = 1;
    desc.bindings.push_constant_bytes = 48;
    desc.bindings.push_constant_stages = rhi::kStageFragment;
    return desc;
}

void RhiFixture::expect_begin_frame_fails(const void* next, core::Result result, uint32_t id, const char* text) {
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), next};
    rhi::Frame frame;
    EXPECT_EQ(device().begin_frame(frame_desc, &frame), result) << text;
    EXPECT_EQ(core::last_message_id(), uint32_t(id)) << text << ": " << core::last_error_message();
    EXPECT_EQ(frame.commands, nullptr) << text;
}

void RhiFixture::fail_a_frame(const void* host_targets, bool end_pass) {
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host_targets};
    rhi::Frame frame;
    ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    rhi::Frame second;
    EXPECT_EQ(device().begin_frame(frame_desc, &second), OPAL_ERROR_INVALID_STATE);  // one frame at a time
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {0.25f, 0.5f, 0.75f, 1}};
    frame.commands->begin_render_pass(pass);
    frame.commands->draw(3, 1, 0, 0);  // no pipeline
    EXPECT_EQ(frame.commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
    if (end_pass) frame.commands->end_render_pass();
    EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
    EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_STATE);  // already ended
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
}

void RhiFixture::linearize_host_depth(hosts::DepthFormat depth_format, DepthRange range,
                                      const std::function<void()>& host_setup) {
    const uint32_t width = 8, height = 4;
    const double n = 0.5, f = 20.0;
    // Perspective with clip w = -z and clip z = a z + b, for the depth range asked for.
    const bool zero_to_one = range == DepthRange::ZeroToOne;
    const float a = float(zero_to_one ? f / (n - f) : (f + n) / (n - f));
    const float b = float(zero_to_one ? n * f / (n - f) : 2 * f * n / (n - f));
    // Rows 2 and 3 of the inverse projection, and ndc z = depth * scale + offset.
    // [-1, 1]: view z = -b / (ndc + a), ndc = 2 d - 1. [0, 1]: view z = -1 / (ndc / b + a / b), ndc = d.
    const float negative_one_to_one[12] = {0, 0, 0, -b, 0, 0, 1, a, 2, -1, 0, 0};
    const float zero_to_one_rows[12] = {0, 0, 0, -1, 0, 0, 1 / b, a / b, 1, 0, 0, 0};
    const float* constants = zero_to_one ? zero_to_one_rows : negative_one_to_one;
    const double tolerance = zero_to_one ? 2e-6 : 4e-6;  // relative, of the float32 linearisation

    ASSERT_TRUE(host().create_targets(width, height, hosts::ColorFormat::RGBA32F, depth_format)) << host().error();
    if (host_setup) host_setup();
    std::vector<float> written(width * height);
    // Depths below 0.5 keep ndc + a well away from zero, so the linearisation is well conditioned.
    for (uint32_t i = 0; i < written.size(); ++i) written[i] = 0.05f + 0.0125f * float(i);
    ASSERT_TRUE(host().write_depth(written)) << host().error();
    std::vector<float> stored;
    ASSERT_TRUE(host().read_depth(&stored)) << host().error();

    const rhi::GraphicsPipelineDesc desc = linearize_pipeline_desc(
        depth_format == hosts::DepthFormat::Depth32F ? rhi::Format::Depth32Float : rhi::Format::Depth24Stencil8);
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    rhi::SamplerDesc nearest;
    nearest.min_filter = nearest.mag_filter = rhi::Filter::Nearest;  // depth need not be filterable
    Owned<rhi::Sampler> sampler;
    ASSERT_EQ(device().create_sampler(nearest, &sampler), OPAL_OK);

    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host().begin_frame()};
    ASSERT_NE(frame_desc.header.next, nullptr) << host().error();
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
    frame.commands->push_constants(constants, 12 * sizeof(float));
    frame.commands->draw(3, 1, 0, 0);
    frame.commands->end_render_pass();
    ASSERT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(host().end_frame()) << host().error();

    std::vector<float> rgba, after;
    ASSERT_TRUE(host().read_color(&rgba)) << host().error();
    ASSERT_TRUE(host().read_depth(&after)) << host().error();
    EXPECT_EQ(after, stored);  // read-only: the host's depth is untouched
    for (uint32_t i = 0; i < width * height; ++i) {
        // D32F samples the stored float itself; D24 converts unorm to float on the GPU, exact to
        // within the conversion's rounding.
        const double depth = rgba[i * 4 + 1];
        if (depth_format == hosts::DepthFormat::Depth32F)
            ASSERT_EQ(rgba[i * 4 + 1], stored[i]) << "sampled depth of pixel " << i;
        else
            ASSERT_NEAR(rgba[i * 4 + 1], stored[i], 1e-7f) << "sampled depth of pixel " << i;
        const double ndc = zero_to_one ? depth : 2.0 * depth - 1.0;
        const double distance = double(b) / (ndc + double(a));
        ASSERT_NEAR(rgba[i * 4 + 0], distance, distance * tolerance) << "pixel " << i;
    }
}

}  // namespace opal::test
