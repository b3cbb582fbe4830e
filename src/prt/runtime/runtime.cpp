#include "prt/runtime/runtime.h"

#include <algorithm>
#include <cstring>

namespace opal::prt::runtime {

void pad_transfer(const float* transfer, uint64_t vectors, int order, float* out) {
    const int n = sh::coefficient_count(order), padded = padded_count(order);
    for (uint64_t k = 0; k < vectors; ++k)
        for (int i = 0; i < padded; ++i) out[k * padded + i] = i < n ? transfer[k * n + i] : 0.0f;
}

void resize_light(int order_in, const double* in, int order_out, double* out) {
    const int n_in = sh::coefficient_count(order_in), n_out = sh::coefficient_count(order_out);
    const int kept = std::min(n_in, n_out);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < n_out; ++i) out[c * n_out + i] = i < kept ? in[c * n_in + i] : 0.0;
}

void light_in_object_frame(int order, const double rotation[9], const double* light, double* out) {
    // The lighting is world space; the transfer is in the object's frame, which is the world
    // rotated by R: the light seen from the object is the world light rotated by R^T.
    double inverse[9];
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) inverse[c * 3 + r] = rotation[r * 3 + c];
    double matrix[sh::kMaxCoefficients * sh::kMaxCoefficients];
    sh::rotation_matrix(order, inverse, matrix);
    sh::apply_matrix(order, 3, matrix, light, out);
}

void compute_uniforms(const core::Mat4& view_projection, const core::Mat4& model, int order, int channels,
                      bool has_albedo, float exposure, const double* object_light, DiffuseUniforms* out) {
    *out = DiffuseUniforms{};
    const core::Mat4 mvp = core::mat4_multiply(view_projection, model);
    std::memcpy(out->model_view_projection, mvp.m, sizeof(out->model_view_projection));
    const int n = sh::coefficient_count(order), padded = padded_count(order);
    out->parameters[0] = exposure;
    out->parameters[1] = float(padded / 4);
    out->parameters[2] = float(channels);
    out->parameters[3] = has_albedo ? 1.0f : 0.0f;
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < n; ++i) out->light[c * padded + i] = float(object_light[c * n + i]);
}

DiffuseLighting::DiffuseLighting(core::Context& context, rhi::Device& device)
    : context_(context), device_(device), pipelines_(&context.allocator()) {}

Result DiffuseLighting::upload(const DiffuseMesh& mesh) {
    order_ = mesh.order;
    channels_ = mesh.channels;
    index_count_ = mesh.triangle_count * 3;
    rhi::BufferDesc desc;
    desc.size = uint64_t(mesh.vertex_count) * 3 * sizeof(float);
    desc.usage = rhi::kBufferVertex | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.positions";
    OPAL_TRY(device_.create_buffer(desc, mesh.positions, &positions_));
    desc.size = uint64_t(index_count_) * sizeof(uint32_t);
    desc.usage = rhi::kBufferIndex | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.indices";
    OPAL_TRY(device_.create_buffer(desc, mesh.indices, &indices_));
    const uint64_t vectors = uint64_t(mesh.vertex_count) * mesh.channels;
    core::Vector<float> padded(&context_.allocator());
    padded.resize(vectors * padded_count(mesh.order));
    pad_transfer(mesh.transfer, vectors, mesh.order, padded.data());
    desc.size = padded.size() * sizeof(float);
    desc.usage = rhi::kBufferStorage | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.transfer";
    OPAL_TRY(device_.create_buffer(desc, padded.data(), &transfer_));
    if (mesh.albedos) {
        desc.size = uint64_t(mesh.vertex_count) * 3 * sizeof(float);
        desc.debug_name = "opal.prt_lighting.albedos";
        OPAL_TRY(device_.create_buffer(desc, mesh.albedos, &albedos_));
    }
    desc.size = sizeof(DiffuseUniforms);
    desc.usage = rhi::kBufferUniform | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.uniforms";
    OPAL_TRY(device_.create_buffer(desc, nullptr, &uniforms_));
    return OPAL_OK;
}

