// PRT images against an independent Monte-Carlo path tracer (tools/common/path_tracer.h) of
// the same diffuse scene: the image acceptance test on the CPU side. The PRT image is the bake
// (opal_prt_bake_diffuse) relit on the CPU (opal_prt_relight_vertices) and rasterised with
// per-vertex colours, exactly what the GPU runtime draws; the conformance suite compares the
// GPU runtime's images with the same path-traced references (prt_reference_tests.cpp).
//
// Lighting: an analytic sky with a bright sun lobe, projected to SH at order 6. The path tracer
// is lit by the SAME band-limited radiance (the order-6 SH reconstruction), so PRT is exact up
// to Monte-Carlo noise and per-vertex interpolation (the transfer integral of band-limited light
// is exact: sum_i T_i l_i = integral of (rho/pi) H V L_band); the comparison therefore tests the
// transport, not SH truncation. Everything is seeded: the numbers below are reproducible.
#include "common/analytic_sky.h"
#include "common/exr_io.h"
#include "common/mesh_io.h"
#include "common/prt_reference.h"
#include "common/vertex_color_raster.h"
#include "core/math.h"

#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

namespace {

constexpr uint32_t kOrder = 6, kSize = 96;

// PRT on the CPU: bake, relight with the albedo, rasterise the vertex colours.
opal::tools::Image prt_image(const opal::tools::PrtScene& scene, opal_prt_bake_mode mode, uint32_t bounces,
                             uint32_t rays, const std::vector<float>& light, const float* view_projection) {
    std::string error;
    const std::vector<float> transfer = opal::tools::prt_bake_rgb(scene, mode, bounces, rays, kOrder, &error);
    EXPECT_FALSE(transfer.empty()) << error;
    const uint32_t vertices = scene.mesh.vertex_count();
    std::vector<float> colors(3 * size_t(vertices));
    EXPECT_EQ(opal_prt_relight_vertices(kOrder, 3, transfer.data(), vertices, light.data(), scene.albedos.data(), 0,
                                        colors.data(), colors.size()),
              OPAL_OK)
        << opal_get_last_error_message();
    return opal::tools::rasterize_vertex_colors(scene.mesh.positions.data(), colors.data(), scene.mesh.indices.data(),
                                                vertices, scene.mesh.triangle_count(), view_projection, false, kSize,
                                                kSize);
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

opal::tools::Image reference(const opal::tools::PrtScene& scene, uint32_t samples, const std::vector<float>& light,
                             const Camera& c) {
    std::string error;
    const opal::tools::Image image =
        opal::tools::prt_path_traced(scene, 2, samples, light, kOrder, c.view.m, c.projection.m, kSize, &error);
    EXPECT_EQ(image.width, kSize) << error;
    return image;
}

void save_if_asked(bool failed, const char* name, const opal::tools::Image& image) {
    if (!failed && !std::getenv("OPAL_SAVE_IMAGES")) return;
    std::string error;  // next to the test binary, for inspection
    opal::tools::write_png(std::string("prt_reference_") + name + ".png", image, 0.8f, &error);
}

// Image acceptance: a convex object (a sphere, 2,562 vertices; albedo varying over the
// surface) rendered by PRT (interreflected, 2 bounces, order 6) matches the path-traced
// reference with RMSE <= 2 % of the mean. Measured: 0.46 %.
TEST(PrtReference, ConvexObjectMatchesThePathTracerWithin2Percent) {
    const std::vector<float> light = opal::tools::analytic_sky_sh(kOrder);
    const opal::tools::PrtScene scene = opal::tools::prt_convex_scene();
    const float eye[3] = {0.8f, 1.2f, 3.6f}, target[3] = {0.0f, 0.0f, 0.0f};
    const Camera c = camera(eye, target);
    const opal::tools::Image prt = prt_image(scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 2048, light, c.view_projection.m);
    const opal::tools::Image ref = reference(scene, 1024, light, c);
    uint64_t pixels = 0;
    const double rmse = opal::tools::relative_rmse(prt, ref, &pixels);
    std::printf("convex sphere: %llu pixels, PRT vs path tracer RMSE = %.3f %% of the mean\n",
                (unsigned long long)pixels, 100.0 * rmse);
    EXPECT_GT(pixels, kSize * kSize / 5);
    EXPECT_LE(rmse, 0.02);
    save_if_asked(HasFailure(), "convex_prt", prt);
    save_if_asked(HasFailure(), "convex_reference", ref);
}

// A concave scene (a sphere resting over a ground plane: contact shadow and bounce light): PRT
// with shadows and 2 bounces follows the path tracer with 2 bounces (RMSE <= 3 %: fewer samples
// than the convex case, and per-vertex interpolation across the contact shadow; measured
// 1.7 %); unshadowed PRT (no visibility) does not (measured 18 %), which shows the comparison
// discriminates.
TEST(PrtReference, ShadowedInterreflectedSceneFollowsThePathTracer) {
    const std::vector<float> light = opal::tools::analytic_sky_sh(kOrder);
    const opal::tools::PrtScene scene = opal::tools::prt_sphere_over_plane_scene();
    const float eye[3] = {2.6f, 2.4f, 4.2f}, target[3] = {0.0f, 0.6f, 0.0f};
    const Camera c = camera(eye, target);
    const opal::tools::Image ref = reference(scene, 512, light, c);
    const opal::tools::Image prt = prt_image(scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 1024, light, c.view_projection.m);
    const opal::tools::Image unshadowed = prt_image(scene, OPAL_PRT_BAKE_MODE_UNSHADOWED, 0, 1024, light, c.view_projection.m);
    const double a = opal::tools::relative_rmse(prt, ref, nullptr), u = opal::tools::relative_rmse(unshadowed, ref, nullptr);
    std::printf("sphere over plane: PRT (shadowed, 2 bounces) vs path tracer RMSE = %.3f %%; unshadowed PRT = %.3f %%\n",
                100.0 * a, 100.0 * u);
    EXPECT_LE(a, 0.03);
    EXPECT_GE(u, 2.0 * a);
    save_if_asked(HasFailure(), "scene_prt", prt);
    save_if_asked(HasFailure(), "scene_unshadowed", unshadowed);
    save_if_asked(HasFailure(), "scene_reference", ref);
}

// The Stanford bunny (the Draco-compressed glTF of @pmndrs/assets, 2,826 vertices, height 1) on
// a ground plane, lit by Poly Haven's "esplanade" HDR map at order 6 (real data nobody here
// made: tools/data/README.md; skipped when it has not been fetched): PRT with shadows and 2
// bounces against the path tracer with 2 bounces under the same band-limited light. The bunny is
// a coarse scan, so per-vertex interpolation across its creases and contact shadows costs more
// than on the sphere: the bound is 4 % (measured 2.2 %), and unshadowed PRT must be at least
// twice as far off.
TEST(PrtReferenceRealData, BunnyUnderAnHdrMapFollowsThePathTracer) {
    std::filesystem::path data = OPAL_DEFAULT_DATA_DIR;
    if (const char* dir = std::getenv("OPAL_DATA_DIR")) data = dir;
    if (!std::filesystem::exists(data / "models/bunny.glb") || !std::filesystem::exists(data / "hdri/esplanade.exr"))
        GTEST_SKIP() << "the real data is not fetched (tools/data/fetch.sh " << data.string() << ")";
    opal::tools::Mesh bunny;
    opal::tools::HdrImage map;
    std::string error;
    ASSERT_TRUE(opal::tools::load_mesh((data / "models/bunny.glb").string(), &bunny, &error)) << error;
    ASSERT_TRUE(opal::tools::load_exr((data / "hdri/esplanade.exr").string(), &map, &error)) << error;
    // Height 1, standing on y = 0, centred; +Y up.
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t e = 0; e < bunny.positions.size(); ++e) {
        lo[e % 3] = std::min(lo[e % 3], bunny.positions[e]);
        hi[e % 3] = std::max(hi[e % 3], bunny.positions[e]);
    }
    opal::tools::PrtScene scene;
    const float scale = 1.0f / (hi[1] - lo[1]);
    for (size_t e = 0; e < bunny.positions.size(); ++e) {
        const float offset = e % 3 == 1 ? -lo[1] : -0.5f * (lo[e % 3] + hi[e % 3]);
        scene.mesh.positions.push_back((bunny.positions[e] + offset) * scale);
    }
    scene.mesh.normals = bunny.normals;
    scene.mesh.indices = bunny.indices;
    scene.albedos.assign(bunny.positions.size(), 0.8f);
    const uint32_t bunny_vertices = scene.mesh.vertex_count();
    scene.mesh.append(opal::tools::ground_plane(1.6f, 48, 0.0f));
    scene.albedos.resize(scene.mesh.positions.size(), 0.6f);
    (void)bunny_vertices;

    opal_sh_equirect_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = map.rgb.data();
    desc.width = map.width;
    desc.height = map.height;
    desc.order = kOrder;
    std::vector<float> projected(3 * kOrder * kOrder), light(3 * kOrder * kOrder);
    const float z_to_y[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};  // the map's +Z pole onto the scene's +Y
    ASSERT_EQ(opal_sh_project_equirect(&desc, projected.data(), uint32_t(projected.size())), OPAL_OK);
    ASSERT_EQ(opal_sh_rotate(kOrder, z_to_y, 3, projected.data(), light.data(), uint32_t(light.size())), OPAL_OK);

    const float eye[3] = {1.7f, 1.2f, 2.3f}, target[3] = {0.0f, 0.42f, 0.0f};
    const Camera c = camera(eye, target);
    const opal::tools::Image ref = reference(scene, 1024, light, c);
    const opal::tools::Image prt = prt_image(scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 1024, light, c.view_projection.m);
    const opal::tools::Image unshadowed = prt_image(scene, OPAL_PRT_BAKE_MODE_UNSHADOWED, 0, 1024, light, c.view_projection.m);
    uint64_t pixels = 0;
    const double a = opal::tools::relative_rmse(prt, ref, &pixels), u = opal::tools::relative_rmse(unshadowed, ref, nullptr);
    std::printf("bunny on a plane under esplanade: %llu pixels, PRT (shadowed, 2 bounces) vs path tracer RMSE = %.3f %%; "
                "unshadowed PRT = %.3f %%\n",
                (unsigned long long)pixels, 100.0 * a, 100.0 * u);
    EXPECT_LE(a, 0.04);
    EXPECT_GE(u, 2.0 * a);
    save_if_asked(HasFailure(), "bunny_prt", prt);
    save_if_asked(HasFailure(), "bunny_reference", ref);
}

}  // namespace
