// PRT images against an independent Monte-Carlo path tracer (tools/common/path_tracer.h) of
// the same diffuse scene: issue 3's image acceptance on the CPU side. The PRT image is the bake
// (opal_prt_bake_diffuse) relit on the CPU (opal_prt_relight_vertices) and rasterised with
// per-vertex colours, exactly what the GPU runtime draws; the GPU images are compared with this
// same CPU image by the conformance suite.
//
// Lighting: an analytic sky with a bright sun lobe, projected to SH at order 6. The path tracer
// is lit by the SAME band-limited radiance (the order-6 SH reconstruction), so PRT is exact up
// to Monte-Carlo noise and per-vertex interpolation (the transfer integral of band-limited light
// is exact: sum_i T_i l_i = integral of (rho/pi) H V L_band); the comparison therefore tests the
// transport, not SH truncation.
#include "common/image.h"
#include "common/path_tracer.h"
#include "common/test_meshes.h"
#include "common/vertex_color_raster.h"
#include "core/math.h"

#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

namespace {

constexpr uint32_t kOrder = 6, kN = kOrder * kOrder, kSize = 96;
constexpr double kPi = 3.14159265358979323846;

// The sky + sun environment (linear RGB radiance), +Y up.
void sky(const double d[3], double rgb[3]) {
    const double sun[3] = {0.48, 0.75, 0.45};  // roughly normalised below
    const double sl = std::sqrt(sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2]);
    const double cosine = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl;
    const double lobe = std::exp((cosine - 1.0) / 0.08);
    const double up = 0.5 + 0.5 * d[1];
    const double base[3] = {0.35, 0.45, 0.7}, sun_rgb[3] = {4.0, 3.4, 2.6}, ground[3] = {0.25, 0.2, 0.15};
    for (int c = 0; c < 3; ++c) rgb[c] = (d[1] >= 0.0 ? base[c] * up : ground[c]) + sun_rgb[c] * lobe;
}

// The order-6 RGB SH projection of the sky (512 x 256 equirect: Opal's map has +Z at row 0).
std::vector<float> sky_coefficients() {
    const uint32_t w = 512, h = 256;
    std::vector<float> map(size_t(w) * h * 3);
    for (uint32_t row = 0; row < h; ++row)
        for (uint32_t col = 0; col < w; ++col) {
            const double theta = kPi * (row + 0.5) / h, phi = 2.0 * kPi * (col + 0.5) / w;
            const double d[3] = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
            double rgb[3];
            sky(d, rgb);
            for (int c = 0; c < 3; ++c) map[(size_t(row) * w + col) * 3 + c] = float(rgb[c]);
        }
    opal_sh_equirect_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = map.data();
    desc.width = w;
    desc.height = h;
    desc.order = kOrder;
    std::vector<float> l(3 * kN);
    EXPECT_EQ(opal_sh_project_equirect(&desc, l.data(), uint32_t(l.size())), OPAL_OK) << opal_get_last_error_message();
    return l;
}

struct Scene {
    opal::tools::TestMesh mesh;
    std::vector<float> albedos;
};

uint32_t threads() { return std::max(1u, std::thread::hardware_concurrency()); }

// PRT: bake (albedo factored out), relight with the albedo, rasterise the vertex colours.
opal::tools::Image prt_image(const Scene& scene, opal_prt_bake_mode mode, uint32_t bounces, uint32_t rays,
                             const float* light, const float* view_projection) {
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
    d.order = kOrder;
    d.mode = mode;
    d.rays_per_vertex = rays;
    d.bounces = bounces;
    d.seed = 5;
    d.thread_count = threads();
    d.channels = 3;
    std::vector<float> transfer(size_t(d.vertex_count) * 3 * kN), colors(3 * size_t(d.vertex_count));
    EXPECT_EQ(opal_prt_bake_diffuse(&d, transfer.data(), transfer.size()), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_prt_relight_vertices(kOrder, 3, transfer.data(), d.vertex_count, light, scene.albedos.data(), threads(),
                                        colors.data(), colors.size()),
              OPAL_OK)
        << opal_get_last_error_message();
    return opal::tools::rasterize_vertex_colors(scene.mesh.positions.data(), colors.data(), scene.mesh.indices.data(),
                                                d.vertex_count, d.triangle_count, view_projection, false, kSize, kSize);
}

opal::tools::Image reference_image(const Scene& scene, uint32_t bounces, uint32_t samples, const float* light,
                                   const opal::core::Mat4& view, const opal::core::Mat4& projection) {
    opal::tools::PathTraceScene pt;
    pt.positions = scene.mesh.positions.data();
    pt.normals = scene.mesh.normals.data();
    pt.albedos = scene.albedos.data();
    pt.indices = scene.mesh.indices.data();
    pt.vertex_count = scene.mesh.vertex_count();
    pt.triangle_count = scene.mesh.triangle_count();
    pt.bounces = bounces;
    pt.environment = [light](const double d[3], double rgb[3]) {
        const float direction[3] = {float(d[0]), float(d[1]), float(d[2])};
        float y[kN];
        opal_sh_evaluate(kOrder, direction, y, kN);
        for (int c = 0; c < 3; ++c) {
            double sum = 0.0;
            for (uint32_t i = 0; i < kN; ++i) sum += double(light[c * kN + i]) * y[i];
            rgb[c] = sum;
        }
    };
    opal::tools::PathTraceSettings settings;
    settings.width = settings.height = kSize;
    std::memcpy(settings.view, view.m, sizeof(settings.view));
    std::memcpy(settings.projection, projection.m, sizeof(settings.projection));
    settings.samples_per_pixel = samples;
    settings.seed = 77;
    settings.threads = threads();
    opal::tools::Image image;
    std::string error;
    EXPECT_TRUE(opal::tools::path_trace(pt, settings, &image, &error)) << error;
    return image;
}

