// The integration test scenes behind opal_test_scene_render (opal.h): a lit mesh and a quad
// depth-tested against the host's depth buffer, drawn through the RHI into the host's targets.
#pragma once

#include "core/context.h"
#include "core/math.h"
#include "diagnostics/scene_geometry.h"
#include "rhi/frame_view.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

namespace opal::diagnostics {

using core::Result;

// The scene desc after validation, with defaults applied.
struct SceneParameters {
    opal_test_scene scene = OPAL_TEST_SCENE_LIT_MESH;
    bool clear = false;
    float clear_color[4] = {0, 0, 0, 0};
    core::Mat4 model;
    float light_direction[3] = {0, 0, 0};  // unit length
    float base_color[4] = {0, 0, 0, 0};
    float ambient = 0;
    float quad_distance = 5;
};

// The values opal_test_scene_desc_defaults writes beyond the header.
void fill_scene_defaults(opal_test_scene_desc* desc);

Result read_scene_parameters(const core::Context& context, const opal_test_scene_desc& desc, SceneParameters* out);

// The uniform block the scene shaders read (scene_uniforms.glsl), std140.
struct SceneUniforms {
    float model_view_projection[16];
    float normal_matrix[16];
    float base_color[4];
    float light_direction_ambient[4];
};

// Fills the uniforms the GPU draws with; the CPU reference uses the same values.
void compute_scene_uniforms(const rhi::FrameView& view, const SceneParameters& parameters, SceneUniforms* out);

class TestScenes {
public:
    TestScenes(core::Context& context, rhi::Device& device);

    Result render(const rhi::FrameView& view, const SceneParameters& parameters);

private:
    struct PipelineEntry {
        opal_test_scene scene;
        rhi::Format color;
        rhi::Format depth;
        rhi::CompareOp compare;
        core::Owned<rhi::Pipeline> pipeline;
    };
    struct MeshBuffers {
        core::Owned<rhi::Buffer> vertices;
        core::Owned<rhi::Buffer> indices;
        uint32_t index_count = 0;
    };

    Result pipeline_for(opal_test_scene scene, rhi::Format color, rhi::Format depth, rhi::CompareOp compare,
                        rhi::Pipeline** out);
    Result prepare();
    Result upload_mesh(const SceneMesh& mesh, MeshBuffers* buffers);

    core::Context& context_;
    rhi::Device& device_;
    core::Vector<PipelineEntry> pipelines_;
    MeshBuffers lit_mesh_;
    MeshBuffers depth_quad_;
    core::Owned<rhi::Buffer> uniforms_;
};

}  // namespace opal::diagnostics
