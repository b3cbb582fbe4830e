// Shared by the ParticleFX conformance tests (particle_*_tests.cpp): the test camera, batches
// as structure-of-arrays, draw descs, the CPU reference layer (opal_particle_render_reference,
// from libopal_reference), one host frame and the read-backs.
#pragma once

#include "core/math.h"
#include "cts.h"
#include "scene_reference.h"

#include <opal/opal_particles.h>
#include <opal/opal_particles_reference.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

namespace opal::cts::particle_cts {

constexpr uint32_t kSize = 63;  // odd: the centre pixel's ray is the view axis
constexpr double kFloatTolerance = 1e-3;
constexpr double kCrossBackendTolerance = 2.0 / 255.0;
constexpr float kFov = 0.8f;

// A camera at the origin looking down -Z (view = identity unless a test moves it), so world
// and view space agree and the reference takes the world positions as they are.
inline Camera particle_camera(TestContext& t, DepthConvention convention, float near_plane, float far_plane) {
    Camera camera;
    camera.view = core::mat4_identity();
    camera.reversed_z = convention != DepthConvention::Standard;
    camera.infinite_far = convention == DepthConvention::ReversedInfinite;
    camera.zero_to_one = camera.reversed_z || t.is_vulkan();
    camera.near_plane = near_plane;
    camera.far_plane = far_plane;
    camera.projection = core::mat4_perspective(kFov, 1.0f, near_plane, far_plane, camera.zero_to_one,
                                               camera.reversed_z, camera.infinite_far);
    return camera;
}

// A batch as structure-of-arrays (the simulation's view layout); with the identity view its
// world positions are the reference's view-space centres.
struct Batch {
    std::vector<float> x, y, z, radius, extinction, albedo, temperature;
    void add(float px, float py, float pz, float r, float tau, float a, float kelvin = 0.0f) {
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
        radius.push_back(r);
        extinction.push_back(tau);
        albedo.push_back(a);
        temperature.push_back(kelvin);
    }
    uint32_t count() const { return uint32_t(x.size()); }
};

struct Lighting {
    uint32_t kind = OPAL_PARTICLE_KIND_SCATTERING;
    uint32_t phase_function = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
    float phase_g = 0.3f;
    float light_direction[3] = {0.3f, 0.8f, 0.52f};
    float light_irradiance[3] = {2.0f, 1.8f, 1.5f};
    float ambient[3] = {0.15f, 0.2f, 0.3f};
    float emission_scale = 1.0f;
    uint32_t density_profile = OPAL_PARTICLE_DENSITY_PROFILE_RIM_FADE;
};

inline opal_particle_draw_desc draw_desc(const Batch& batch, uint32_t mode, const Lighting& lighting) {
    opal_particle_draw_desc desc;
    opal_particle_draw_desc_defaults(&desc);
    desc.count = batch.count();
    desc.kind = lighting.kind;
    desc.billboard_mode = mode;
    desc.phase_function = lighting.phase_function;
    desc.phase_g = lighting.phase_g;
    desc.position_x = batch.x.data();
    desc.position_y = batch.y.data();
    desc.position_z = batch.z.data();
    desc.radius = batch.radius.data();
    desc.extinction = batch.extinction.data();
    desc.albedo = batch.albedo.data();
    desc.temperature = batch.temperature.data();
    std::memcpy(desc.light_direction, lighting.light_direction, sizeof(desc.light_direction));
    std::memcpy(desc.light_irradiance, lighting.light_irradiance, sizeof(desc.light_irradiance));
    std::memcpy(desc.ambient_radiance, lighting.ambient, sizeof(desc.ambient_radiance));
    desc.emission_scale = lighting.emission_scale;
    desc.density_profile = lighting.density_profile;
    return desc;
}

inline opal_particle_renderer create_renderer(TestContext& t) {
    opal_particle_renderer_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(desc), nullptr};
    opal_particle_renderer renderer = nullptr;
    t.check_ok(opal_particle_renderer_create(t.backend(), &desc, &renderer), "opal_particle_renderer_create");
    return renderer;
}

// The fire colour the renderer's default table gives at `kelvin` (its LAYOUT, linear
// interpolation between texels, as the shader reads it).
inline void table_color(TestContext& t, float kelvin, float scale, float out[3]) {
    opal_particle_blackbody_table_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC, sizeof(desc), nullptr};
    desc.texel_count = OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS;
    desc.min_temperature = 1000.0f;
    desc.max_temperature = 3500.0f;
    std::vector<float> table(size_t(desc.texel_count) * 3);
    t.check_ok(opal_particle_blackbody_table(&desc, table.data(), uint32_t(table.size())),
               "opal_particle_blackbody_table");
    const double position = (double(kelvin) - 1000.0) / 2500.0 * (desc.texel_count - 1);
    const uint32_t i = std::min(uint32_t(position), desc.texel_count - 2);
    const double f = position - i;
    for (int c = 0; c < 3; ++c) out[c] = float(scale * (table[i * 3 + c] * (1 - f) + table[(i + 1) * 3 + c] * f));
}