struct Agreement {
    double relative_rmse = 0;  // RMSE over RGB of the pixels both images cover / mean reference
    uint64_t pixels = 0;
};

Agreement compare(const opal::tools::Image& prt, const opal::tools::Image& reference) {
    double squared = 0.0, mean = 0.0;
    Agreement a;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const float* p = prt.at(x, y);
            const float* r = reference.at(x, y);
            if (p[3] != 1.0f || r[3] != 1.0f) continue;
            for (int c = 0; c < 3; ++c) {
                squared += double(p[c] - r[c]) * (p[c] - r[c]);
                mean += r[c];
            }
            ++a.pixels;
        }
    if (a.pixels == 0) return a;
    a.relative_rmse = std::sqrt(squared / (3.0 * a.pixels)) / (mean / (3.0 * a.pixels));
    return a;
}

void save(const char* name, const opal::tools::Image& image) {
    // Written next to the test binary for inspection when a check fails.
    std::string error;
    opal::tools::write_png(std::string("prt_reference_") + name + ".png", image, 0.8f, &error);
}

struct Camera {
    opal::core::Mat4 view, projection, view_projection;
};
Camera camera(const float eye[3], const float target[3]) {
    const float up[3] = {0.0f, 1.0f, 0.0f};
    Camera c;
    c.view = opal::core::mat4_look_at(eye, target, up);
    c.projection = opal::core::mat4_perspective(0.7f, 1.0f, 0.5f, 30.0f, false, false, false);
    c.view_projection = opal::core::mat4_multiply(c.projection, c.view);
    return c;
}

// Issue 3's image acceptance: a convex object (a sphere, 2,562 vertices; albedo varying over the
// surface) rendered by PRT (interreflected, 2 bounces, order 6) matches the path-traced
// reference with RMSE <= 2 % of the mean.
TEST(PrtReference, ConvexObjectMatchesThePathTracerWithin2Percent) {
    const std::vector<float> light = sky_coefficients();
    Scene scene{opal::tools::icosphere(4), {}};
    for (uint32_t v = 0; v < scene.mesh.vertex_count(); ++v) {
        const float* n = &scene.mesh.normals[3 * size_t(v)];
        scene.albedos.insert(scene.albedos.end(), {0.8f, 0.55f + 0.25f * n[0], 0.4f + 0.3f * n[1] * n[1]});
    }
    const float eye[3] = {0.8f, 1.2f, 3.6f}, target[3] = {0.0f, 0.0f, 0.0f};
    const Camera c = camera(eye, target);
    const opal::tools::Image prt = prt_image(scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 2048, light.data(), c.view_projection.m);
    const opal::tools::Image reference = reference_image(scene, 2, 1024, light.data(), c.view, c.projection);
    const Agreement a = compare(prt, reference);
    std::printf("convex sphere: %llu pixels, PRT vs path tracer RMSE = %.3f %% of the mean\n",
                (unsigned long long)a.pixels, 100.0 * a.relative_rmse);
    EXPECT_GT(a.pixels, kSize * kSize / 5);
    EXPECT_LE(a.relative_rmse, 0.02);
    if (HasFailure() || std::getenv("OPAL_SAVE_IMAGES")) {
        save("convex_prt", prt);
        save("convex_reference", reference);
    }
}

// A concave scene (a sphere resting over a ground plane: contact shadow and bounce light): PRT
// with shadows and 2 bounces follows the path tracer with 2 bounces (RMSE <= 3 %: fewer samples
// than the convex case, and per-vertex interpolation across the contact shadow); unshadowed PRT (no
// visibility) does not, which shows the comparison discriminates.
TEST(PrtReference, ShadowedInterreflectedSceneFollowsThePathTracer) {
    const std::vector<float> light = sky_coefficients();
    const float center[3] = {0.0f, 1.02f, 0.0f};
    Scene scene{opal::tools::icosphere(4, 1.0f, center), {}};
    scene.mesh.append(opal::tools::ground_plane(2.5f, 48, 0.0f));
    for (uint32_t v = 0; v < scene.mesh.vertex_count(); ++v) {
        const bool ground = v >= 2562;
        scene.albedos.insert(scene.albedos.end(), ground ? std::initializer_list<float>{0.7f, 0.7f, 0.7f}
                                                         : std::initializer_list<float>{0.85f, 0.35f, 0.25f});
    }
    const float eye[3] = {2.6f, 2.4f, 4.2f}, target[3] = {0.0f, 0.6f, 0.0f};
    const Camera c = camera(eye, target);
    const opal::tools::Image reference = reference_image(scene, 2, 512, light.data(), c.view, c.projection);
    const opal::tools::Image prt = prt_image(scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 1024, light.data(), c.view_projection.m);
    const opal::tools::Image unshadowed = prt_image(scene, OPAL_PRT_BAKE_MODE_UNSHADOWED, 0, 1024, light.data(), c.view_projection.m);
    const Agreement a = compare(prt, reference), u = compare(unshadowed, reference);
    std::printf("sphere over plane: PRT (shadowed, 2 bounces) vs path tracer RMSE = %.3f %%; unshadowed PRT = %.3f %%\n",
                100.0 * a.relative_rmse, 100.0 * u.relative_rmse);
    EXPECT_LE(a.relative_rmse, 0.03);
    EXPECT_GE(u.relative_rmse, 2.0 * a.relative_rmse);
    if (HasFailure() || std::getenv("OPAL_SAVE_IMAGES")) {
        save("scene_prt", prt);
        save("scene_unshadowed", unshadowed);
        save("scene_reference", reference);
    }
}

}  // namespace
