#include "scene_reference.h"

#include "common/reference_raster.h"
#include "diagnostics/scene_geometry.h"

#include <cmath>
#include <cstring>

namespace opal::cts {

Camera make_camera(opal_backend_type backend, DepthConvention convention, uint32_t width, uint32_t height,
                   bool mirrored) {
    Camera camera;
    const float eye[3] = {2.2f, 2.0f, 3.4f}, target[3] = {0.0f, 0.35f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    camera.view = core::mat4_look_at(eye, target, up);
    camera.reversed_z = convention != DepthConvention::Standard;
    camera.infinite_far = convention == DepthConvention::ReversedInfinite;
    camera.zero_to_one = camera.reversed_z || backend == OPAL_BACKEND_TYPE_VULKAN;
    camera.projection = core::mat4_perspective(0.8f, float(width) / float(height), camera.near_plane, camera.far_plane,
                                               camera.zero_to_one, camera.reversed_z, camera.infinite_far);
    if (mirrored) camera.projection.m[5] = -camera.projection.m[5];
    return camera;
}

opal_frame_desc make_frame_desc(const Camera& camera, const void* targets) {
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    std::memcpy(frame.view, camera.view.m, sizeof(frame.view));
    std::memcpy(frame.projection, camera.projection.m, sizeof(frame.projection));
    frame.near_plane = camera.near_plane;
    frame.far_plane = camera.far_plane;
    frame.clip_depth = camera.zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    frame.reversed_z = camera.reversed_z ? 1u : 0u;
    frame.infinite_far = camera.infinite_far ? 1u : 0u;
    return frame;
}

double window_depth_at(const Camera& camera, double distance) {
    const float point[4] = {0.0f, 0.0f, float(-distance), 1.0f};
    float clip[4];
    core::mat4_transform_point(camera.projection, point, clip);
    const double ndc = double(clip[2]) / double(clip[3]);
    return camera.zero_to_one ? ndc : (ndc + 1.0) * 0.5;
}

void reference_lit_mesh(const Camera& camera, uint32_t width, uint32_t height, const float clear_color[4],
                        const float base_color[4], const float light_direction[3], float ambient, tools::Image* color,
                        std::vector<float>* depth) {
    diagnostics::SceneMesh mesh(core::default_allocator());
    diagnostics::make_lit_mesh(&mesh);
    const core::Mat4 view_projection = core::mat4_multiply(camera.projection, camera.view);
    std::vector<tools::RasterVertex> vertices(mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const diagnostics::SceneVertex& v = mesh.vertices[i];
        const float position[4] = {v.position[0], v.position[1], v.position[2], 1.0f};
        float clip[4];
        core::mat4_transform_point(view_projection, position, clip);
        for (int k = 0; k < 4; ++k) vertices[i].clip[k] = clip[k];
        for (int k = 0; k < 3; ++k) vertices[i].attributes[k] = v.normal[k];
        vertices[i].attributes[3] = 0;
    }
    std::vector<uint32_t> indices(mesh.indices.begin(), mesh.indices.end());

    double light[3] = {light_direction[0], light_direction[1], light_direction[2]};
    const double length = std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    for (double& l : light) l /= length;

    *color = tools::Image(width, height);
    for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < 4; ++c) color->rgba[i * 4 + c] = clear_color[c];
    depth->assign(size_t(width) * height, camera.reversed_z ? 0.0f : 1.0f);

    tools::RasterState state;
    state.viewport_width = width;
    state.viewport_height = height;
    state.zero_to_one = camera.zero_to_one;
    state.compare = camera.reversed_z ? tools::DepthCompare::Greater : tools::DepthCompare::Less;
    tools::rasterize_triangles(vertices, indices, state,
                               [&](const double* attributes, float rgba[4]) {
                                   double n[3] = {attributes[0], attributes[1], attributes[2]};
                                   const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                                   const double lambert =
                                       std::max(0.0, (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl);
                                   for (int c = 0; c < 3; ++c) rgba[c] = float(base_color[c] * (lambert + ambient));
                                   rgba[3] = base_color[3];
                               },
                               color, depth);
}

}  // namespace opal::cts
