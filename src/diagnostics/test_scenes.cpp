#include "diagnostics/test_scenes.h"

#include "core/structs.h"

#include <cmath>
#include <cstring>

namespace opal::diagnostics {
namespace {

constexpr float kDefaultLight[3] = {0.3f, 0.8f, 0.5f};
constexpr float kDefaultBaseColor[4] = {0.8f, 0.8f, 0.8f, 1.0f};
constexpr float kDefaultQuadDistance = 5.0f;

bool all_zero(const float* values, int count) {
    for (int i = 0; i < count; ++i)
        if (values[i] != 0.0f) return false;
    return true;
}

}  // namespace

void fill_scene_defaults(opal_test_scene_desc* desc) {
    desc->scene = OPAL_TEST_SCENE_LIT_MESH;
    const core::Mat4 identity = core::mat4_identity();
    std::memcpy(desc->model, identity.m, sizeof(desc->model));
    std::memcpy(desc->light_direction, kDefaultLight, sizeof(desc->light_direction));
    std::memcpy(desc->base_color, kDefaultBaseColor, sizeof(desc->base_color));
    desc->quad_distance = kDefaultQuadDistance;
}

Result read_scene_parameters(const core::Context& context, const opal_test_scene_desc& desc, SceneParameters* out) {
    const core::Context* ctx = &context;
    OPAL_TRY(core::check_enum(ctx, desc.scene, 2, "scene->scene"));
    OPAL_TRY(core::check_bool(ctx, desc.clear, "scene->clear"));
    OPAL_TRY(core::check_finite(ctx, desc.clear_color, 4, "scene->clear_color"));
    OPAL_TRY(core::check_finite(ctx, desc.model, 16, "scene->model"));
    OPAL_TRY(core::check_finite(ctx, desc.light_direction, 3, "scene->light_direction"));
    OPAL_TRY(core::check_finite(ctx, desc.base_color, 4, "scene->base_color"));
    OPAL_TRY(core::check_finite(ctx, &desc.ambient, 1, "scene->ambient"));
    OPAL_TRY(core::check_finite(ctx, &desc.quad_distance, 1, "scene->quad_distance"));
    if (desc.reserved != 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "scene->reserved must be 0");
    if (desc.ambient < 0.0f)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NEGATIVE_VALUE,
                          "scene->ambient is %g; it must be >= 0", double(desc.ambient));
    if (desc.quad_distance < 0.0f)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NEGATIVE_VALUE,
                          "scene->quad_distance is %g; it must be > 0 (or 0 for the default)",
                          double(desc.quad_distance));

    out->scene = static_cast<opal_test_scene>(desc.scene);
    out->clear = desc.clear != 0;
    std::memcpy(out->clear_color, desc.clear_color, sizeof(out->clear_color));
    out->model = core::mat4_from(desc.model);
    const float* light = all_zero(desc.light_direction, 3) ? kDefaultLight : desc.light_direction;
    const double length = std::sqrt(double(light[0]) * light[0] + double(light[1]) * light[1] + double(light[2]) * light[2]);
    for (int i = 0; i < 3; ++i) out->light_direction[i] = float(light[i] / length);
    std::memcpy(out->base_color, all_zero(desc.base_color, 4) ? kDefaultBaseColor : desc.base_color,
                sizeof(out->base_color));
    out->ambient = desc.ambient;
    out->quad_distance = desc.quad_distance == 0.0f ? kDefaultQuadDistance : desc.quad_distance;
    return OPAL_OK;
}

void compute_scene_uniforms(const rhi::FrameView& view, const SceneParameters& parameters, SceneUniforms* out) {
    if (parameters.scene == OPAL_TEST_SCENE_HOST_DEPTH_TEST) {
        // The quad lives in view space at distance 1, scaled out to its distance, and shows its
        // base colour unlit.
        const float d = parameters.quad_distance;
        const core::Mat4 mvp = core::mat4_multiply(view.projection, core::mat4_scale(d, d, d));
        std::memcpy(out->model_view_projection, mvp.m, sizeof(out->model_view_projection));
        const core::Mat4 identity = core::mat4_identity();
        std::memcpy(out->normal_matrix, identity.m, sizeof(out->normal_matrix));
        const float facing[4] = {0, 0, 1, 0};
        std::memcpy(out->light_direction_ambient, facing, sizeof(facing));
    } else {
        const core::Mat4 mvp = core::mat4_multiply(view.view_projection, parameters.model);
        std::memcpy(out->model_view_projection, mvp.m, sizeof(out->model_view_projection));
        // Normals transform with the inverse transpose of the model matrix.
        core::Mat4 inverse, normal = core::mat4_identity();
        if (core::mat4_invert(parameters.model, &inverse))
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) normal.m[c * 4 + r] = inverse.m[r * 4 + c];
        std::memcpy(out->normal_matrix, normal.m, sizeof(out->normal_matrix));
        for (int i = 0; i < 3; ++i) out->light_direction_ambient[i] = parameters.light_direction[i];
        out->light_direction_ambient[3] = parameters.ambient;
    }
    std::memcpy(out->base_color, parameters.base_color, sizeof(out->base_color));
}

TestScenes::TestScenes(core::Context& context, rhi::Device& device)
    : context_(context), device_(device), pipelines_(&context.allocator()) {}

