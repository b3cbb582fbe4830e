#include "common/prt_reference.h"

#include "common/analytic_sky.h"
#include "common/path_tracer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

namespace opal::tools {
namespace {

uint32_t threads() { return std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace

PrtScene prt_convex_scene() {
    PrtScene scene{icosphere(4), {}};
    for (uint32_t v = 0; v < scene.mesh.vertex_count(); ++v) {
        const float* n = &scene.mesh.normals[3 * size_t(v)];
        scene.albedos.insert(scene.albedos.end(), {0.8f, 0.55f + 0.25f * n[0], 0.4f + 0.3f * n[1] * n[1]});
    }
    return scene;
}

PrtScene prt_sphere_over_plane_scene() {
    const float center[3] = {0.0f, 1.02f, 0.0f};
    PrtScene scene{icosphere(4, 1.0f, center), {}};
    const uint32_t sphere_vertices = scene.mesh.vertex_count();
    scene.mesh.append(ground_plane(2.5f, 48, 0.0f));
    for (uint32_t v = 0; v < scene.mesh.vertex_count(); ++v) {
        if (v >= sphere_vertices)
            scene.albedos.insert(scene.albedos.end(), {0.7f, 0.7f, 0.7f});
        else
            scene.albedos.insert(scene.albedos.end(), {0.85f, 0.35f, 0.25f});
    }
    return scene;
}

std::vector<float> prt_bake_rgb(const PrtScene& scene, opal_prt_bake_mode mode, uint32_t bounces, uint32_t rays,
                                uint32_t order, std::string* error) {
    opal_prt_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    d.header.size = sizeof(d);
    d.positions = scene.mesh.positions.data();
    d.normals = scene.mesh.normals.data();
    d.albedos = scene.albedos.data();
    d.indices = scene.mesh.indices.data();
    d.vertex_count = scene.mesh.vertex_count();
    d.triangle_count = scene.mesh.triangle_count();
    d.order = order;
    d.mode = mode;
    d.rays_per_vertex = rays;
    d.bounces = bounces;
    d.seed = 5;
    d.thread_count = threads();
    d.channels = 3;
    std::vector<float> transfer(size_t(d.vertex_count) * 3 * order * order);
    if (opal_prt_bake_diffuse(&d, transfer.data(), transfer.size()) != OPAL_OK) {
        *error = std::string("opal_prt_bake_diffuse: ") + opal_get_last_error_message();
        transfer.clear();
    }
    return transfer;
}

Image prt_path_traced(const PrtScene& scene, uint32_t bounces, uint32_t samples_per_pixel, const std::vector<float>& light,
                      uint32_t order, const float view[16], const float projection[16], uint32_t size,
                      std::string* error) {
    PathTraceScene pt;
    pt.positions = scene.mesh.positions.data();
    pt.normals = scene.mesh.normals.data();
    pt.albedos = scene.albedos.data();
    pt.indices = scene.mesh.indices.data();
    pt.vertex_count = scene.mesh.vertex_count();
    pt.triangle_count = scene.mesh.triangle_count();
    pt.bounces = bounces;
    const float* l = light.data();
    pt.environment = [l, order](const double d[3], double rgb[3]) { evaluate_sh_rgb(order, l, d, rgb); };
    PathTraceSettings settings;
    settings.width = settings.height = size;
    std::memcpy(settings.view, view, sizeof(settings.view));
    std::memcpy(settings.projection, projection, sizeof(settings.projection));
    settings.samples_per_pixel = samples_per_pixel;
    settings.seed = 77;
    settings.threads = threads();
    Image image;
    if (!path_trace(pt, settings, &image, error)) image = Image();
    return image;
}

double relative_rmse(const Image& actual, const Image& reference, uint64_t* pixels) {
    double squared = 0.0, mean = 0.0;
    uint64_t count = 0;
    if (actual.width == reference.width && actual.height == reference.height)
        for (uint32_t y = 0; y < reference.height; ++y)
            for (uint32_t x = 0; x < reference.width; ++x) {
                const float* a = actual.at(x, y);
                const float* r = reference.at(x, y);
                if (a[3] != 1.0f || r[3] != 1.0f) continue;
                for (int c = 0; c < 3; ++c) {
                    squared += double(a[c] - r[c]) * (a[c] - r[c]);
                    mean += r[c];
                }
                ++count;
            }
    if (pixels) *pixels = count;
    if (count == 0 || mean <= 0.0) return INFINITY;
    return std::sqrt(squared / (3.0 * count)) / (mean / (3.0 * count));
}

}  // namespace opal::tools
