// ParticleFX detail volume and heat shimmer conformance tests (opal_particles.h, DETAIL VOLUME
// and HEAT SHIMMER: the temperature mapping, the neutral detail volume and the heat-distortion
// identity), and the LINEAR density profile against the CPU reference. Every case runs on each
// backend, and GL against Vulkan.
#include "particle_cts_common.h"

#include <opal/opal_particles.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

namespace opal::cts {
namespace {

using namespace particle_cts;

Batch fire_batch(float kelvin) {
    Batch batch;
    batch.add(-0.8f, 0.1f, -6.0f, 1.0f, 1.5f, 0.0f, kelvin);
    batch.add(0.7f, -0.3f, -5.5f, 0.9f, 1.0f, 0.0f, kelvin);
    return batch;
}

// Sets the renderer's detail volume to `channels`-channel constant texels of `values`.
bool set_constant_volume(TestContext& t, opal_particle_renderer renderer, uint32_t channels, const float* values) {
    const uint32_t w = 8, h = 8, d = 4;
    std::vector<float> texels(size_t(w) * h * d * channels);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = values[i % channels];
    return set_volume_texels(t, renderer, texels, channels, w, h, d);
}

bool set_procedural_volume(TestContext& t, opal_particle_renderer renderer) {
    opal_particle_detail_volume_desc desc;
    opal_particle_detail_volume_desc_defaults(&desc);
    return t.check_ok(opal_particle_renderer_set_detail_volume(renderer, &desc),
                      "opal_particle_renderer_set_detail_volume (procedural)");
}

// scene translated: texel (x, y) of the result is texel (x + du, y + dv) of `scene`, clamped.
tools::Image translated(const tools::Image& scene, int du, int dv) {
    tools::Image out(scene.width, scene.height);
    for (uint32_t y = 0; y < scene.height; ++y)
        for (uint32_t x = 0; x < scene.width; ++x) {
            const int sx = std::clamp(int(x) + du, 0, int(scene.width) - 1);
            const int sy = std::clamp(int(y) + dv, 0, int(scene.height) - 1);
            std::memcpy(&out.rgba[(size_t(y) * scene.width + x) * 4], scene.at(uint32_t(sx), uint32_t(sy)),
                        4 * sizeof(float));
        }
    return out;
}

}  // namespace

OPAL_CTS_TEST(particle_detail_neutral, "particle_detail.neutral_volume",
              "neutral detail: a detail volume of constant v = 1 gives smoke (w = 0.7) and fire (w = 0.7, "
              "detail_temperature 500 K) the unperturbed billboards (<= 1e-6: another shader variant; and bit for "
              "bit the same as w = 0, T1 = 0 in that variant), which match the CPU reference <= 1e-3; the "
              "procedural volume with w = 0 too; with w = 0.6 it changes the picture by >= 0.01") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const Batch smoke = smoke_batch();
    const Batch fire = fire_batch(2300.0f);
    const Lighting smoke_lighting;
    const Lighting fire_light = fire_lighting();
    const float one = 1.0f;
    if (!set_constant_volume(t, renderer, 1, &one)) return;
    for (int k = 0; k < 2; ++k) {
        const Batch& batch = k == 0 ? smoke : fire;
        const Lighting& lighting = k == 0 ? smoke_lighting : fire_light;
        const std::string name = k == 0 ? "smoke" : "fire";
        opal_particle_draw_desc plain = draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
        const tools::Image unperturbed = clear_and_render(t, renderer, camera, plain);
        t.compare_image(name + "_unperturbed", unperturbed,
                        as_image(reference(t, camera, batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting, nullptr)),
                        4, 1e-3, 0.0);
        opal_particle_draw_desc detailed = plain;
        detailed.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
        detailed.detail_opacity = 0.7f;
        detailed.detail_temperature = 500.0f;
        detailed.detail_time = 0.37f;
        detailed.detail_phase = kPhases;
        // VOLUME batches use the detail shader variant, which may round differently (1 ulp).
        const tools::Image neutral = clear_and_render(t, renderer, camera, detailed);
        t.compare_image(name + "_neutral_volume", neutral, unperturbed, 4, 1e-6, 0.0);
        // Within that variant the operators are exact: w = 0 and T1 = 0 give the same bits.
        opal_particle_draw_desc weightless = detailed;
        weightless.detail_opacity = 0.0f;
        weightless.detail_temperature = 0.0f;
        weightless.detail_time = 0.81f;
        t.compare_image(name + "_neutral_volume_vs_w0", neutral, clear_and_render(t, renderer, camera, weightless), 4,
                        0.0, 0.0);
    }
    if (!set_procedural_volume(t, renderer)) return;
    opal_particle_draw_desc plain = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, smoke_lighting);
    const tools::Image unperturbed = clear_and_render(t, renderer, camera, plain);
    opal_particle_draw_desc weightless = plain;
    weightless.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    weightless.detail_phase = kPhases;
    t.compare_image("procedural_w0", clear_and_render(t, renderer, camera, weightless), unperturbed, 4, 1e-6, 0.0);
    opal_particle_draw_desc perturbed = weightless;
    perturbed.detail_opacity = 0.6f;
    const tools::Image detailed = clear_and_render(t, renderer, camera, perturbed);
    t.metric_at_least("procedural_w0.6_changes_by", max_difference(detailed, unperturbed), 0.01);
    t.keep_for_cross_backend("procedural_smoke", detailed, 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_detail_loop, "particle_detail.loop_period",
              "the detail loops with period 1: with the procedural volume (w = 1, fire detail_temperature 600 K), "
              "detail_time 0.25, 1.25, 6.25 and -2.75 (the GPU receives 0.25, 1.25, 6.25 and 5.25 and wraps them "
              "itself) give the same picture bit for bit, while 0.25 and 0.5 differ by >= 0.005 (the detail "
              "animates)") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const Batch smoke = smoke_batch();
    const Batch fire = fire_batch(2600.0f);
    for (int k = 0; k < 2; ++k) {
        const Batch& batch = k == 0 ? smoke : fire;
        const Lighting lighting = k == 0 ? Lighting() : fire_lighting();
        const std::string name = k == 0 ? "smoke" : "fire";
        opal_particle_draw_desc desc = draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE, lighting);
        desc.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
        desc.detail_opacity = 1.0f;
        desc.detail_temperature = 600.0f;
        desc.detail_phase = kPhases;
        desc.detail_time = 0.25f;
        const tools::Image first = clear_and_render(t, renderer, camera, desc);
        desc.detail_time = 1.25f;
        t.compare_image(name + "_one_loop_later", clear_and_render(t, renderer, camera, desc), first, 4, 0.0, 0.0);
        desc.detail_time = 6.25f;
        t.compare_image(name + "_six_loops_later", clear_and_render(t, renderer, camera, desc), first, 4, 0.0, 0.0);
        desc.detail_time = -2.75f;
        t.compare_image(name + "_three_loops_earlier", clear_and_render(t, renderer, camera, desc), first, 4, 0.0, 0.0);
        desc.detail_time = 0.5f;
        t.metric_at_least(name + "_quarter_loop_changes_by", max_difference(clear_and_render(t, renderer, camera, desc), first),
                          0.005);
        t.keep_for_cross_backend(name + "_detail", first, 4, kCrossBackendTolerance, 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_detail_scaling, "particle_detail.opacity_and_temperature",
              "the detail operators: constant v = 0.5 at w = 1 renders smoke exactly as tau / 2 (<= 1e-6, and the "
              "CPU reference of tau / 2 <= 1e-3); temperature mapping: fire at T_i = 3200 K with detail_temperature 700 K "
              "renders v = 0 as 2500 K and v = 1 as 3200 K (<= 1e-6)") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const Lighting lighting;
    const Batch smoke = smoke_batch();
    Batch halved = smoke;
    for (float& tau : halved.extinction) tau *= 0.5f;
    const float half = 0.5f;
    if (!set_constant_volume(t, renderer, 1, &half)) return;
    opal_particle_draw_desc desc = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
    desc.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    desc.detail_opacity = 1.0f;
    const tools::Image detailed = clear_and_render(t, renderer, camera, desc);
    const tools::Image plain_halved =
        clear_and_render(t, renderer, camera, draw_desc(halved, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting));
    t.compare_image("half_detail_vs_half_tau", detailed, plain_halved, 4, 1e-6, 0.0);
    t.compare_image("half_detail_vs_reference", detailed,
                    as_image(reference(t, camera, halved, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting, nullptr)), 4,
                    1e-3, 0.0);

    const Lighting fire_light = fire_lighting();
    for (int v = 0; v < 2; ++v) {
        const float value = float(v);
        if (!set_constant_volume(t, renderer, 1, &value)) return;
        const Batch hot = fire_batch(3200.0f);
        opal_particle_draw_desc fire = draw_desc(hot, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, fire_light);
        fire.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
        fire.detail_temperature = 700.0f;
        const tools::Image mapped = clear_and_render(t, renderer, camera, fire);
        const Batch expected_batch = fire_batch(v == 0 ? 2500.0f : 3200.0f);
        const tools::Image expected = clear_and_render(
            t, renderer, camera, draw_desc(expected_batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, fire_light));
        t.compare_image(v == 0 ? "temperature_v0_is_2500K" : "temperature_v1_is_3200K", mapped, expected, 4, 1e-6, 0.0);
        t.keep_for_cross_backend(v == 0 ? "fire_v0" : "fire_v1", mapped, 4, kCrossBackendTolerance, 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_heat_identity, "particle_heat.zero_heat_identity",
              "heat-distortion identity: heat written with zero offsets (volume heat channels 0) then a shimmer of strength 5 "
              "leaves the host scene bit for bit; so does strength 0 over the procedural heat; strength 5 over the "
              "procedural heat changes it by >= 0.01; the same at resolution divisor 2") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    Batch storage;
    for (uint32_t divisor = 1; divisor <= 2; ++divisor) {
        const std::string suffix = divisor == 1 ? "" : "_half";
        const float zero_heat[3] = {1.0f, 0.0f, 0.0f};
        if (!set_constant_volume(t, renderer, 3, zero_heat)) return;
        const tools::Image scene = draw_pattern(t, renderer, camera);
        opal_particle_draw_desc heat = full_view_heat(storage);
        heat.resolution_divisor = divisor;
        render(t, renderer, camera, heat);
        shimmer(t, renderer, camera, 5.0f);
        t.compare_image("zero_heat" + suffix, read_color(t), scene, 4, 0.0, 0.0);

        if (!set_procedural_volume(t, renderer)) return;
        render(t, renderer, camera, heat);
        shimmer(t, renderer, camera, 0.0f);
        t.compare_image("zero_strength" + suffix, read_color(t), scene, 4, 0.0, 0.0);
        render(t, renderer, camera, heat);
        shimmer(t, renderer, camera, 5.0f);
        const tools::Image shimmered = read_color(t);
        t.metric_at_least("procedural_shimmer_changes_by" + suffix, max_difference(shimmered, scene), 0.01);
        t.keep_for_cross_backend("procedural_shimmer" + suffix, shimmered, 4, kCrossBackendTolerance, 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_heat_translation, "particle_heat.constant_translation",
              "heat distortion: a constant heat offset (3, -2) at strength 1 moves the host scene by exactly 3 texels in "
              "x and -2 in y (texel (x, y) becomes (x + 3, y - 2), clamped at the edges; max diff 0); strength "
              "0.5 gives the mean of the two texels around (x + 1.5, y - 1) (<= 1e-6)") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const float offset[3] = {1.0f, 3.0f, -2.0f};
    if (!set_constant_volume(t, renderer, 3, offset)) return;
    Batch storage;
    const opal_particle_draw_desc heat = full_view_heat(storage);
    const tools::Image scene = draw_pattern(t, renderer, camera);
    render(t, renderer, camera, heat);
    shimmer(t, renderer, camera, 1.0f);
    t.compare_image("translated_3_-2", read_color(t), translated(scene, 3, -2), 4, 0.0, 0.0);

    const tools::Image scene2 = draw_pattern(t, renderer, camera);
    render(t, renderer, camera, heat);
    shimmer(t, renderer, camera, 0.5f);
    const tools::Image a = translated(scene2, 1, -1), b = translated(scene2, 2, -1);
    tools::Image mean(scene2.width, scene2.height);
    for (size_t i = 0; i < mean.rgba.size(); ++i) mean.rgba[i] = 0.5f * a.rgba[i] + 0.5f * b.rgba[i];
    const tools::Image half_shift = read_color(t);
    t.compare_image("translated_1.5_-1", half_shift, mean, 4, 1e-6, 0.0);
    t.keep_for_cross_backend("translated_1.5_-1", half_shift, 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_heat_fire_mrt, "particle_heat.fire_mrt",
              "fire writing heat through MRT (heat_weight 1) draws the same colour as without heat (<= 1e-6, "
              "another shader variant); its shimmer (strength 4) distorts the picture by >= 0.01 near the fire and leaves pixels "
              "without heat bit for bit; the same with the fire at resolution divisor 2; heat of another size "
              "before the shimmer is INVALID_STATE") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    Batch fire;
    fire.add(0.0f, -0.5f, -6.0f, 0.8f, 1.5f, 0.0f, 2800.0f);
    fire.add(0.3f, 0.2f, -6.5f, 0.7f, 1.2f, 0.0f, 2500.0f);
    const Lighting lighting = fire_lighting();
    for (uint32_t divisor = 1; divisor <= 2; ++divisor) {
        const std::string suffix = divisor == 1 ? "" : "_half";
        const tools::Image scene = draw_pattern(t, renderer, camera);
        opal_particle_draw_desc plain = draw_desc(fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
        plain.resolution_divisor = divisor;
        render(t, renderer, camera, plain);
        const tools::Image without_heat = read_color(t);
        draw_pattern(t, renderer, camera);
        opal_particle_draw_desc hot = plain;
        hot.heat_weight = 1.0f;
        hot.detail_phase = kPhases;
        render(t, renderer, camera, hot);
        // The MRT variant may round differently from the colour-only one (1 ulp).
        t.compare_image("fire_colour_with_heat" + suffix, read_color(t), without_heat, 4, 1e-6, 0.0);
        shimmer(t, renderer, camera, 4.0f);
        const tools::Image shimmered = read_color(t);
        t.metric_at_least("fire_shimmer_changes_by" + suffix, max_difference(shimmered, without_heat), 0.01);
        // The corners lie far outside the fire's discs: no heat, so not written.
        double corner = 0;
        for (uint32_t y = 0; y < 8; ++y)
            for (uint32_t x = 0; x < 8; ++x)
                for (int c = 0; c < 4; ++c)
                    corner = std::max(corner, double(std::fabs(shimmered.at(x, y)[c] - scene.at(x, y)[c])));
        t.metric_at_most("unheated_corner_changes_by" + suffix, corner, 0.0);
        t.keep_for_cross_backend("fire_shimmer" + suffix, shimmered, 4, kCrossBackendTolerance, 0.0);
    }
    // Heat at full resolution, then heat at divisor 2 before any shimmer: refused, and the
    // pending heat is kept for the shimmer.
    opal_particle_draw_desc hot = draw_desc(fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
    hot.heat_weight = 1.0f;
    render(t, renderer, camera, hot);
    hot.resolution_divisor = 2;
    in_frame(t, camera, [&](const opal_frame_desc& frame) {
        return t.check(opal_particle_renderer_render(renderer, &frame, &hot) == OPAL_ERROR_INVALID_STATE,
                       "heat of another size before the shimmer must be INVALID_STATE");
    });
    shimmer(t, renderer, camera, 4.0f);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_linear_profile, "particle_render.linear_profile",
              "the LINEAR density profile tau (1 - |x - P| / r), integrated exactly in the shader, in SPHERICAL "
              "and SPHERICAL_PERSPECTIVE mode vs opal_particle_render_reference <= 1e-3; centre alpha of tau = r = "
              "1 is 1 - e^-1 = 0.632121") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    Lighting lighting;
    lighting.density_profile = OPAL_PARTICLE_DENSITY_PROFILE_LINEAR;
    const Batch batch = smoke_batch();
    const uint32_t modes[2] = {OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE};
    for (uint32_t mode : modes) {
        const std::string name = mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL ? "linear_spherical" : "linear_perspective";
        const tools::Image actual = clear_and_render(t, renderer, camera, draw_desc(batch, mode, lighting));
        t.compare_image(name, actual, as_image(reference(t, camera, batch, mode, lighting, nullptr)), 4, 1e-3, 0.0);
        t.metric_at_most(name + "_center_alpha_error_vs_0.632121", std::fabs(center_alpha(actual) - 0.632121), 1e-3);
        t.keep_for_cross_backend(name, actual, 4, kCrossBackendTolerance, 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

}  // namespace opal::cts