Result TestScenes::pipeline_for(opal_test_scene scene, rhi::Format color, rhi::Format depth, rhi::CompareOp compare,
                                rhi::Pipeline** out) {
    for (PipelineEntry& entry : pipelines_)
        if (entry.scene == scene && entry.color == color && entry.depth == depth && entry.compare == compare) {
            *out = entry.pipeline.get();
            return OPAL_OK;
        }
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/lit_mesh.vert";
    desc.fragment_shader = "diagnostics/shaders/lit_mesh.frag";
    desc.vertex_layout.stride = sizeof(SceneVertex);
    desc.vertex_layout.attribute_count = 2;
    desc.vertex_layout.attributes[0] = {0, rhi::VertexFormat::Float3, 0};
    desc.vertex_layout.attributes[1] = {1, rhi::VertexFormat::Float3, offsetof(SceneVertex, normal)};
    desc.bindings.slot_count = 1;
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex | rhi::kStageFragment};
    desc.color_count = 1;
    desc.color_formats[0] = color;
    desc.depth_format = depth;
    desc.depth_test = true;
    desc.depth_write = scene == OPAL_TEST_SCENE_LIT_MESH;
    desc.depth_compare = compare;
    desc.cull = rhi::CullMode::None;
    desc.debug_name = scene == OPAL_TEST_SCENE_LIT_MESH ? "opal.test_scene.lit_mesh" : "opal.test_scene.depth_quad";
    PipelineEntry entry{scene, color, depth, compare, {}};
    OPAL_TRY(device_.create_graphics_pipeline(desc, &entry.pipeline));
    pipelines_.push_back(std::move(entry));
    *out = pipelines_.back().pipeline.get();
    return OPAL_OK;
}

Result TestScenes::upload_mesh(const SceneMesh& mesh, MeshBuffers* buffers) {
    rhi::BufferDesc vertex_desc;
    vertex_desc.size = mesh.vertices.size() * sizeof(SceneVertex);
    vertex_desc.usage = rhi::kBufferVertex | rhi::kBufferTransferDestination;
    vertex_desc.debug_name = "opal.test_scene.vertices";
    OPAL_TRY(device_.create_buffer(vertex_desc, mesh.vertices.data(), &buffers->vertices));
    rhi::BufferDesc index_desc;
    index_desc.size = mesh.indices.size() * sizeof(uint32_t);
    index_desc.usage = rhi::kBufferIndex | rhi::kBufferTransferDestination;
    index_desc.debug_name = "opal.test_scene.indices";
    OPAL_TRY(device_.create_buffer(index_desc, mesh.indices.data(), &buffers->indices));
    buffers->index_count = static_cast<uint32_t>(mesh.indices.size());
    return OPAL_OK;
}

Result TestScenes::prepare() {
    // Everything that needs an upload is made on the first call, so every later call only
    // records into the host's frame (the blocking call is the one opal.h documents).
    if (!lit_mesh_.vertices) {
        SceneMesh mesh(context_.allocator());
        make_lit_mesh(&mesh);
        OPAL_TRY(upload_mesh(mesh, &lit_mesh_));
    }
    if (!depth_quad_.vertices) {
        SceneMesh mesh(context_.allocator());
        make_depth_quad(&mesh);
        OPAL_TRY(upload_mesh(mesh, &depth_quad_));
    }
    if (!uniforms_) {
        rhi::BufferDesc desc;
        desc.size = sizeof(SceneUniforms);
        desc.usage = rhi::kBufferUniform | rhi::kBufferTransferDestination;
        desc.debug_name = "opal.test_scene.uniforms";
        OPAL_TRY(device_.create_buffer(desc, nullptr, &uniforms_));
    }
    return OPAL_OK;
}

Result TestScenes::render(const rhi::FrameView& view, const SceneParameters& parameters) {
    const rhi::FrameTargets& targets = view.frame.targets;
    rhi::CommandList& commands = *view.frame.commands;
    rhi::Pipeline* pipeline = nullptr;
    OPAL_TRY(pipeline_for(parameters.scene, targets.color->desc().format, targets.depth->desc().format,
                          view.depth_less, &pipeline));
    OPAL_TRY(prepare());
    const MeshBuffers* mesh = parameters.scene == OPAL_TEST_SCENE_LIT_MESH ? &lit_mesh_ : &depth_quad_;
    SceneUniforms uniforms;
    compute_scene_uniforms(view, parameters, &uniforms);
    commands.update_buffer(*uniforms_, 0, &uniforms, sizeof(uniforms));

    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0].texture = targets.color;
    pass.colors[0].load = parameters.clear ? rhi::LoadOp::Clear : rhi::LoadOp::Load;
    std::memcpy(pass.colors[0].clear_color, parameters.clear_color, sizeof(pass.colors[0].clear_color));
    pass.depth.texture = targets.depth;
    pass.depth.load = parameters.clear ? rhi::LoadOp::Clear : rhi::LoadOp::Load;
    pass.depth.clear_depth = view.far_depth;
    pass.depth.read_only = parameters.scene == OPAL_TEST_SCENE_HOST_DEPTH_TEST && !parameters.clear;
    pass.viewport = view.viewport;
    pass.mirror_winding = view.mirror_winding;
    pass.clip_depth = view.clip_depth;

    commands.begin_render_pass(pass);
    commands.set_pipeline(*pipeline);
    commands.bind_uniform_buffer(0, *uniforms_, 0, sizeof(SceneUniforms));
    commands.bind_vertex_buffer(*mesh->vertices, 0);
    commands.bind_index_buffer(*mesh->indices, 0, rhi::IndexType::Uint32);
    commands.draw_indexed(mesh->index_count, 1, 0, 0, 0);
    commands.end_render_pass();
    return commands.status();
}

}  // namespace opal::diagnostics