// The CPU reference layer (premultiplied, over transparent black) of `batch` seen by `camera`
// (identity view); scene_depth: per pixel or null; keep_order: composite in array order.
inline std::vector<float> reference(TestContext& t, const Camera& camera, const Batch& batch, uint32_t mode,
                             const Lighting& lighting, const float* scene_depth,
                             bool keep_order = false) {
    opal_particle_optics_desc optics;
    opal_particle_optics_desc_defaults(&optics);
    optics.keep_order = keep_order ? 1u : 0u;
    optics.ray_model = mode == OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE ? OPAL_PARTICLE_RAY_MODEL_PERSPECTIVE
                                                                                 : OPAL_PARTICLE_RAY_MODEL_PAPER;
    optics.phase_function = lighting.phase_function;
    optics.density_profile = lighting.density_profile;
    optics.near_plane = camera.near_plane;
    if (lighting.kind == OPAL_PARTICLE_KIND_SCATTERING) {
        std::memcpy(optics.light_direction, lighting.light_direction, sizeof(optics.light_direction));
        std::memcpy(optics.light_irradiance, lighting.light_irradiance, sizeof(optics.light_irradiance));
        std::memcpy(optics.ambient_radiance, lighting.ambient, sizeof(optics.ambient_radiance));
    }
    std::vector<opal_particle_sphere_optics> particles(batch.count());
    for (uint32_t i = 0; i < batch.count(); ++i) {
        opal_particle_sphere_optics& p = particles[i];
        p = {};
        p.center[0] = batch.x[i];
        p.center[1] = batch.y[i];
        p.center[2] = batch.z[i];
        p.radius = batch.radius[i];
        p.density = batch.extinction[i];
        p.phase_g = lighting.phase_g;
        if (lighting.kind == OPAL_PARTICLE_KIND_FIRE)
            table_color(t, batch.temperature[i], lighting.emission_scale, p.emission);
        else
            p.albedo = batch.albedo[i];
    }
    opal_particle_reference_image_desc image = {};
    image.header = {OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC, sizeof(image), nullptr};
    std::memcpy(image.projection, camera.projection.m, sizeof(image.projection));
    image.scene_depth = scene_depth;
    image.width = image.height = kSize;
    std::vector<float> rgba(size_t(kSize) * kSize * 4);
    t.check_ok(opal_particle_render_reference(&optics, &image, particles.data(), batch.count(), rgba.data(),
                                              rgba.size()),
               "opal_particle_render_reference");
    return rgba;
}

// One frame: the host clears colour and depth (or writes `host_depth`), then Opal draws.
inline bool draw(TestContext& t, opal_particle_renderer renderer, const Camera& camera, const opal_particle_draw_desc& desc,
          const float clear[4], const std::vector<float>* host_depth) {
    hosts::Host& host = t.host();
    if (!t.check(host.clear_targets(clear, camera.reversed_z ? 0.0f : 1.0f), "clear_targets: " + host.error()))
        return false;
    if (host_depth && !t.check(host.write_depth(*host_depth), "write_depth: " + host.error())) return false;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return false;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    const bool ok = t.check_ok(opal_particle_renderer_render(renderer, &frame, &desc), "opal_particle_renderer_render");
    return t.check(host.end_frame(), "host end_frame: " + host.error()) && ok;
}

inline tools::Image read_color(TestContext& t) {
    std::vector<float> rgba;
    t.check(t.host().read_color(&rgba), "host read_color: " + t.host().error());
    tools::Image image(t.host().width(), t.host().height());
    if (rgba.size() == image.rgba.size()) image.rgba = rgba;
    return image;
}

inline tools::Image as_image(const std::vector<float>& rgba) {
    tools::Image image(kSize, kSize);
    image.rgba = rgba;
    return image;
}

inline double center_alpha(const tools::Image& image) { return image.at(kSize / 2, kSize / 2)[3]; }

// Largest |alpha difference| between horizontally or vertically adjacent pixels.
inline double max_neighbour_step(const tools::Image& image) {
    double step = 0;
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) {
            const double a = image.at(x, y)[3];
            if (x + 1 < image.width) step = std::max(step, std::fabs(a - image.at(x + 1, y)[3]));
            if (y + 1 < image.height) step = std::max(step, std::fabs(a - image.at(x, y + 1)[3]));
        }
    return step;
}

