#include "particles/render/renderer.h"

#include "particles/optics/opacity.h"
#include "particles/render/detail_volume.h"
#include "particles/sim/radix_sort.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace opal::particles::render {

namespace {

namespace optics = opal::particles::optics;

constexpr uint32_t kUpdateChunk = 65536;  // update_buffer's largest write

// The world point p in view space (column-major view matrix).
void to_view(const core::Mat4& view, float x, float y, float z, float out[3]) {
    const float in[4] = {x, y, z, 1.0f};
    float result[4];
    core::mat4_transform_point(view, in, result);
    for (int k = 0; k < 3; ++k) out[k] = result[k];
}

// Planar modes: the square P.xy -/+ r in the plane at z_p, hidden once the near plane passes
// it (the classic billboard's pop).
optics::Billboard planar_bounds(const optics::Sphere& sphere, double near_plane) {
    optics::Billboard quad;
    quad.depth = -sphere.center.z;
    if (quad.depth <= std::max(near_plane, 0.0)) return quad;  // Hidden
    quad.coverage = optics::Coverage::Rectangle;
    quad.x_min = sphere.center.x - sphere.radius;
    quad.x_max = sphere.center.x + sphere.radius;
    quad.y_min = sphere.center.y - sphere.radius;
    quad.y_max = sphere.center.y + sphere.radius;
    return quad;
}

// The far plane would clip a quad at z_p + r behind it although the front of the sphere
// may lie before it: such a quad is drawn just inside the far plane instead, scaled about the
// eye (perspective; unscaled for an orthographic projection) so that it covers the same
// pixels. The fragment shader still finds Q on the plane at z_p + r.
void pull_inside_far_plane(const rhi::FrameView& view, optics::Billboard* quad) {
    if (view.infinite_far || quad->coverage != optics::Coverage::Rectangle) return;
    const double limit = view.near_plane + (double(view.far_plane) - view.near_plane) * 0.999;
    if (quad->depth <= limit) return;
    const bool perspective = view.projection.m[11] != 0.0f;  // clip w depends on view z
    const double scale = perspective ? limit / quad->depth : 1.0;
    quad->x_min *= scale;
    quad->x_max *= scale;
    quad->y_min *= scale;
    quad->y_max *= scale;
    quad->depth = limit;
}

}  // namespace

void back_to_front(const float* depths, uint32_t count, uint32_t* keys, uint32_t* keys_scratch,
                   uint32_t* index_scratch, uint32_t* histograms, uint32_t* order) {
    // Inverting the order-preserving key sorts largest first; the radix sort is stable, so equal
    // depths keep array order. One thread: a renderer draws at most 65536 particles.
    namespace sim = opal::particles::sim;
    for (uint32_t i = 0; i < count; ++i) keys[i] = ~sim::float_sort_key(depths[i]);
    sim::radix_sort(keys, keys_scratch, index_scratch, histograms, count, 1, order);
}

Renderer::Renderer(core::Context& context, rhi::Device& device)
    : context_(context),
      device_(device),
      pipelines_(&context.allocator()),
      transients_(context, device),
      screen_(context, device),
      staging_(&context.allocator()),
      centers_(&context.allocator()),
      depths_(&context.allocator()),
      order_(&context.allocator()),
      sort_scratch_(&context.allocator()) {}

