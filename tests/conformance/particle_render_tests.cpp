// ParticleFX rendering conformance tests: spherical billboards (Umenhoffer et al. 2006)
// drawn by opal_particle_renderer_render on every backend against the CPU reference of the
// OPTICS section (opal_particle_render_reference, read back from RGBA32F targets), known answers
// of the spherical-billboard model, and GL against Vulkan (<= 2/255).
#include "particle_cts_common.h"

#include <opal/opal_particles.h>
#include <opal/opal_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace opal::cts {
namespace {

using namespace particle_cts;


// Two overlapping smoke particles, the near one first in the array so that only the
// renderer's sort draws them back to front (the order matters where they overlap); the near
// one on the view axis at depth 5, tau = r = 1.
Batch two_particles() {
    Batch batch;
    batch.add(0.0f, 0.0f, -5.0f, 1.0f, 1.0f, 0.6f);
    batch.add(1.3f, 0.8f, -7.0f, 1.2f, 0.7f, 0.9f);
    return batch;
}

void single_sphere(TestContext& t, uint32_t mode, const char* name) {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Batch batch = two_particles();
    const Lighting lighting;
    const float clear[4] = {0, 0, 0, 0};
    // Twice: a plain projection, and one with Y mirrored as Vulkan hosts often use (the
    // reference takes any projection; row 0 stays NDC y = -1 on both APIs).
    for (int mirrored = 0; mirrored < 2; ++mirrored) {
        Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
        if (mirrored) camera.projection.m[5] = -camera.projection.m[5];
        const std::string image_name = std::string(name) + (mirrored ? "_mirrored" : "");
        draw(t, renderer, camera, draw_desc(batch, mode, lighting), clear, nullptr);
        const tools::Image actual = read_color(t);
        // The cleared far plane (depth 20) lies behind both particles: the reference has no geometry.
        const tools::Image expected = as_image(reference(t, camera, batch, mode, lighting, nullptr));
        t.compare_image(image_name, actual, expected, 4, kFloatTolerance, 0.0);
        t.keep_for_cross_backend(image_name, actual, 4, kCrossBackendTolerance, 0.0);
        // The centre ray of tau = r = 1 gives 1 - e^-2 in both ray models.
        t.metric_at_most(image_name + "_center_alpha_error_vs_0.864665", std::fabs(center_alpha(actual) - 0.864665),
                         kFloatTolerance);
    }
    // The sort matters: the same particles composited in array order (near first) differ.
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    const std::vector<float> sorted_reference = reference(t, camera, batch, mode, lighting, nullptr);
    const std::vector<float> array_order = reference(t, camera, batch, mode, lighting, nullptr, true);
    double order_effect = 0;
    for (size_t i = 0; i < sorted_reference.size(); ++i)
        order_effect = std::max(order_effect, double(std::fabs(sorted_reference[i] - array_order[i])));
    t.metric_at_least("array_order_differs_by", order_effect, 0.01);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

}  // namespace

OPAL_CTS_TEST(particle_single_sphere_spherical, "particle_render.single_sphere_spherical",
              "two lit smoke particles in SPHERICAL mode (paper rays) into RGBA32F: rendered colour and alpha vs "
              "opal_particle_render_reference <= 1e-3 per pixel; centre alpha 0.864665 = 1 - e^-2") {
    single_sphere(t, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, "spherical");
}

OPAL_CTS_TEST(particle_single_sphere_perspective, "particle_render.single_sphere_perspective",
              "two lit smoke particles in SPHERICAL_PERSPECTIVE mode (true pixel rays) into RGBA32F: vs "
              "opal_particle_render_reference <= 1e-3 per pixel; centre alpha 0.864665 = 1 - e^-2, as in paper mode") {
    single_sphere(t, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE, "perspective");
}

OPAL_CTS_TEST(particle_fire, "particle_render.fire_blackbody",
              "three fire particles (emission only, black-body table at 1800, 2500 and 3200 K, scale 2) in "
              "SPHERICAL mode: vs opal_particle_render_reference with the table's interpolated colours <= 1e-3") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    Batch batch;
    batch.add(-1.2f, 0.0f, -6.0f, 0.9f, 1.5f, 0.0f, 1800.0f);
    batch.add(0.0f, 0.3f, -5.5f, 0.8f, 1.0f, 0.0f, 2500.0f);
    batch.add(1.1f, -0.2f, -6.5f, 1.0f, 0.8f, 0.0f, 3200.0f);
    Lighting lighting;
    lighting.kind = OPAL_PARTICLE_KIND_FIRE;
    lighting.emission_scale = 2.0f;
    const float clear[4] = {0, 0, 0, 0};
    draw(t, renderer, camera, draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting), clear, nullptr);
    const tools::Image actual = read_color(t);
    const tools::Image expected = as_image(
        reference(t, camera, batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting, nullptr));
    t.compare_image("fire", actual, expected, 4, kFloatTolerance, 0.0);
    t.keep_for_cross_backend("fire", actual, 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_two_batches, "particle_render.two_batches_one_frame",
              "two renders of different batches (smoke, then fire) into one host frame: each sees its own "
              "particles and uniforms (uploads in command order); the target equals the second reference "
              "layer over the first (opal_particle_blend_over) <= 1e-3") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    const Batch smoke = two_particles();
    Batch fire;
    fire.add(-0.6f, -0.4f, -4.5f, 0.9f, 1.2f, 0.0f, 2200.0f);
    const Lighting smoke_lighting;
    Lighting fire_lighting;
    fire_lighting.kind = OPAL_PARTICLE_KIND_FIRE;
    fire_lighting.emission_scale = 1.5f;
    hosts::Host& host = t.host();
    const float clear[4] = {0, 0, 0, 0};
    if (!t.check(host.clear_targets(clear, 1.0f), "clear_targets: " + host.error())) return;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    const opal_particle_draw_desc first = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, smoke_lighting);
    const opal_particle_draw_desc second =
        draw_desc(fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE, fire_lighting);
    t.check_ok(opal_particle_renderer_render(renderer, &frame, &first), "opal_particle_renderer_render (smoke)");
    // On Vulkan the second call finds the images where the first left them (layout_after).
    opal_frame_desc next_frame = frame;
    opal_vulkan_frame_targets vulkan_targets;
    if (t.is_vulkan()) {
        std::memcpy(&vulkan_targets, targets, sizeof(vulkan_targets));
        vulkan_targets.color.layout_before = vulkan_targets.color.layout_after;
        vulkan_targets.depth.layout_before = vulkan_targets.depth.layout_after;
        next_frame.header.next = &vulkan_targets;
    }
    t.check_ok(opal_particle_renderer_render(renderer, &next_frame, &second), "opal_particle_renderer_render (fire)");
    t.check(host.end_frame(), "host end_frame: " + host.error());
    const tools::Image actual = read_color(t);

    const std::vector<float> below =
        reference(t, camera, smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, smoke_lighting, nullptr);
    const std::vector<float> above =
        reference(t, camera, fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE, fire_lighting, nullptr);
    tools::Image expected(kSize, kSize);
    for (size_t p = 0; p < size_t(kSize) * kSize; ++p) {
        float layers[8], destination[4] = {0, 0, 0, 0};
        std::memcpy(layers, &below[p * 4], 4 * sizeof(float));
        std::memcpy(layers + 4, &above[p * 4], 4 * sizeof(float));
        t.check_ok(opal_particle_blend_over(layers, 2, destination), "opal_particle_blend_over");
        std::memcpy(&expected.rgba[p * 4], destination, sizeof(destination));
    }
    t.compare_image("two_batches", actual, expected, 4, kFloatTolerance, 0.0);
    t.keep_for_cross_backend("two_batches", actual, 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

namespace {

// Host depth of the plane depth = 5 + slope * x_view through the particle's centre, stored
// as the camera's window depths; `linear` receives what they decode to (the reference's Zs).
std::vector<float> plane_depth(TestContext& t, const Camera& camera, double base, double slope,
                               std::vector<float>* linear) {
    opal_particle_depth_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC, sizeof(desc), nullptr};
    desc.near_plane = camera.near_plane;
    desc.far_plane = camera.far_plane;
    desc.clip_depth = camera.zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    desc.reversed_z = camera.reversed_z;
    desc.infinite_far = camera.infinite_far;
    desc.encoding = OPAL_PARTICLE_DEPTH_ENCODING_WINDOW;
    std::vector<float> depth(size_t(kSize) * kSize);
    const double tan_half = std::tan(kFov / 2.0);
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            // The pixel ray (vx, vy, -1) meets depth = base + slope * x_view at t = base / (1 - slope vx).
            const double vx = (2.0 * (x + 0.5) / kSize - 1.0) * tan_half;
            depth[size_t(y) * kSize + x] = float(base / (1.0 - slope * vx));
        }
    std::vector<float> window(depth.size());
    t.check_ok(opal_particle_depth_encode(&desc, depth.data(), uint32_t(depth.size()), window.data()),
               "opal_particle_depth_encode");
    linear->resize(window.size());
    t.check_ok(opal_particle_depth_linearize(&desc, window.data(), uint32_t(window.size()), linear->data()),
               "opal_particle_depth_linearize");
    return window;
}

}  // namespace

