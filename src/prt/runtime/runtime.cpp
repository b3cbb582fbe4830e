#include "prt/runtime/runtime.h"

#include <opal/opal_prt.h>

#include <algorithm>
#include <cmath>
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
                      bool has_albedo, float exposure, const double* object_light, LightingUniforms* out) {
    *out = LightingUniforms{};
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

Lighting::Lighting(core::Context& context, rhi::Device& device)
    : context_(context),
      device_(device),
      pipelines_(&context.allocator()),
      means_(&context.allocator()),
      bases_(&context.allocator()),
      products_cpu_(&context.allocator()), zero_weights_(&context.allocator()) {}

Result Lighting::upload_geometry(const LightingMesh& mesh) {
    if (const HostGeometry* host = mesh.host) {
        rhi::HostBufferDesc wrap;
        wrap.handle = host->position_buffer;
        wrap.size = host->position_buffer_size;
        wrap.usage = rhi::kBufferVertex;
        wrap.debug_name = "host position buffer";
        OPAL_TRY(device_.import_buffer(wrap, &vertices_));
        wrap.handle = host->index_buffer;
        wrap.size = host->index_buffer_size;
        wrap.usage = rhi::kBufferIndex;
        wrap.debug_name = "host index buffer";
        OPAL_TRY(device_.import_buffer(wrap, &indices_));
        // GL knows the sizes now even where the host left them 0: the ranges must fit.
        const uint64_t index_bytes = host->index_type == rhi::IndexType::Uint16 ? 2 : 4;
        const uint64_t vertex_end = host->position_offset + uint64_t(mesh.vertex_count - 1) * host->position_stride + 12;
        if (vertex_end > vertices_->desc().size && vertices_->desc().size != 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS,
                              "host geometry: %u vertices at offset %llu, stride %u end at byte %llu, past the "
                              "%llu-byte position buffer", mesh.vertex_count, (unsigned long long)host->position_offset,
                              host->position_stride, (unsigned long long)vertex_end,
                              (unsigned long long)vertices_->desc().size);
        const uint64_t index_end = host->index_offset + uint64_t(host->index_count) * index_bytes;
        if (index_end > indices_->desc().size && indices_->desc().size != 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS,
                              "host geometry: %u indices at offset %llu end at byte %llu, past the %llu-byte index "
                              "buffer", host->index_count, (unsigned long long)host->index_offset,
                              (unsigned long long)index_end, (unsigned long long)indices_->desc().size);
        // GL can read the host's indices back: one look at creation turns an index beyond the
        // transfer (which would make the vertex fetch read past the host's positions) into an
        // error. A VkBuffer need not allow transfers, so Vulkan trusts the host here.
        if (device_.kind() == rhi::BackendKind::GL) {
            core::Vector<unsigned char> bytes(&context_.allocator());
            bytes.resize(size_t(host->index_count) * index_bytes);
            OPAL_TRY(device_.read_buffer(*indices_, host->index_offset, bytes.data(), bytes.size()));
            for (uint32_t i = 0; i < host->index_count; ++i) {
                uint32_t index;
                if (index_bytes == 2) {
                    uint16_t narrow;
                    std::memcpy(&narrow, bytes.data() + 2 * size_t(i), 2);
                    index = narrow;
                } else {
                    std::memcpy(&index, bytes.data() + 4 * size_t(i), 4);
                }
                if (index >= mesh.vertex_count)
                    return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_TRIANGLE_INDEX,
                                      "host geometry: index %u (triangle %u, corner %u) in the host's index buffer is "
                                      "%u; it must be < vertex_count %u", i, i / 3, i % 3, index, mesh.vertex_count);
            }
        }
        vertex_offset_ = host->position_offset;
        vertex_stride_ = host->position_stride;
        index_offset_ = host->index_offset;
        index_type_ = host->index_type;
        index_count_ = host->index_count;
        return OPAL_OK;
    }
    rhi::BufferDesc desc;
    desc.usage = rhi::kBufferVertex | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.positions";
    desc.size = uint64_t(mesh.vertex_count) * 3 * sizeof(float);
    OPAL_TRY(device_.create_buffer(desc, mesh.positions, &vertices_));
    index_count_ = mesh.triangle_count * 3;
    desc.size = uint64_t(index_count_) * sizeof(uint32_t);
    desc.usage = rhi::kBufferIndex | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.indices";
    return device_.create_buffer(desc, mesh.indices, &indices_);
}