Result Renderer::create(uint32_t max_particles, const float* table, uint32_t texel_count, float min_temperature,
                        float max_temperature) {
    max_particles_ = max_particles;
    texel_count_ = texel_count;
    min_temperature_ = min_temperature;
    max_temperature_ = max_temperature;
    staging_.resize(max_particles);
    centers_.resize(size_t(max_particles) * 3);
    depths_.resize(max_particles);
    order_.resize(max_particles);
    sort_scratch_.resize(size_t(max_particles) * 3 + opal::particles::sim::kRadixBuckets);

    rhi::BufferDesc desc;
    desc.size = uint64_t(max_particles) * sizeof(GpuParticle);
    desc.usage = rhi::kBufferStorage | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.particle_renderer.particles";
    OPAL_TRY(device_.create_buffer(desc, nullptr, &particles_));
    desc.size = uint64_t(texel_count) * 3 * sizeof(float);
    desc.usage = rhi::kBufferStorage;
    desc.debug_name = "opal.particle_renderer.blackbody";
    OPAL_TRY(device_.create_buffer(desc, table, &table_));
    desc.size = sizeof(RenderUniforms);
    desc.usage = rhi::kBufferUniform | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.particle_renderer.uniforms";
    OPAL_TRY(device_.create_buffer(desc, nullptr, &uniforms_));

    rhi::TextureDesc texture;
    texture.format = rhi::Format::R32Float;
    texture.usage = rhi::kTextureSampled;
    texture.debug_name = "opal.particle_renderer.no_depth";
    const float far_value = 1.0f;
    rhi::TextureData data{&far_value, sizeof(far_value)};
    OPAL_TRY(device_.create_texture(texture, &data, &no_depth_));
    rhi::SamplerDesc sampler;
    sampler.min_filter = sampler.mag_filter = rhi::Filter::Nearest;
    OPAL_TRY(device_.create_sampler(sampler, &sampler_));
    sampler.min_filter = sampler.mag_filter = rhi::Filter::Linear;
    sampler.address_u = sampler.address_v = sampler.address_w = rhi::AddressMode::Repeat;
    OPAL_TRY(device_.create_sampler(sampler, &detail_sampler_));
    return set_detail_volume(OPAL_PARTICLE_DETAIL_PROCEDURAL_WIDTH, OPAL_PARTICLE_DETAIL_PROCEDURAL_HEIGHT,
                             OPAL_PARTICLE_DETAIL_PROCEDURAL_DEPTH, 0, nullptr, 1, 0);
}

Result Renderer::set_detail_volume(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, const float* host,
                                   uint32_t channels, uint32_t frames_x) {
    const size_t count = size_t(width) * height * depth;
    core::Vector<float> scratch(&context_.allocator());
    core::Vector<uint16_t> texels(&context_.allocator());
    scratch.resize(count);
    texels.resize(count * 4);
    detail_volume_texels(width, height, depth, seed, host, channels, frames_x, scratch.data(), texels.data());
    rhi::TextureDesc desc;
    desc.type = rhi::TextureType::Texture3D;
    desc.format = rhi::Format::RGBA16Float;
    desc.width = width;
    desc.height = height;
    desc.depth = depth;
    desc.usage = rhi::kTextureSampled;
    desc.debug_name = "opal.particle_renderer.detail_volume";
    rhi::TextureData data{texels.data(), texels.size() * sizeof(uint16_t)};
    core::Owned<rhi::Texture> volume;
    OPAL_TRY(device_.create_texture(desc, &data, &volume));
    detail_ = std::move(volume);
    return OPAL_OK;
}

void Renderer::set_detail_texture(core::Owned<rhi::Texture> texture) { detail_ = std::move(texture); }

bool Renderer::uses_detail_volume(Program program) {
    return program != Program::Billboards && program != Program::BillboardsReduced;
}