void DiffuseLighting::set_world_light(int order, const double* light) {
    resize_light(order, light, order_, world_light_);
    has_light_ = true;
}

Result DiffuseLighting::pipeline_for(rhi::Format color, rhi::Format depth, rhi::CompareOp compare,
                                     rhi::Pipeline** out) {
    for (PipelineEntry& entry : pipelines_)
        if (entry.color == color && entry.depth == depth && entry.compare == compare) {
            *out = entry.pipeline.get();
            return OPAL_OK;
        }
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "prt/runtime/shaders/prt_diffuse.vert";
    desc.fragment_shader = "prt/runtime/shaders/prt_diffuse.frag";
    desc.vertex_layout.stride = 3 * sizeof(float);
    desc.vertex_layout.attribute_count = 1;
    desc.vertex_layout.attributes[0] = {0, rhi::VertexFormat::Float3, 0};
    desc.bindings.slot_count = 3;
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex};
    desc.bindings.slots[1] = {1, rhi::BindingType::StorageBuffer, rhi::kStageVertex};
    desc.bindings.slots[2] = {2, rhi::BindingType::StorageBuffer, rhi::kStageVertex};
    desc.color_count = 1;
    desc.color_formats[0] = color;
    desc.depth_format = depth;
    desc.depth_test = depth != rhi::Format::Undefined;
    desc.depth_write = depth != rhi::Format::Undefined;
    desc.depth_compare = compare;
    desc.cull = rhi::CullMode::None;
    desc.debug_name = "opal.prt_lighting.diffuse";
    PipelineEntry entry{color, depth, compare, {}};
    OPAL_TRY(device_.create_graphics_pipeline(desc, &entry.pipeline));
    pipelines_.push_back(std::move(entry));
    *out = pipelines_.back().pipeline.get();
    return OPAL_OK;
}

Result DiffuseLighting::render(const rhi::FrameView& view, const core::Mat4& model, const double rotation[9],
                               float exposure) {
    const rhi::FrameTargets& targets = view.frame.targets;
    rhi::CommandList& commands = *view.frame.commands;
    const rhi::Format depth_format = targets.depth ? targets.depth->desc().format : rhi::Format::Undefined;
    rhi::Pipeline* pipeline = nullptr;
    OPAL_TRY(pipeline_for(targets.color->desc().format, depth_format, view.depth_less, &pipeline));

    double object_light[3 * sh::kMaxCoefficients];
    light_in_object_frame(order_, rotation, world_light_, object_light);
    DiffuseUniforms uniforms;
    compute_uniforms(view.view_projection, model, order_, channels_, bool(albedos_), exposure, object_light, &uniforms);
    commands.update_buffer(*uniforms_, 0, &uniforms, sizeof(uniforms));

    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0].texture = targets.color;
    pass.colors[0].load = rhi::LoadOp::Load;
    pass.depth.texture = targets.depth;
    pass.depth.load = rhi::LoadOp::Load;
    pass.depth.clear_depth = view.far_depth;
    pass.viewport = view.viewport;
    pass.mirror_winding = view.mirror_winding;
    pass.clip_depth = view.clip_depth;

    commands.begin_render_pass(pass);
    commands.set_pipeline(*pipeline);
    commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(DiffuseUniforms));
    commands.bind_storage_buffer(1, *transfer_, 0, 0);
    commands.bind_storage_buffer(2, albedos_ ? *albedos_ : *transfer_, 0, 0);
    commands.bind_vertex_buffer(*positions_, 0);
    commands.bind_index_buffer(*indices_, 0, rhi::IndexType::Uint32);
    commands.draw_indexed(index_count_, 1, 0, 0, 0);
    commands.end_render_pass();
    return commands.status();
}

}  // namespace opal::prt::runtime
