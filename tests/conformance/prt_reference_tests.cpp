// The GPU runtime's PRT image against an independent CPU path tracer of the same diffuse scene
// (the image acceptance test on each backend): a convex sphere, order-6 RGB transfer
// (interreflected, 2 bounces) lit by the band-limited analytic sky, drawn by
// opal_prt_lighting_render into an RGBA32F target, must match the path-traced image within 2 %
// RMSE of the mean; GL and Vulkan must agree within 2/255. The CPU side of the same chain is
// tests/unit/prt_reference_test.cpp.
#include "common/analytic_sky.h"
#include "common/prt_reference.h"
#include "cts.h"
#include "scene_reference.h"

#include <opal/opal_prt.h>

#include <cstring>
#include <memory>

using namespace opal;
using namespace opal::cts;

namespace {

constexpr uint32_t kOrder = 6, kSize = 64;

struct Reference {
    tools::PrtScene scene;
    std::vector<float> light, transfer;
    tools::Image image;
    std::string error;
};

// The scene, its bake and its path-traced image, computed once per process (shared by the
// backends of one opal-cts run).
const Reference& convex_reference(const core::Mat4& view, const core::Mat4& gl_projection) {
    static std::unique_ptr<Reference> reference;
    if (reference) return *reference;
    reference = std::make_unique<Reference>();
    Reference& r = *reference;
    r.scene = tools::prt_convex_scene();
    r.light = tools::analytic_sky_sh(kOrder);
    r.transfer = tools::prt_bake_rgb(r.scene, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, 2048, kOrder, &r.error);
    if (!r.transfer.empty())
        r.image = tools::prt_path_traced(r.scene, 2, 1024, r.light, kOrder, view.m, gl_projection.m, kSize, &r.error);
    return r;
}

}  // namespace

OPAL_CTS_TEST(prt_convex_vs_path_tracer, "prt_runtime.convex_sphere_vs_path_tracer",
              "order-6 RGB interreflected (2 bounces) transfer of a convex sphere drawn by the runtime into RGBA32F, "
              "vs a CPU Monte-Carlo path tracer of the same diffuse scene (RMSE <= 2 % of the mean)") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Camera camera;
    const float eye[3] = {0.8f, 1.2f, 3.6f}, target[3] = {0.0f, 0.0f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    camera.view = core::mat4_look_at(eye, target, up);
    camera.zero_to_one = t.is_vulkan();
    camera.near_plane = 0.5f;
    camera.far_plane = 30.0f;
    camera.projection = core::mat4_perspective(0.7f, 1.0f, 0.5f, 30.0f, camera.zero_to_one, false, false);
    const core::Mat4 gl_projection = core::mat4_perspective(0.7f, 1.0f, 0.5f, 30.0f, false, false, false);
    const Reference& r = convex_reference(camera.view, gl_projection);
    if (!t.check(r.image.width == kSize, "reference: " + r.error)) return;

    const tools::TestMesh& mesh = r.scene.mesh;
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.indices = mesh.indices.data();
    desc.transfer = r.transfer.data();
    desc.transfer_count = r.transfer.size();
    desc.albedos = r.scene.albedos.data();
    desc.vertex_count = mesh.vertex_count();
    desc.triangle_count = mesh.triangle_count();
    desc.order = kOrder;
    desc.channels = 3;
    opal_prt_lighting lighting = nullptr;
    if (!t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &lighting), "opal_prt_lighting_create")) return;
    t.check_ok(opal_prt_lighting_set_sh(lighting, kOrder, r.light.data(), uint32_t(r.light.size())),
               "opal_prt_lighting_set_sh");
    const float clear[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // alpha 0 marks the background
    bool drawn = t.check(host.clear_targets(clear, 1.0f), "clear_targets: " + host.error());
    const void* targets = drawn ? host.begin_frame() : nullptr;
    if (drawn && t.check(targets != nullptr, "begin_frame: " + host.error())) {
        const opal_frame_desc frame = make_frame_desc(camera, targets);
        opal_prt_render_desc draw;
        opal_prt_render_desc_defaults(&draw);
        t.check_ok(opal_prt_lighting_render(lighting, &frame, &draw), "opal_prt_lighting_render");
        drawn = t.check(host.end_frame(), "end_frame: " + host.error());
    }
    tools::Image actual(kSize, kSize);
    if (drawn) t.check(host.read_color(&actual.rgba), "read_color: " + host.error());
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
    uint64_t pixels = 0;
    const double rmse = tools::relative_rmse(actual, r.image, &pixels);
    t.metric_at_most("relative_rmse_vs_path_tracer", rmse, 0.02);
    t.metric_at_least("compared_pixel_fraction", double(pixels) / (kSize * kSize), 0.2);
    t.keep_for_cross_backend("color", actual, 4, 2.0 / 255.0, 0.002);
}