Result Renderer::pipeline_for(Program program, rhi::Format color, rhi::Pipeline** out) {
    for (PipelineEntry& entry : pipelines_)
        if (entry.program == program && entry.color == color) {
            *out = entry.pipeline.get();
            return OPAL_OK;
        }
    rhi::GraphicsPipelineDesc desc;
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex | rhi::kStageFragment};
    desc.color_count = 1;
    desc.color_formats[0] = color;
    bool blend = true;
    switch (program) {
        case Program::Billboards:
        case Program::BillboardsReduced:
        case Program::BillboardsFull:
        case Program::BillboardsFullReduced:
        case Program::BillboardsHeat:
        case Program::Heat:
            desc.vertex_shader = "particles/render/shaders/particle_billboard.vert";
            // The lean variants have no detail volume: binding 4 only where it is sampled (so a
            // host's detail texture that has gone fails only the renders that read it).
            desc.bindings.slot_count = uses_detail_volume(program) ? 5 : 4;
            desc.bindings.slots[1] = {1, rhi::BindingType::StorageBuffer, rhi::kStageVertex};
            desc.bindings.slots[2] = {2, rhi::BindingType::StorageBuffer, rhi::kStageFragment};
            desc.bindings.slots[3] = {3, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.bindings.slots[4] = {4, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            if (program == Program::Billboards) {
                desc.fragment_shader = "particles/render/shaders/particle_billboard.frag";
                desc.debug_name = "opal.particle_renderer.billboards";
            } else if (program == Program::BillboardsReduced) {
                desc.fragment_shader = "particles/render/shaders/particle_billboard_reduced.frag";
                desc.debug_name = "opal.particle_renderer.billboards_reduced";
            } else if (program == Program::BillboardsFull) {
                // With the detail volume and the LINEAR profile (the lean one has neither).
                desc.fragment_shader = "particles/render/shaders/particle_billboard_full.frag";
                desc.debug_name = "opal.particle_renderer.billboards_full";
            } else if (program == Program::BillboardsFullReduced) {
                desc.fragment_shader = "particles/render/shaders/particle_billboard_full_reduced.frag";
                desc.debug_name = "opal.particle_renderer.billboards_full_reduced";
            } else if (program == Program::BillboardsHeat) {
                // Fire colour into attachment 0 and its heat into attachment 1 (MRT).
                desc.fragment_shader = "particles/render/shaders/particle_billboard_heat.frag";
                desc.color_count = 2;
                desc.color_formats[1] = rhi::Format::RGBA16Float;
                desc.debug_name = "opal.particle_renderer.billboards_heat";
            } else {
                desc.fragment_shader = "particles/render/shaders/particle_heat.frag";
                desc.debug_name = "opal.particle_renderer.heat";
            }
            break;
        case Program::Composite:
            desc.vertex_shader = screen::kFullscreenVertexShader;
            desc.fragment_shader = "particles/render/shaders/particle_composite.frag";
            desc.bindings.slot_count = 4;
            desc.bindings.slots[1] = {3, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.bindings.slots[2] = {4, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.bindings.slots[3] = {6, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.debug_name = "opal.particle_renderer.composite";
            break;
        case Program::Shimmer:
            desc.vertex_shader = screen::kFullscreenVertexShader;
            desc.fragment_shader = "particles/render/shaders/particle_shimmer.frag";
            desc.bindings.slot_count = 3;
            desc.bindings.slots[1] = {4, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.bindings.slots[2] = {5, rhi::BindingType::SampledTexture, rhi::kStageFragment};
            desc.debug_name = "opal.particle_renderer.shimmer";
            blend = false;
            break;
    }
    if (blend)
        for (uint32_t k = 0; k < desc.color_count; ++k) {
            // Premultiplied "over": dst = src + (1 - src.a) dst, for colour and alpha alike.
            desc.blend[k].enable = true;
            desc.blend[k].src_color = desc.blend[k].src_alpha = rhi::BlendFactor::One;
            desc.blend[k].dst_color = desc.blend[k].dst_alpha = rhi::BlendFactor::OneMinusSrcAlpha;
        }
    desc.depth_format = rhi::Format::Undefined;  // the depth test is off: occlusion is Zs in the shader
    desc.cull = rhi::CullMode::None;
    PipelineEntry entry{program, color, {}};
    OPAL_TRY(device_.create_graphics_pipeline(desc, &entry.pipeline));
    pipelines_.push_back(std::move(entry));
    *out = pipelines_.back().pipeline.get();
    return OPAL_OK;
}

Result Renderer::targets_for(uint32_t width, uint32_t height, ReducedTargets* out) {
    rhi::TextureDesc desc;
    desc.width = width;
    desc.height = height;
    desc.usage = rhi::kTextureSampled | rhi::kTextureColorTarget;
    desc.format = rhi::Format::R32Float;
    desc.debug_name = "opal.particle_renderer.block_depth";
    OPAL_TRY(transients_.get(kBlockDepth, desc, &out->nearest));
    desc.format = rhi::Format::RGBA16Float;
    desc.debug_name = "opal.particle_renderer.reduced_color";
    return transients_.get(kReducedColor, desc, &out->color);
}

Result Renderer::heat_target_for(uint32_t width, uint32_t height, uint32_t divisor, const rhi::FrameView& view,
                                 bool* clear) {
    if (heat_pending_) {
        const rhi::TextureDesc& desc = heat_->desc();
        const float viewport[4] = {view.viewport.x, view.viewport.y, view.viewport.width, view.viewport.height};
        if (desc.width != width || desc.height != height || heat_divisor_ != divisor ||
            std::memcmp(heat_viewport_, viewport, sizeof(viewport)) != 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_PARTICLE_HEAT_TARGET_MISMATCH,
                              "this render writes heat for the viewport (%g, %g, %g, %g) of a %ux%u target at "
                              "resolution divisor %u, but the heat written since the last "
                              "opal_particle_renderer_apply_heat_shimmer is for (%g, %g, %g, %g) at divisor %u: apply "
                              "the shimmer first, or write all heat of a shimmer alike",
                              double(viewport[0]), double(viewport[1]), double(viewport[2]), double(viewport[3]),
                              view.frame.targets.color->desc().width, view.frame.targets.color->desc().height, divisor,
                              double(heat_viewport_[0]), double(heat_viewport_[1]), double(heat_viewport_[2]),
                              double(heat_viewport_[3]), heat_divisor_);
        *clear = false;
        return OPAL_OK;
    }
    rhi::TextureDesc desc;
    desc.width = width;
    desc.height = height;
    desc.format = rhi::Format::RGBA16Float;
    desc.usage = rhi::kTextureSampled | rhi::kTextureColorTarget;
    desc.debug_name = "opal.particle_renderer.heat";
    if (heat_) transients_.set_pinned(heat_, false);
    heat_ = nullptr;
    OPAL_TRY(transients_.get(kHeat, desc, &heat_));
    // Kept until the shimmer consumes it, whatever other sizes are requested meanwhile.
    transients_.set_pinned(heat_, true);
    heat_divisor_ = divisor;
    heat_viewport_[0] = view.viewport.x;
    heat_viewport_[1] = view.viewport.y;
    heat_viewport_[2] = view.viewport.width;
    heat_viewport_[3] = view.viewport.height;
    *clear = true;
    return OPAL_OK;
}

void Renderer::prepare_particles(const rhi::FrameView& view, const Batch& batch) {
    const uint32_t n = batch.count;
    for (uint32_t i = 0; i < n; ++i) {
        float center[3];
        to_view(view.view, batch.position[0][i], batch.position[1][i], batch.position[2][i], center);
        std::memcpy(&centers_[3 * size_t(i)], center, sizeof(center));
        depths_[i] = -center[2];
    }
    uint32_t* scratch = sort_scratch_.data();
    back_to_front(depths_.data(), n, scratch, scratch + max_particles_, scratch + 2 * size_t(max_particles_),
                  scratch + 3 * size_t(max_particles_), order_.data());
    const bool spherical = batch.mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL ||
                           batch.mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE;
    const optics::RayModel ray_model = batch.mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE
                                           ? optics::RayModel::Perspective
                                           : optics::RayModel::Paper;
    for (uint32_t k = 0; k < n; ++k) {
        const uint32_t i = order_[k];
        const float* center = &centers_[3 * size_t(i)];
        optics::Sphere sphere;
        sphere.center = {center[0], center[1], center[2]};
        sphere.radius = batch.radius[i];
        sphere.density = batch.extinction[i];
        const optics::Billboard quad =
            spherical ? optics::billboard_bounds(ray_model, sphere, view.near_plane) : planar_bounds(sphere, view.near_plane);
        optics::Billboard drawn = quad;
        if (spherical) pull_inside_far_plane(view, &drawn);
        GpuParticle& p = staging_[k];
        std::memcpy(p.center_radius, center, 3 * sizeof(float));
        p.center_radius[3] = batch.radius[i];
        p.material[0] = batch.extinction[i];
        p.material[1] = batch.albedo ? batch.albedo[i] : 0.0f;
        p.material[2] = batch.temperature ? batch.temperature[i] : 0.0f;
        p.material[3] = float(int(quad.coverage));
        p.quad[0] = float(drawn.x_min);
        p.quad[1] = float(drawn.y_min);
        p.quad[2] = float(drawn.x_max);
        p.quad[3] = float(drawn.y_max);
        p.plane[0] = float(quad.depth);
        p.plane[1] = float(drawn.depth);
        p.plane[2] = batch.detail_phase ? batch.detail_phase[i] : 0.0f;
        p.plane[3] = 0.0f;
    }
}

namespace {

// The uniforms every pass of a render or a shimmer shares: the camera, the viewport and the
// depth conventions.
void frame_uniforms(const rhi::FrameView& view, bool host_depth, RenderUniforms* uniforms) {
    *uniforms = RenderUniforms{};
    std::memcpy(uniforms->projection, view.projection.m, sizeof(uniforms->projection));
    std::memcpy(uniforms->inverse_projection, view.inverse_projection.m, sizeof(uniforms->inverse_projection));
    // The viewport and the window depth -> NDC z mapping, as every screen-space pass uses them.
    const screen::DepthLinearization depth = screen::depth_linearization(view);
    std::memcpy(uniforms->viewport, depth.viewport, sizeof(uniforms->viewport));
    uniforms->depth_params[0] = depth.depth_to_ndc[0];
    uniforms->depth_params[1] = depth.depth_to_ndc[1];
    uniforms->depth_params[2] = host_depth ? 1.0f : 0.0f;
    uniforms->depth_params[3] = view.near_plane;
}

uint32_t reduced_extent(float extent, uint32_t divisor) {
    return std::max(1u, uint32_t(std::ceil(extent / float(divisor))));
}

}  // namespace

Result Renderer::render(const rhi::FrameView& view, const Batch& batch) {
    if (batch.count == 0) return OPAL_OK;
    const rhi::FrameTargets& targets = view.frame.targets;
    rhi::CommandList& commands = *view.frame.commands;
    const uint32_t divisor = batch.divisor;
    const bool reduced = divisor > 1;
    const bool color = batch.writes_color();
    const bool heat = batch.writes_heat();
    const uint32_t pass_width = reduced ? reduced_extent(view.viewport.width, divisor) : 0;
    const uint32_t pass_height = reduced ? reduced_extent(view.viewport.height, divisor) : 0;
    rhi::Pipeline* pipeline = nullptr;
    rhi::Pipeline* composite = nullptr;
    ReducedTargets reduced_targets;
    ReducedTargets* low = &reduced_targets;
    const bool full = batch.detail || batch.profile == OPAL_PARTICLE_DENSITY_PROFILE_LINEAR;
    const Program program = !color  ? Program::Heat
                            : heat  ? Program::BillboardsHeat
                            : full  ? (reduced ? Program::BillboardsFullReduced : Program::BillboardsFull)
                                    : (reduced ? Program::BillboardsReduced : Program::Billboards);
    const rhi::Format pass_format = (reduced || !color) ? rhi::Format::RGBA16Float : targets.color->desc().format;
    OPAL_TRY(pipeline_for(program, pass_format, &pipeline));
    if (reduced) {
        if (color) OPAL_TRY(pipeline_for(Program::Composite, targets.color->desc().format, &composite));
        OPAL_TRY(targets_for(pass_width, pass_height, low));
    }
    bool clear_heat = false;
    if (heat) {
        // Full resolution: the heat is an attachment beside the host's colour target, so it has
        // the target's size and the host's pixel coordinates. Reduced: the reduced layer's.
        const uint32_t w = reduced ? pass_width : targets.color->desc().width;
        const uint32_t h = reduced ? pass_height : targets.color->desc().height;
        OPAL_TRY(heat_target_for(w, h, divisor, view, &clear_heat));
    }

    prepare_particles(view, batch);
    RenderUniforms uniforms;
    frame_uniforms(view, targets.depth != nullptr, &uniforms);
    // The light into view space (the view's rotation; its columns are orthonormal for a rigid
    // camera, and the direction is renormalised for any other).
    double light[3] = {};
    for (int row = 0; row < 3; ++row)
        for (int k = 0; k < 3; ++k) light[row] += double(view.view.m[k * 4 + row]) * batch.light_direction[k];
    const double length = std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    for (int k = 0; k < 3; ++k) uniforms.light_direction[k] = length > 0 ? float(light[k] / length) : 0.0f;
    uniforms.light_direction[3] = batch.phase_g;
    std::memcpy(uniforms.light_irradiance, batch.light_irradiance, sizeof(batch.light_irradiance));
    uniforms.light_irradiance[3] = float(batch.phase);
    std::memcpy(uniforms.ambient, batch.ambient_radiance, sizeof(batch.ambient_radiance));
    uniforms.ambient[3] = batch.emission_scale;
    uniforms.modes[0] = float(batch.mode);
    uniforms.modes[1] = float(batch.profile);
    uniforms.modes[2] = float(batch.kind == OPAL_PARTICLE_KIND_FIRE ? 1 : 0);
    uniforms.modes[3] = batch.soft_distance;
    uniforms.table[0] = float(texel_count_);
    uniforms.table[1] = min_temperature_;
    uniforms.table[2] = float(double(texel_count_ - 1) / (double(max_temperature_) - min_temperature_));
    // Reduced resolution: texel (i, j) of the reduced targets is the block whose host pixels
    // start at viewport.xy + k (i, j); the billboards' clip xy is rescaled so that the
    // reduced viewport (0, 0, low_width, low_height) covers k low_width >= viewport width
    // host pixels: ndc' = s ndc + (s - 1), s = viewport width / (k low_width).
    uniforms.lowres[0] = float(divisor);
    uniforms.lowres[1] = reduced ? view.viewport.x : 0.0f;
    uniforms.lowres[2] = reduced ? view.viewport.y : 0.0f;
    uniforms.lowres[3] = reduced ? 1.0f : 0.0f;
    uniforms.clip_scale[0] = reduced ? float(double(view.viewport.width) / (double(divisor) * pass_width)) : 1.0f;
    uniforms.clip_scale[1] = reduced ? float(double(view.viewport.height) / (double(divisor) * pass_height)) : 1.0f;
    uniforms.detail[0] = batch.detail ? 1.0f : 0.0f;
    uniforms.detail[1] = batch.detail_opacity;
    uniforms.detail[2] = batch.detail_temperature;
    uniforms.detail[3] = batch.detail_size;
    uniforms.detail2[0] = batch.detail_time;
    uniforms.detail2[1] = batch.heat_weight;

    // Uploads in command order, before the pass: each render of a frame sees its own batch.
    commands.update_buffer(*uniforms_, 0, &uniforms, sizeof(uniforms));
    const size_t bytes = size_t(batch.count) * sizeof(GpuParticle);
    for (size_t offset = 0; offset < bytes; offset += kUpdateChunk)
        commands.update_buffer(*particles_, offset, reinterpret_cast<const char*>(staging_.data()) + offset,
                               uint32_t(std::min<size_t>(kUpdateChunk, bytes - offset)));
    rhi::Texture& depth = targets.depth ? *targets.depth : *no_depth_;
    commands.transition(depth, rhi::TextureState::Sampled);

    // The particle pass: colour (host target, or the reduced layer) and/or heat.
    auto particle_pass = [&](rhi::Texture* color_target, bool clear_color, rhi::Texture& clip_depth) {
        rhi::RenderPassDesc pass;
        if (color_target) {
            pass.colors[pass.color_count].texture = color_target;
            pass.colors[pass.color_count].load = clear_color ? rhi::LoadOp::Clear : rhi::LoadOp::Load;
            ++pass.color_count;
        }
        if (heat) {
            pass.colors[pass.color_count].texture = heat_;
            pass.colors[pass.color_count].load = clear_heat ? rhi::LoadOp::Clear : rhi::LoadOp::Load;
            ++pass.color_count;
        }
        if (reduced) {
            pass.viewport.width = float(pass_width);
            pass.viewport.height = float(pass_height);
        } else {
            pass.viewport = view.viewport;
        }
        pass.mirror_winding = view.mirror_winding;
        pass.clip_depth = view.clip_depth;
        commands.begin_render_pass(pass);
        commands.set_pipeline(*pipeline);
        commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(RenderUniforms));
        commands.bind_storage_buffer(1, *particles_, 0, 0);
        commands.bind_storage_buffer(2, *table_, 0, 0);
        commands.bind_texture(3, clip_depth, *sampler_);
        if (uses_detail_volume(program)) commands.bind_texture(4, *detail_, *detail_sampler_);
        commands.draw(6 * batch.count, 1, 0, 0);
        commands.end_render_pass();
    };

    if (!reduced) {
        particle_pass(color ? targets.color : nullptr, false, depth);
    } else {
        // a. The nearest linear depth of each block.
        OPAL_TRY(screen_.downsample_depth(commands, view, depth, targets.depth != nullptr, divisor, *low->nearest));

        // b. The particles over transparent black, clipped at each block's nearest depth.
        particle_pass(color ? low->color : nullptr, true, *low->nearest);

        // c. Depth-aware upsample, "over" into the host's colour target.
        if (color) {
            commands.transition(*low->color, rhi::TextureState::Sampled);
            rhi::RenderPassDesc pass;
            pass.color_count = 1;
            pass.colors[0].texture = targets.color;
            pass.colors[0].load = rhi::LoadOp::Load;
            pass.viewport = view.viewport;
            pass.clip_depth = view.clip_depth;
            commands.begin_render_pass(pass);
            commands.set_pipeline(*composite);
            commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(RenderUniforms));
            commands.bind_texture(3, depth, *sampler_);
            commands.bind_texture(4, *low->nearest, *sampler_);
            commands.bind_texture(6, *low->color, *sampler_);
            commands.draw(3, 1, 0, 0);
            commands.end_render_pass();
        }
    }
    const Result status = commands.status();
    if (status == OPAL_OK && heat) heat_pending_ = true;
    return status;
}

Result Renderer::apply_shimmer(const rhi::FrameView& view, float strength) {
    if (!heat_pending_) return OPAL_OK;
    const float viewport[4] = {view.viewport.x, view.viewport.y, view.viewport.width, view.viewport.height};
    const bool same_target = heat_divisor_ > 1 || (heat_->desc().width == view.frame.targets.color->desc().width &&
                                                   heat_->desc().height == view.frame.targets.color->desc().height);
    if (std::memcmp(heat_viewport_, viewport, sizeof(viewport)) != 0 || !same_target)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_PARTICLE_HEAT_TARGET_MISMATCH,
                          "the heat was written for the viewport (%g, %g, %g, %g) of another frame's targets; this "
                          "frame's viewport is (%g, %g, %g, %g): shimmer with the targets and viewport the heat was "
                          "written for",
                          double(heat_viewport_[0]), double(heat_viewport_[1]), double(heat_viewport_[2]),
                          double(heat_viewport_[3]), double(viewport[0]), double(viewport[1]), double(viewport[2]),
                          double(viewport[3]));
    rhi::Texture& color = *view.frame.targets.color;
    const rhi::Format format = color.desc().format;
    rhi::Pipeline* shimmer = nullptr;
    OPAL_TRY(pipeline_for(Program::Shimmer, format, &shimmer));

    RenderUniforms uniforms;
    frame_uniforms(view, false, &uniforms);
    uniforms.lowres[0] = float(heat_divisor_);
    uniforms.detail2[2] = strength;
    rhi::CommandList& commands = *view.frame.commands;
    commands.update_buffer(*uniforms_, 0, &uniforms, sizeof(uniforms));
    commands.transition(*heat_, rhi::TextureState::Sampled);
    // 1. The viewport of the host's colour target into the scene copy.
    rhi::Texture* scene = nullptr;
    OPAL_TRY(screen_.copy_scene_color(view, transients_, kSceneCopy, &scene));
    // 2. Displaced back into the host's target.
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0].texture = &color;
    pass.colors[0].load = rhi::LoadOp::Load;
    pass.viewport = view.viewport;
    pass.clip_depth = view.clip_depth;
    commands.begin_render_pass(pass);
    commands.set_pipeline(*shimmer);
    commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(RenderUniforms));
    commands.bind_texture(4, *heat_, *sampler_);
    commands.bind_texture(5, *scene, *sampler_);
    commands.draw(3, 1, 0, 0);
    commands.end_render_pass();
    const Result status = commands.status();
    if (status == OPAL_OK) {
        heat_pending_ = false;
        transients_.set_pinned(heat_, false);
    }
    return status;
}

}  // namespace opal::particles::render
