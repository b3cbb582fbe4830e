#include "common/reference_raster.h"

#include <algorithm>
#include <cmath>

namespace opal::tools {
namespace {

struct ScreenVertex {
    double x, y, z;   // window coordinates, depth in [0, 1]
    double inv_w;
    double attributes_over_w[kRasterAttributes];
};

// Sutherland-Hodgman against the near plane (z >= -w, or z >= 0 for [0,1] depth).
std::vector<RasterVertex> clip_near(const RasterVertex* triangle, bool zero_to_one) {
    auto distance = [&](const RasterVertex& v) { return zero_to_one ? v.clip[2] : v.clip[2] + v.clip[3]; };
    std::vector<RasterVertex> out;
    for (int i = 0; i < 3; ++i) {
        const RasterVertex& a = triangle[i];
        const RasterVertex& b = triangle[(i + 1) % 3];
        const double da = distance(a), db = distance(b);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) {
            const double t = da / (da - db);
            RasterVertex v;
            for (int k = 0; k < 4; ++k) v.clip[k] = a.clip[k] + t * (b.clip[k] - a.clip[k]);
            for (int k = 0; k < kRasterAttributes; ++k)
                v.attributes[k] = a.attributes[k] + t * (b.attributes[k] - a.attributes[k]);
            out.push_back(v);
        }
    }
    return out;
}

ScreenVertex to_screen(const RasterVertex& v, const RasterState& state) {
    ScreenVertex s;
    const double inv_w = 1.0 / v.clip[3];
    const double nx = v.clip[0] * inv_w, ny = v.clip[1] * inv_w, nz = v.clip[2] * inv_w;
    auto snap = [](double value) { return std::round(value * 256.0) / 256.0; };
    s.x = snap(state.viewport_x + (nx + 1.0) * 0.5 * state.viewport_width);
    s.y = snap(state.viewport_y + (ny + 1.0) * 0.5 * state.viewport_height);
    s.z = state.zero_to_one ? nz : (nz + 1.0) * 0.5;
    s.inv_w = inv_w;
    for (int k = 0; k < kRasterAttributes; ++k) s.attributes_over_w[k] = v.attributes[k] * inv_w;
    return s;
}

double edge(const ScreenVertex& a, const ScreenVertex& b, double px, double py) {
    return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

// Top-left rule in a y-up window with counter-clockwise triangles: a pixel centre exactly on
// an edge belongs to the triangle when the edge is a "top" edge (horizontal, interior below it)
// or a "left" edge (going down). Mirrors the convention GL and Vulkan both use.
bool owns_edge(const ScreenVertex& a, const ScreenVertex& b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    return (dy == 0 && dx < 0) || dy < 0;
}

void draw_triangle(ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, const RasterState& state,
                   const FragmentShader& shader, Image* color, std::vector<float>* depth) {
    double area = edge(v0, v1, v2.x, v2.y);
    if (area == 0) return;
    if (area < 0) {  // make counter-clockwise so the fill rule has one orientation
        std::swap(v1, v2);
        area = -area;
    }
    const double x_min = std::max(state.viewport_x, std::floor(std::min({v0.x, v1.x, v2.x})));
    const double x_max = std::min(state.viewport_x + state.viewport_width - 1, std::ceil(std::max({v0.x, v1.x, v2.x})));
    const double y_min = std::max(state.viewport_y, std::floor(std::min({v0.y, v1.y, v2.y})));
    const double y_max = std::min(state.viewport_y + state.viewport_height - 1, std::ceil(std::max({v0.y, v1.y, v2.y})));
    const bool own12 = owns_edge(v1, v2), own20 = owns_edge(v2, v0), own01 = owns_edge(v0, v1);
    for (double py = y_min; py <= y_max; ++py) {
        for (double px = x_min; px <= x_max; ++px) {
            const double cx = px + 0.5, cy = py + 0.5;
            const double w0 = edge(v1, v2, cx, cy), w1 = edge(v2, v0, cx, cy), w2 = edge(v0, v1, cx, cy);
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            if ((w0 == 0 && !own12) || (w1 == 0 && !own20) || (w2 == 0 && !own01)) continue;
            const double b0 = w0 / area, b1 = w1 / area, b2 = w2 / area;
            const double z = b0 * v0.z + b1 * v1.z + b2 * v2.z;
            if (z < 0.0 || z > 1.0) continue;  // depth clipping
            const size_t index = size_t(py) * color->width + size_t(px);
            const float stored = (*depth)[index];
            const float zf = float(z);
            if (state.depth_test) {
                const bool pass = state.compare == DepthCompare::Always ||
                                  (state.compare == DepthCompare::Less ? zf < stored : zf > stored);
                if (!pass) continue;
            }
            const double inv_w = b0 * v0.inv_w + b1 * v1.inv_w + b2 * v2.inv_w;
            double attributes[kRasterAttributes];
            for (int k = 0; k < kRasterAttributes; ++k)
                attributes[k] = (b0 * v0.attributes_over_w[k] + b1 * v1.attributes_over_w[k] +
                                 b2 * v2.attributes_over_w[k]) / inv_w;
            float rgba[4];
            shader(attributes, rgba);
            float* out = color->at(uint32_t(px), uint32_t(py));
            for (int c = 0; c < 4; ++c) out[c] = rgba[c];
            if (state.depth_write) (*depth)[index] = zf;
        }
    }
}

}  // namespace

void rasterize_triangles(const std::vector<RasterVertex>& vertices, const std::vector<uint32_t>& indices,
                         const RasterState& state, const FragmentShader& shader, Image* color,
                         std::vector<float>* depth) {
    for (size_t i = 0; i + 2 < indices.size(); i += 3) {
        const RasterVertex triangle[3] = {vertices[indices[i]], vertices[indices[i + 1]], vertices[indices[i + 2]]};
        const std::vector<RasterVertex> polygon = clip_near(triangle, state.zero_to_one);
        if (polygon.size() < 3) continue;
        const ScreenVertex first = to_screen(polygon[0], state);
        for (size_t k = 1; k + 1 < polygon.size(); ++k)
            draw_triangle(first, to_screen(polygon[k], state), to_screen(polygon[k + 1], state), state, shader, color,
                          depth);
    }
}

}  // namespace opal::tools
