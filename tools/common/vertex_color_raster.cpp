#include "common/vertex_color_raster.h"

#include "common/reference_raster.h"
#include "core/math.h"

namespace opal::tools {

Image rasterize_vertex_colors(const float* positions, const float* rgb, const uint32_t* indices, uint32_t vertex_count,
                              uint32_t triangle_count, const float view_projection[16], bool zero_to_one,
                              uint32_t width, uint32_t height) {
    const core::Mat4 vp = core::mat4_from(view_projection);
    std::vector<RasterVertex> vertices(vertex_count);
    for (uint32_t v = 0; v < vertex_count; ++v) {
        const float p[4] = {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2], 1.0f};
        float clip[4];
        core::mat4_transform_point(vp, p, clip);
        for (int k = 0; k < 4; ++k) vertices[v].clip[k] = clip[k];
        for (int k = 0; k < 3; ++k) vertices[v].attributes[k] = rgb[3 * size_t(v) + k];
        vertices[v].attributes[3] = 1.0;
    }
    RasterState state;
    state.viewport_width = width;
    state.viewport_height = height;
    state.zero_to_one = zero_to_one;
    Image image(width, height);
    std::vector<float> depth(size_t(width) * height, 1.0f);
    const std::vector<uint32_t> list(indices, indices + 3 * size_t(triangle_count));
    rasterize_triangles(vertices, list, state,
                        [](const double* a, float out[4]) {
                            for (int k = 0; k < 4; ++k) out[k] = float(a[k]);
                        },
                        &image, &depth);
    return image;
}

}  // namespace opal::tools