Result Lighting::upload(const LightingMesh& mesh) {
    order_ = mesh.order;
    channels_ = mesh.transfer ? mesh.channels : 0;
    glossy_ = mesh.glossy != nullptr;
    vertex_count_ = mesh.vertex_count;
    OPAL_TRY(upload_geometry(mesh));
    rhi::BufferDesc desc;
    desc.usage = rhi::kBufferStorage | rhi::kBufferTransferDestination;
    if (glossy_) {
        core::Vector<float> normals(&context_.allocator());
        normals.resize(size_t(mesh.vertex_count) * 3);
        for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
            const float* n = mesh.normals + 3 * size_t(v);
            const double length = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
            for (int k = 0; k < 3; ++k) normals[3 * size_t(v) + k] = float(n[k] / length);
        }
        desc.size = normals.size() * sizeof(float);
        desc.debug_name = "opal.prt_lighting.normals";
        OPAL_TRY(device_.create_buffer(desc, normals.data(), &normals_));
    }
    if (mesh.transfer) {
        const uint64_t vectors = uint64_t(mesh.vertex_count) * mesh.channels;
        core::Vector<float> padded(&context_.allocator());
        padded.resize(vectors * padded_count(mesh.order));
        pad_transfer(mesh.transfer, vectors, mesh.order, padded.data());
        desc.size = padded.size() * sizeof(float);
        desc.debug_name = "opal.prt_lighting.transfer";
        OPAL_TRY(device_.create_buffer(desc, padded.data(), &transfer_));
    }
    if (mesh.albedos) {
        desc.size = uint64_t(mesh.vertex_count) * 3 * sizeof(float);
        desc.debug_name = "opal.prt_lighting.albedos";
        OPAL_TRY(device_.create_buffer(desc, mesh.albedos, &albedos_));
    }
    if (glossy_) {
        const opal_prt_cpca_view& view = *mesh.glossy;
        glossy_order_ = mesh.glossy_order;
        glossy_channels_ = mesh.glossy_channels;
        cluster_count_ = view.cluster_count;
        pca_count_ = view.pca_count;
        dimension_ = view.dimension;
        std::memcpy(specular_color_, mesh.specular_color, sizeof(specular_color_));
        std::memcpy(band_factors_, mesh.band_factors, sizeof(band_factors_));
        means_.assign(view.means, view.means + size_t(view.cluster_count) * view.dimension);
        if (view.pca_count > 0)
            bases_.assign(view.bases, view.bases + size_t(view.cluster_count) * view.pca_count * view.dimension);
        desc.size = uint64_t(mesh.vertex_count) * sizeof(uint32_t);
        desc.debug_name = "opal.prt_lighting.cluster_ids";
        OPAL_TRY(device_.create_buffer(desc, view.cluster_ids, &cluster_ids_));
        // A buffer is never empty: without PCA vectors one unused float stands in for the weights.
        const float unused = 0.0f;
        desc.size = view.pca_count > 0 ? uint64_t(mesh.vertex_count) * view.pca_count * sizeof(float) : sizeof(float);
        desc.debug_name = "opal.prt_lighting.weights";
        OPAL_TRY(device_.create_buffer(desc, view.pca_count > 0 ? view.weights : &unused, &weights_));
        products_cpu_.resize(size_t(cluster_count_) * (pca_count_ + 1) * 3 * glossy_order_ * glossy_order_);
        zero_weights_.assign(std::max<uint32_t>(pca_count_, 1), 0.0f);
        desc.size = products_cpu_.size() * sizeof(float);
        desc.debug_name = "opal.prt_lighting.cluster_products";
        OPAL_TRY(device_.create_buffer(desc, nullptr, &products_));
    }
    desc.size = sizeof(LightingUniforms);
    desc.usage = rhi::kBufferUniform | rhi::kBufferTransferDestination;
    desc.debug_name = "opal.prt_lighting.uniforms";
    OPAL_TRY(device_.create_buffer(desc, nullptr, &uniforms_));
    return OPAL_OK;
}