OPAL_CTS_TEST(particle_depth_plane, "particle_render.depth_plane_intersection",
              "a host depth plane (depth 5 + 0.5 x) through a particle, standard and reversed-infinite depth: "
              "SPHERICAL and SPHERICAL_PERSPECTIVE match the reference <= 1e-3 and stay continuous across the "
              "intersection (max neighbour |d alpha| <= 0.1) while PLANAR jumps (>= 0.5)") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    Batch batch;
    batch.add(0.0f, 0.0f, -5.0f, 1.0f, 1.0f, 0.8f);
    const Lighting lighting;
    const float clear[4] = {0, 0, 0, 0};
    const DepthConvention conventions[2] = {DepthConvention::Standard, DepthConvention::ReversedInfinite};
    const char* convention_names[2] = {"standard", "reversed_infinite"};
    for (int c = 0; c < 2; ++c) {
        const Camera camera = particle_camera(t, conventions[c], 0.5f, 20.0f);
        std::vector<float> linear;
        const std::vector<float> window = plane_depth(t, camera, 5.0, 0.5, &linear);
        const uint32_t modes[2] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE};
        for (uint32_t mode : modes) {
            const std::string name = std::string(convention_names[c]) +
                                     (mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL ? "_spherical" : "_perspective");
            draw(t, renderer, camera, draw_desc(batch, mode, lighting), clear, &window);
            const tools::Image actual = read_color(t);
            const tools::Image expected = as_image(reference(t, camera, batch, mode, lighting, linear.data()));
            t.compare_image(name, actual, expected, 4, kFloatTolerance, 0.0);
            t.keep_for_cross_backend(name, actual, 4, kCrossBackendTolerance, 0.0);
            t.metric_at_most(name + "_max_neighbour_alpha_step", max_neighbour_step(actual), 0.1);
            // The plane hides part of the particle: the centre keeps about the front half of its chord.
            t.metric_at_least(name + "_occluded_alpha_drop", 0.864665 - center_alpha(actual), 0.2);
        }
        draw(t, renderer, camera, draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_PLANAR, lighting), clear, &window);
        t.metric_at_least(std::string(convention_names[c]) + "_planar_max_neighbour_alpha_step",
                          max_neighbour_step(read_color(t)), 0.5);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_far_plane, "particle_render.far_plane_straddle",
              "particles whose quad depth z_p + r lies behind the far plane (20) while their fronts lie before "
              "it, in both spherical modes, over the cleared depth buffer (Zs = far): vs the reference with "
              "Zs = 20 <= 1e-3, the centre keeps the chord in front of the far plane") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    Batch batch;
    batch.add(0.0f, 0.0f, -19.6f, 1.0f, 1.0f, 0.7f);
    batch.add(3.0f, -2.0f, -19.0f, 2.0f, 0.5f, 0.4f);
    const std::vector<float> far_depth(size_t(kSize) * kSize, camera.far_plane);
    const float clear[4] = {0, 0, 0, 0};
    const uint32_t modes[2] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE};
    for (uint32_t mode : modes) {
        const std::string name = mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL ? "spherical" : "perspective";
        draw(t, renderer, camera, draw_desc(batch, mode, Lighting()), clear, nullptr);
        const tools::Image actual = read_color(t);
        const tools::Image expected = as_image(reference(t, camera, batch, mode, Lighting(), far_depth.data()));
        t.compare_image(name, actual, expected, 4, kFloatTolerance, 0.0);
        t.keep_for_cross_backend(name, actual, 4, kCrossBackendTolerance, 0.0);
        // The chord from depth 18.6 to the far plane: 1 - e^-1.4 = 0.753403.
        t.metric_at_most(name + "_center_alpha_error_vs_0.753403", std::fabs(center_alpha(actual) - 0.753403), kFloatTolerance);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_fully_occluded, "particle_render.fully_occluded",
              "host geometry at depth 3 in front of a particle at depth 5 (r = 1, tau = 0.4, where the paper's "
              "unclamped code gives alpha -0.4918): the target keeps its clear colour bit for bit in every mode "
              "(alpha 0, never negative)") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    Batch batch;
    batch.add(0.0f, 0.0f, -5.0f, 1.0f, 0.4f, 0.7f);
    std::vector<float> linear;
    const std::vector<float> window = plane_depth(t, camera, 3.0, 0.0, &linear);
    const float clear[4] = {0.2f, 0.3f, 0.4f, 1.0f};
    const uint32_t modes[4] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE,
                               OPAL_PARTICLE_BILLBOARD_MODE_PLANAR, OPAL_PARTICLE_BILLBOARD_MODE_SOFT};
    for (uint32_t mode : modes) {
        draw(t, renderer, camera, draw_desc(batch, mode, Lighting()), clear, &window);
        const tools::Image actual = read_color(t);
        double deviation = 0;
        for (size_t i = 0; i < actual.rgba.size(); ++i)
            deviation = std::max(deviation, double(std::fabs(actual.rgba[i] - clear[i % 4])));
        t.metric_at_most("mode_" + std::to_string(mode) + "_max_change", deviation, 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_near_plane_sweep, "particle_render.near_plane_sweep",
              "the camera flies through a particle (z_p 5.1 -> 2.9 past near plane 4, r = 1, tau = 0.4) in "
              "0.004 steps: per-pixel |d alpha| <= 1/255 between frames in both spherical modes, with alpha "
              "0.550671 before and 0 after, while PLANAR pops (>= 0.5)") {
    constexpr uint32_t kSweepSize = 31;
    if (!t.check(t.host().create_targets(kSweepSize, kSweepSize, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + t.host().error()))
        return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    Camera camera = particle_camera(t, DepthConvention::Standard, 4.0f, 100.0f);
    Batch batch;
    batch.add(0.0f, 0.0f, -10.0f, 1.0f, 0.4f, 0.5f);
    const float clear[4] = {0, 0, 0, 0};
    const uint32_t modes[3] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE,
                               OPAL_PARTICLE_BILLBOARD_MODE_PLANAR};
    const char* names[3] = {"spherical", "perspective", "planar"};
    const int steps = 550;
    for (int m = 0; m < 3; ++m) {
        std::vector<float> previous;
        double max_step = 0, first_center = 0, last_center = 1;
        for (int s = 0; s <= steps; ++s) {
            const float particle_depth = 5.1f - 0.004f * float(s);
            const float camera_z = particle_depth - 10.0f;  // the camera at (0, 0, camera_z) looking down -Z
            camera.view = core::mat4_translation(0.0f, 0.0f, -camera_z);
            if (!draw(t, renderer, camera, draw_desc(batch, modes[m], Lighting()), clear, nullptr)) return;
            const tools::Image frame = read_color(t);
            const double center = frame.at(kSweepSize / 2, kSweepSize / 2)[3];
            if (s == 0) first_center = center;
            last_center = center;
            if (!previous.empty())
                for (size_t i = 3; i < frame.rgba.size(); i += 4)
                    max_step = std::max(max_step, double(std::fabs(frame.rgba[i] - previous[i])));
            previous = frame.rgba;
        }
        const std::string name = names[m];
        if (m < 2) {
            t.metric_at_most(name + "_max_frame_alpha_step", max_step, 1.0 / 255.0);
            t.metric_at_most(name + "_first_center_error_vs_0.550671", std::fabs(first_center - 0.550671), kFloatTolerance);
            t.metric_at_most(name + "_last_center_alpha", last_center, 0.0);
        } else {
            t.metric_at_least(name + "_max_frame_alpha_step", max_step, 0.5);
        }
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

}  // namespace opal::cts
