#include "screen/passes.h"

#include <cmath>

namespace opal::screen {

namespace {

struct CopyConstants {
    float offset[4];
};

struct DownsampleConstants {
    float inverse_row2[4];
    float inverse_row3[4];
    float viewport[4];
    float depth[4];  // depth_to_ndc, host depth present, 0
    float block[4];  // k, origin x, origin y, 0
};
static_assert(sizeof(DownsampleConstants) <= rhi::kMaxPushConstantBytes, "push constants");

// One full-screen triangle over the whole of `target`, sampling `source` at binding 0 with
// `constants` pushed; both end Sampled.
void draw_fullscreen(rhi::CommandList& commands, rhi::Pipeline& pipeline, rhi::Texture& source, rhi::Sampler& sampler,
                     const void* constants, uint32_t size, rhi::Texture& target, opal_clip_depth clip_depth) {
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0].texture = &target;
    pass.colors[0].load = rhi::LoadOp::DontCare;  // every texel is written
    pass.clip_depth = clip_depth;
    commands.transition(source, rhi::TextureState::Sampled);
    commands.begin_render_pass(pass);
    commands.set_pipeline(pipeline);
    commands.bind_texture(0, source, sampler);
    commands.push_constants(constants, size);
    commands.draw(3, 1, 0, 0);
    commands.end_render_pass();
    commands.transition(target, rhi::TextureState::Sampled);
}

}  // namespace

DepthLinearization depth_linearization(const rhi::FrameView& view) {
    DepthLinearization d{};
    const float* m = view.inverse_projection.m;  // column-major: element (row, column) at [column * 4 + row]
    for (int column = 0; column < 4; ++column) {
        d.inverse_row2[column] = m[column * 4 + 2];
        d.inverse_row3[column] = m[column * 4 + 3];
    }
    d.viewport[0] = view.viewport.x;
    d.viewport[1] = view.viewport.y;
    d.viewport[2] = view.viewport.width;
    d.viewport[3] = view.viewport.height;
    // Window depth -> NDC z: [0, 1] stays, [-1, 1] is 2 d - 1 (glDepthRange(0, 1)).
    const bool zero_to_one = view.clip_depth == OPAL_CLIP_DEPTH_ZERO_TO_ONE;
    d.depth_to_ndc[0] = zero_to_one ? 1.0f : 2.0f;
    d.depth_to_ndc[1] = zero_to_one ? 0.0f : -1.0f;
    return d;
}

Passes::Passes(core::Context& context, rhi::Device& device)
    : context_(context), device_(device), pipelines_(&context.allocator()) {}

Result Passes::sampler() {
    if (nearest_) return OPAL_OK;
    rhi::SamplerDesc desc;
    desc.min_filter = desc.mag_filter = rhi::Filter::Nearest;
    return device_.create_sampler(desc, &nearest_);
}

Result Passes::pipeline_for(Program program, rhi::Format format, rhi::Pipeline** out) {
    for (Entry& entry : pipelines_)
        if (entry.program == program && entry.format == format) {
            *out = entry.pipeline.get();
            return OPAL_OK;
        }
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = kFullscreenVertexShader;
    desc.color_count = 1;
    desc.color_formats[0] = format;
    desc.bindings.slot_count = 1;
    desc.bindings.slots[0] = {0, rhi::BindingType::SampledTexture, rhi::kStageFragment};
    desc.bindings.push_constant_stages = rhi::kStageFragment;
    if (program == Program::Copy) {
        desc.fragment_shader = "screen/shaders/copy.frag";
        desc.bindings.push_constant_bytes = sizeof(CopyConstants);
        desc.debug_name = "opal.screen.copy";
    } else {
        desc.fragment_shader = "screen/shaders/depth_downsample.frag";
        desc.bindings.push_constant_bytes = sizeof(DownsampleConstants);
        desc.debug_name = "opal.screen.depth_downsample";
    }
    Entry entry{program, format, {}};
    OPAL_TRY(device_.create_graphics_pipeline(desc, &entry.pipeline));
    pipelines_.push_back(std::move(entry));
    *out = pipelines_.back().pipeline.get();
    return OPAL_OK;
}

Result Passes::copy_color(rhi::CommandList& commands, rhi::Texture& source, uint32_t x, uint32_t y,
                          rhi::Texture& destination, opal_clip_depth clip_depth) {
    rhi::Pipeline* pipeline = nullptr;
    OPAL_TRY(sampler());
    OPAL_TRY(pipeline_for(Program::Copy, destination.desc().format, &pipeline));
    const CopyConstants constants = {{float(x), float(y), 0.0f, 0.0f}};
    draw_fullscreen(commands, *pipeline, source, *nearest_, &constants, sizeof(constants), destination, clip_depth);
    return commands.status();
}

Result Passes::copy_scene_color(const rhi::FrameView& view, rhi::TexturePool& pool, uint32_t purpose,
                                rhi::Texture** out) {
    rhi::Texture& color = *view.frame.targets.color;
    rhi::TextureDesc desc;
    desc.width = uint32_t(std::ceil(view.viewport.width));
    desc.height = uint32_t(std::ceil(view.viewport.height));
    desc.format = color.desc().format;
    desc.usage = rhi::kTextureSampled | rhi::kTextureColorTarget;
    desc.debug_name = "opal.screen.scene_color";
    OPAL_TRY(pool.get(purpose, desc, out));
    return copy_color(*view.frame.commands, color, uint32_t(view.viewport.x), uint32_t(view.viewport.y), **out,
                      view.clip_depth);
}

Result Passes::downsample_depth(rhi::CommandList& commands, const rhi::FrameView& view, rhi::Texture& depth,
                                bool host_depth, uint32_t k, rhi::Texture& destination) {
    rhi::Pipeline* pipeline = nullptr;
    OPAL_TRY(sampler());
    OPAL_TRY(pipeline_for(Program::DepthDownsample, destination.desc().format, &pipeline));
    const DepthLinearization d = depth_linearization(view);
    DownsampleConstants constants{};
    for (int i = 0; i < 4; ++i) {
        constants.inverse_row2[i] = d.inverse_row2[i];
        constants.inverse_row3[i] = d.inverse_row3[i];
        constants.viewport[i] = d.viewport[i];
    }
    constants.depth[0] = d.depth_to_ndc[0];
    constants.depth[1] = d.depth_to_ndc[1];
    constants.depth[2] = host_depth ? 1.0f : 0.0f;
    constants.block[0] = float(k);
    constants.block[1] = view.viewport.x;
    constants.block[2] = view.viewport.y;
    draw_fullscreen(commands, *pipeline, depth, *nearest_, &constants, sizeof(constants), destination, view.clip_depth);
    return commands.status();
}

}  // namespace opal::screen