void Lighting::set_world_light(int order, const double* light) {
    resize_light(order, light, order_, world_light_);
    has_light_ = true;
}

Result Lighting::pipeline_for(rhi::Format color, rhi::Format depth, rhi::CompareOp compare, rhi::Pipeline** out) {
    for (PipelineEntry& entry : pipelines_)
        if (entry.color == color && entry.depth == depth && entry.compare == compare) {
            *out = entry.pipeline.get();
            return OPAL_OK;
        }
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = glossy_ ? "prt/runtime/shaders/prt_glossy.vert" : "prt/runtime/shaders/prt_diffuse.vert";
    desc.fragment_shader = "prt/runtime/shaders/prt_lighting.frag";
    desc.vertex_layout.stride = vertex_stride_;
    desc.vertex_layout.attribute_count = 1;
    desc.vertex_layout.attributes[0] = {0, rhi::VertexFormat::Float3, 0};
    desc.bindings.slot_count = glossy_ ? 7 : 3;
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex};
    for (uint32_t b = 1; b < desc.bindings.slot_count; ++b)
        desc.bindings.slots[b] = {b, rhi::BindingType::StorageBuffer, rhi::kStageVertex};
    desc.color_count = 1;
    desc.color_formats[0] = color;
    desc.depth_format = depth;
    desc.depth_test = depth != rhi::Format::Undefined;
    desc.depth_write = depth != rhi::Format::Undefined;
    desc.depth_compare = compare;
    desc.cull = rhi::CullMode::None;
    desc.debug_name = glossy_ ? "opal.prt_lighting.glossy" : "opal.prt_lighting.diffuse";
    PipelineEntry entry{color, depth, compare, {}};
    OPAL_TRY(device_.create_graphics_pipeline(desc, &entry.pipeline));
    pipelines_.push_back(std::move(entry));
    *out = pipelines_.back().pipeline.get();
    return OPAL_OK;
}

Result Lighting::record_cluster_products(rhi::CommandList& commands, const double* object_light) {
    // The per-cluster products M_C^k l on the CPU (opal_prt_cpca_cluster_products; a one-sample
    // view, since the products do not depend on the samples), then uploaded in command order.
    const int n = sh::coefficient_count(order_);
    float light[3 * sh::kMaxCoefficients];
    for (int k = 0; k < 3 * n; ++k) light[k] = float(object_light[k]);
    const uint32_t id = 0;
    opal_prt_cpca_view view = {};
    view.dimension = dimension_;
    view.cluster_count = cluster_count_;
    view.pca_count = pca_count_;
    view.sample_count = 1;
    view.means = means_.data();
    view.bases = pca_count_ > 0 ? bases_.data() : nullptr;
    view.cluster_ids = &id;
    view.weights = pca_count_ > 0 ? zero_weights_.data() : nullptr;
    const uint32_t rows = uint32_t(glossy_order_ * glossy_order_);
    OPAL_TRY(opal_prt_cpca_cluster_products(&view, uint32_t(glossy_channels_), rows, uint32_t(n), 3, light,
                                            products_cpu_.data(), products_cpu_.size()));
    // k_s[ch] g_{l(j)} scale row j of colour ch (the lobe and the specular colour).
    float scale[3][sh::kMaxCoefficients];
    for (int ch = 0; ch < 3; ++ch)
        for (uint32_t j = 0; j < rows; ++j) scale[ch][j] = specular_color_[ch] * band_factors_[int(std::sqrt(double(j)))];
    for (size_t e = 0; e < products_cpu_.size(); ++e) {
        const size_t j = e % rows, ch = (e / rows) % 3;
        products_cpu_[e] *= scale[ch][j];
    }
    const size_t bytes = products_cpu_.size() * sizeof(float);
    constexpr size_t kChunk = 65536;
    for (size_t offset = 0; offset < bytes; offset += kChunk)
        commands.update_buffer(*products_, offset, reinterpret_cast<const char*>(products_cpu_.data()) + offset,
                               uint32_t(std::min(kChunk, bytes - offset)));
    return OPAL_OK;
}

