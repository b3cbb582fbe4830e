// Foundation conformance tests: the host-target, host-depth, HDR and compute paths every module
// builds on, each against a CPU reference and across backends.
#include "capi/handles.h"
#include "cts.h"
#include "rhi/rhi.h"
#include "scene_reference.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace opal::cts {
namespace {

constexpr uint32_t kWidth = 192;
constexpr uint32_t kHeight = 160;
constexpr double kColorTolerance = 2.0 / 255.0;
// Pixels on triangle edges may be covered differently by two rasterisers (sub-pixel snapping
// precision): Filament's render-diff threshold.
constexpr double kEdgeFraction = 0.001;
// Rasterisers snap vertices to their sub-pixel grid (llvmpipe: 1/16 pixel in GL) before they set
// up the depth plane, so window depth on steep faces differs from the exact plane by up to
// slope x 1/32 pixel: about 5e-5 here, i.e. 1.5 mm at 4 m with these planes.
constexpr double kDepthTolerance = 1e-4;

tools::Image color_image(hosts::Host& host, TestContext& t) {
    std::vector<float> rgba;
    t.check(host.read_color(&rgba), "host read_color: " + host.error());
    tools::Image image(host.width(), host.height());
    if (rgba.size() == image.rgba.size()) image.rgba = rgba;
    return image;
}

std::vector<float> depth_values(hosts::Host& host, TestContext& t) {
    std::vector<float> depth;
    t.check(host.read_depth(&depth), "host read_depth: " + host.error());
    depth.resize(size_t(host.width()) * host.height(), NAN);
    return depth;
}

const char* convention_name(DepthConvention convention) {
    return convention == DepthConvention::Standard ? "standard" : "reversed_z";
}

struct LitMeshVariant {
    const char* name;
    DepthConvention convention;
    bool mirrored;
    hosts::ColorFormat color_format;
    float base_color[4];
    double color_tolerance;
};

void lit_mesh(TestContext& t, const LitMeshVariant& variant) {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kWidth, kHeight, variant.color_format, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const Camera camera = make_camera(host.type(), variant.convention, kWidth, kHeight, variant.mirrored);
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    scene.scene = OPAL_TEST_SCENE_LIT_MESH;
    scene.clear = 1;
    const float clear[4] = {0.1f, 0.2f, 0.3f, 1.0f};
    std::memcpy(scene.clear_color, clear, sizeof(clear));
    std::memcpy(scene.base_color, variant.base_color, sizeof(scene.base_color));
    scene.ambient = 0.1f;

    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    t.check_ok(opal_test_scene_render(t.backend(), &frame, &scene), "opal_test_scene_render");
    t.check(host.end_frame(), "host end_frame: " + host.error());

    tools::Image expected;
    std::vector<float> expected_depth;
    reference_lit_mesh(camera, kWidth, kHeight, clear, scene.base_color, scene.light_direction, scene.ambient,
                       &expected, &expected_depth);
    const bool unorm = variant.color_format == hosts::ColorFormat::RGBA8;
    if (unorm)
        for (float& v : expected.rgba) v = std::clamp(v, 0.0f, 1.0f);
    const tools::Image actual = color_image(host, t);
    const std::string name = variant.name;
    t.compare_image("color." + name, actual, expected, 4, variant.color_tolerance, kEdgeFraction, unorm ? 1.0f : 0.3f);
    const std::vector<float> depth = depth_values(host, t);
    t.compare_image("depth." + name, tools::image_from_scalar(kWidth, kHeight, depth, 1, 0),
                    tools::image_from_scalar(kWidth, kHeight, expected_depth, 1, 0), 1, kDepthTolerance, kEdgeFraction);
    t.keep_for_cross_backend("color." + name, actual, 4, variant.color_tolerance, kEdgeFraction, unorm ? 1.0f : 0.3f);

    // The picture is not trivially empty: the mesh covers a good part of the frame.
    size_t covered = 0;
    for (float d : expected_depth) covered += d != (camera.reversed_z ? 0.0f : 1.0f);
    t.metric_at_least("mesh_coverage_fraction", double(covered) / (kWidth * kHeight), 0.2);
    if (!unorm) {
        float brightest = 0;
        for (float v : actual.rgba) brightest = std::max(brightest, v);
        t.metric_at_least("hdr_max_value", brightest, 2.5);  // values above 1 survive the host target
    }
}

constexpr float kGrey[4] = {0.8f, 0.8f, 0.8f, 1.0f};

}  // namespace

OPAL_CTS_TEST(lit_mesh_standard, "foundation.lit_mesh",
              "lit, depth-tested mesh into host colour + depth targets (native clip range) vs CPU rasteriser") {
    lit_mesh(t, {"standard", DepthConvention::Standard, false, hosts::ColorFormat::RGBA8,
                 {kGrey[0], kGrey[1], kGrey[2], kGrey[3]}, kColorTolerance});
}