inline bool make_targets(TestContext& t, uint32_t size) {
    return t.check(t.host().create_targets(size, size, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                   "create_targets: " + t.host().error());
}

// ---- detail and heat (particle_detail_tests.cpp, particle_host_texture_tests.cpp) ----------

// Per-particle detail phases (the simulation's detail_phase) for up to 8 particles.
const float kPhases[8] = {0.13f, 0.71f, 0.42f, 0.05f, 0.93f, 0.27f, 0.66f, 0.38f};

// Sets the renderer's detail volume to the host's texels (`channels` floats each, w x h x d).
inline bool set_volume_texels(TestContext& t, opal_particle_renderer renderer, const std::vector<float>& texels,
                              uint32_t channels, uint32_t w, uint32_t h, uint32_t d) {
    opal_particle_detail_volume_desc desc;
    opal_particle_detail_volume_desc_defaults(&desc);
    desc.width = w;
    desc.height = h;
    desc.depth = d;
    desc.channels = channels;
    desc.texels = texels.data();
    desc.value_count = uint32_t(texels.size());
    return t.check_ok(opal_particle_renderer_set_detail_volume(renderer, &desc),
                      "opal_particle_renderer_set_detail_volume");
}

inline Camera standard_camera(TestContext& t) { return particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f); }

// One host frame around `record` (the host's targets as they are: nothing is cleared).
inline bool in_frame(TestContext& t, const Camera& camera, const std::function<bool(const opal_frame_desc&)>& record) {
    hosts::Host& host = t.host();
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return false;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    const bool ok = record(frame);
    return t.check(host.end_frame(), "host end_frame: " + host.error()) && ok;
}

// Clears the targets to black and renders `desc`; returns the read-back.
inline tools::Image clear_and_render(TestContext& t, opal_particle_renderer renderer, const Camera& camera,
                              const opal_particle_draw_desc& desc) {
    const float clear[4] = {0, 0, 0, 0};
    draw(t, renderer, camera, desc, clear, nullptr);
    return read_color(t);
}

inline double max_difference(const tools::Image& a, const tools::Image& b) {
    double largest = 0;
    for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
        largest = std::max(largest, double(std::fabs(a.rgba[i] - b.rgba[i])));
    return a.rgba.size() == b.rgba.size() ? largest : 1e30;
}

// Smoke and fire batches with their own detail phases (the simulation's detail_phase).
inline Batch smoke_batch() {
    Batch batch;
    batch.add(0.0f, 0.0f, -5.0f, 1.0f, 1.0f, 0.6f);
    batch.add(1.3f, 0.8f, -7.0f, 1.2f, 0.7f, 0.9f);
    batch.add(-1.4f, -0.6f, -6.0f, 0.9f, 1.4f, 0.4f);
    return batch;
}

inline Lighting fire_lighting() {
    Lighting lighting;
    lighting.kind = OPAL_PARTICLE_KIND_FIRE;
    lighting.emission_scale = 1.5f;
    return lighting;
}

// A detailed host "scene" for the shimmer: a 7 x 7 grid of small dense smoke particles of
// varied albedo and size over a grey background, drawn by Opal and left in the host's target.
inline tools::Image draw_pattern(TestContext& t, opal_particle_renderer renderer, const Camera& camera) {
    Batch pattern;
    uint32_t state = 12345u;
    auto next = [&state]() {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    };
    for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 7; ++i)
            pattern.add(-2.4f + 0.8f * i, -2.4f + 0.8f * j, -8.0f, 0.25f + 0.2f * next(), 6.0f, 0.2f + 0.8f * next());
    Lighting lighting;
    lighting.density_profile = OPAL_PARTICLE_DENSITY_PROFILE_CONSTANT;
    const float grey[4] = {0.25f, 0.3f, 0.35f, 1.0f};
    draw(t, renderer, camera, draw_desc(pattern, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting), grey, nullptr);
    return read_color(t);
}

// A HEAT batch of one sphere around the eye (radius 30, constant density 100): alpha is 1 on
// every pixel, so the heat layer is exactly the volume's heat channels times the weight.
inline opal_particle_draw_desc full_view_heat(Batch& storage) {
    storage = Batch();
    storage.add(0.0f, 0.0f, -5.0f, 30.0f, 100.0f, 0.0f);
    Lighting lighting;
    lighting.kind = OPAL_PARTICLE_KIND_HEAT;
    lighting.density_profile = OPAL_PARTICLE_DENSITY_PROFILE_CONSTANT;
    opal_particle_draw_desc desc = draw_desc(storage, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
    desc.albedo = nullptr;
    desc.temperature = nullptr;
    desc.detail_phase = kPhases;
    return desc;
}

inline bool render(TestContext& t, opal_particle_renderer renderer, const Camera& camera, const opal_particle_draw_desc& desc) {
    return in_frame(t, camera, [&](const opal_frame_desc& frame) {
        return t.check_ok(opal_particle_renderer_render(renderer, &frame, &desc), "opal_particle_renderer_render");
    });
}

inline bool shimmer(TestContext& t, opal_particle_renderer renderer, const Camera& camera, float strength) {
    opal_particle_heat_shimmer_desc desc;
    opal_particle_heat_shimmer_desc_defaults(&desc);
    desc.strength = strength;
    return in_frame(t, camera, [&](const opal_frame_desc& frame) {
        return t.check_ok(opal_particle_renderer_apply_heat_shimmer(renderer, &frame, &desc),
                          "opal_particle_renderer_apply_heat_shimmer");
    });
}

}  // namespace opal::cts::particle_cts