Result Lighting::render(const rhi::FrameView& view, const core::Mat4& model, const double rotation[9], float exposure) {
    const rhi::FrameTargets& targets = view.frame.targets;
    rhi::CommandList& commands = *view.frame.commands;
    const rhi::Format depth_format = targets.depth ? targets.depth->desc().format : rhi::Format::Undefined;
    rhi::Pipeline* pipeline = nullptr;
    OPAL_TRY(pipeline_for(targets.color->desc().format, depth_format, view.depth_less, &pipeline));

    double object_light[3 * sh::kMaxCoefficients];
    light_in_object_frame(order_, rotation, world_light_, object_light);
    LightingUniforms uniforms;
    compute_uniforms(view.view_projection, model, order_, channels_, bool(albedos_), exposure, object_light, &uniforms);
    uniforms.counts[0] = vertex_count_ - 1;
    if (glossy_) {
        OPAL_TRY(record_cluster_products(commands, object_light));
        std::memcpy(uniforms.model, model.m, sizeof(uniforms.model));
        core::Mat4 inverse, normal = core::mat4_identity();
        if (core::mat4_invert(model, &inverse))
            for (int c = 0; c < 3; ++c)
                for (int r = 0; r < 3; ++r) normal.m[c * 4 + r] = inverse.m[r * 4 + c];
        std::memcpy(uniforms.normal_matrix, normal.m, sizeof(uniforms.normal_matrix));
        core::Mat4 to_object = core::mat4_identity();
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) to_object.m[c * 4 + r] = float(rotation[r * 3 + c]);
        std::memcpy(uniforms.world_to_object, to_object.m, sizeof(uniforms.world_to_object));
        core::Mat4 view_inverse;
        if (core::mat4_invert(view.view, &view_inverse))
            for (int k = 0; k < 3; ++k) uniforms.eye_world[k] = view_inverse.m[12 + k];
        uniforms.eye_world[3] = 1.0f;
        uniforms.glossy[0] = float(glossy_order_);
        uniforms.glossy[1] = float(pca_count_);
        for (int l = 0; l < glossy_order_; ++l)
            for (int m = -l; m <= l; ++m) uniforms.normalisation[sh::index(l, m)] = float(sh::normalisation(l, std::abs(m)));
    }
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

    // Unused bindings get a buffer that exists (the shaders never read them).
    rhi::Buffer& any = *uniforms_;
    rhi::Buffer& fallback_storage = transfer_ ? *transfer_ : glossy_ ? *products_ : any;
    commands.begin_render_pass(pass);
    commands.set_pipeline(*pipeline);
    commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(LightingUniforms));
    commands.bind_storage_buffer(1, transfer_ ? *transfer_ : fallback_storage, 0, 0);
    commands.bind_storage_buffer(2, albedos_ ? *albedos_ : fallback_storage, 0, 0);
    if (glossy_) {
        commands.bind_storage_buffer(3, *products_, 0, 0);
        commands.bind_storage_buffer(4, *cluster_ids_, 0, 0);
        commands.bind_storage_buffer(5, *weights_, 0, 0);
        commands.bind_storage_buffer(6, *normals_, 0, 0);
    }
    commands.bind_vertex_buffer(*vertices_, vertex_offset_);
    commands.bind_index_buffer(*indices_, index_offset_, index_type_);
    commands.draw_indexed(index_count_, 1, 0, 0, 0);
    commands.end_render_pass();
    return commands.status();
}

}  // namespace opal::prt::runtime