OPAL_CTS_TEST(lit_mesh_reversed, "foundation.lit_mesh_reversed_z",
              "the lit mesh with a reversed-Z [0,1] projection (depth test GREATER, clear to 0)") {
    lit_mesh(t, {"reversed_z", DepthConvention::Reversed, false, hosts::ColorFormat::RGBA8,
                 {kGrey[0], kGrey[1], kGrey[2], kGrey[3]}, kColorTolerance});
}

OPAL_CTS_TEST(lit_mesh_infinite, "foundation.lit_mesh_reversed_infinite",
              "the lit mesh with a reversed-Z projection without a far plane") {
    lit_mesh(t, {"reversed_infinite", DepthConvention::ReversedInfinite, false, hosts::ColorFormat::RGBA8,
                 {kGrey[0], kGrey[1], kGrey[2], kGrey[3]}, kColorTolerance});
}

OPAL_CTS_TEST(lit_mesh_mirrored, "foundation.lit_mesh_mirrored",
              "the lit mesh through a Y-flipped projection, as Vulkan hosts use: the picture mirrors exactly") {
    lit_mesh(t, {"mirrored", DepthConvention::Standard, true, hosts::ColorFormat::RGBA8,
                 {kGrey[0], kGrey[1], kGrey[2], kGrey[3]}, kColorTolerance});
}

OPAL_CTS_TEST(lit_mesh_hdr, "foundation.lit_mesh_hdr_host_target",
              "the lit mesh into an RGBA16F host target with an albedo above 1: HDR values kept") {
    // Half floats hold 11 significant bits: 2e-3 at values near 3.
    lit_mesh(t, {"hdr", DepthConvention::Standard, false, hosts::ColorFormat::RGBA16F, {3.0f, 1.5f, 0.75f, 1.0f}, 4e-3});
}

namespace {

// The host fills its own depth buffer; Opal's quad at distance 5 must be hidden exactly where
// the host's depth is closer, and the host's depth must come back unchanged.
void host_depth_test(TestContext& t, DepthConvention convention) {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kWidth, kHeight, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const Camera camera = make_camera(host.type(), convention, kWidth, kHeight);
    const float quad_distance = 5.0f;
    const double quad_depth = window_depth_at(camera, quad_distance);
    const double closer = camera.reversed_z ? 1.0 : -1.0;  // sign of "closer" in window depth
    std::vector<float> host_depth(size_t(kWidth) * kHeight);
    for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x) {
            double d;
            if (x < kWidth / 3) d = quad_depth + closer * 0.002;         // host geometry in front
            else if (x < 2 * kWidth / 3) d = camera.reversed_z ? 0.0 : 1.0;  // nothing drawn by the host
            else d = quad_depth + closer * 0.004 * (double(y) / (kHeight - 1) - 0.5);  // crossing the quad
            host_depth[size_t(y) * kWidth + x] = float(d);
        }
    const float background[4] = {0.05f, 0.1f, 0.05f, 1.0f};
    t.check(host.clear_targets(background, camera.reversed_z ? 0.0f : 1.0f), "clear_targets: " + host.error());
    t.check(host.write_depth(host_depth), "write_depth: " + host.error());

    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    scene.scene = OPAL_TEST_SCENE_HOST_DEPTH_TEST;
    scene.quad_distance = quad_distance;
    const float quad_color[4] = {0.9f, 0.4f, 0.1f, 1.0f};
    std::memcpy(scene.base_color, quad_color, sizeof(quad_color));

    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    t.check_ok(opal_test_scene_render(t.backend(), &frame, &scene), "opal_test_scene_render");
    t.check(host.end_frame(), "host end_frame: " + host.error());

    tools::Image expected(kWidth, kHeight);
    const float quad_depth_f = float(quad_depth);
    size_t visible = 0;
    for (size_t i = 0; i < host_depth.size(); ++i) {
        const bool quad_wins = camera.reversed_z ? quad_depth_f > host_depth[i] : quad_depth_f < host_depth[i];
        visible += quad_wins;
        std::memcpy(&expected.rgba[i * 4], quad_wins ? quad_color : background, sizeof(quad_color));
    }
    const tools::Image actual = color_image(host, t);
    t.compare_image(std::string("color.") + convention_name(convention), actual, expected, 4, kColorTolerance, 0.002);
    t.keep_for_cross_backend(std::string("color.") + convention_name(convention), actual, 4, kColorTolerance, 0.002);
    const std::vector<float> depth_after = depth_values(host, t);
    t.compare_image("host_depth_unchanged", tools::image_from_scalar(kWidth, kHeight, depth_after, 1, 0),
                    tools::image_from_scalar(kWidth, kHeight, host_depth, 1, 0), 1, 0.0, 0.0);
    t.metric_at_least("quad_visible_fraction", double(visible) / host_depth.size(), 0.4);
}

}  // namespace

OPAL_CTS_TEST(host_depth_standard, "foundation.host_depth_test",
              "geometry depth-tested against a depth buffer the host filled itself (native clip range)") {
    host_depth_test(t, DepthConvention::Standard);
}

OPAL_CTS_TEST(host_depth_reversed, "foundation.host_depth_test_reversed_z",
              "the host-depth test with reversed-Z [0,1] depth") {
    host_depth_test(t, DepthConvention::Reversed);
}

}  // namespace opal::cts
