// ParticleFX reduced-resolution particle targets (opal_particle_draw_desc.resolution_divisor,
// opal_particles.h REDUCED RESOLUTION): the divisor-1 path against the direct path, the 1/2
// and 1/4 composites of a smooth, heavily overdrawn particle field against full resolution
// (PSNR), a sharp host-depth edge (no bleeding of occluded particles), GL against Vulkan and
// the memory the renderer's own targets add.
#include "core/math.h"
#include "cts.h"
#include "scene_reference.h"

#include <opal/opal_particles.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace opal::cts {
namespace {

constexpr float kFov = 0.8f;
constexpr double kCrossBackendTolerance = 2.0 / 255.0;
// Not a multiple of 4: the reduced targets are ceil(126 / k) wide and the billboards' clip
// rescaling (ndc' = s ndc + s - 1) is exercised.
constexpr uint32_t kSize = 126;

Camera lowres_camera(TestContext& t) {
    Camera camera;
    camera.view = core::mat4_identity();
    camera.zero_to_one = t.is_vulkan();
    camera.near_plane = 0.5f;
    camera.far_plane = 40.0f;
    camera.projection = core::mat4_perspective(kFov, 1.0f, camera.near_plane, camera.far_plane, camera.zero_to_one,
                                               false, false);
    return camera;
}

struct Field {
    std::vector<float> x, y, z, radius, extinction, albedo;
    double overdraw = 0;  // mean number of particle discs over a pixel (projected areas / view)
};

// A smooth smoke field: `count` particles (r 0.8..1.2, tau 0.25..0.4) filling the view between
// depths 4.5 and 9 (a fixed linear congruential sequence).
Field smooth_field(uint32_t count) {
    Field field;
    uint32_t state = 12345u;
    auto next = [&state]() {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / float(1u << 24);
    };
    const double tan_half = std::tan(kFov / 2.0);
    for (uint32_t i = 0; i < count; ++i) {
        const float depth = 4.5f + 4.5f * next();
        const float half = float(depth * tan_half) * 1.1f;
        field.x.push_back((2.0f * next() - 1.0f) * half);
        field.y.push_back((2.0f * next() - 1.0f) * half);
        field.z.push_back(-depth);
        field.radius.push_back(0.8f + 0.4f * next());
        field.extinction.push_back(0.25f + 0.15f * next());
        field.albedo.push_back(0.5f + 0.4f * next());
        const double r_ndc = field.radius.back() / (depth * tan_half);
        field.overdraw += 3.14159265 * r_ndc * r_ndc / 4.0;
    }
    return field;
}

opal_particle_draw_desc field_desc(const Field& field, uint32_t divisor) {
    opal_particle_draw_desc desc;
    opal_particle_draw_desc_defaults(&desc);
    desc.count = uint32_t(field.x.size());
    desc.position_x = field.x.data();
    desc.position_y = field.y.data();
    desc.position_z = field.z.data();
    desc.radius = field.radius.data();
    desc.extinction = field.extinction.data();
    desc.albedo = field.albedo.data();
    desc.phase_g = 0.3f;
    const float light[3] = {0.3f, 0.8f, 0.52f}, irradiance[3] = {2.0f, 1.8f, 1.5f}, ambient[3] = {0.3f, 0.35f, 0.45f};
    std::memcpy(desc.light_direction, light, sizeof(light));
    std::memcpy(desc.light_irradiance, irradiance, sizeof(irradiance));
    std::memcpy(desc.ambient_radiance, ambient, sizeof(ambient));
    desc.resolution_divisor = divisor;
    return desc;
}

// Window depths of a host depth map: depth(x, y) per pixel (view depth -z), encoded for `camera`.
template <typename F>
std::vector<float> host_depth(TestContext& t, const Camera& camera, F depth_at, uint32_t size = kSize) {
    opal_particle_depth_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC, sizeof(desc), nullptr};
    desc.near_plane = camera.near_plane;
    desc.far_plane = camera.far_plane;
    desc.clip_depth = camera.zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    desc.encoding = OPAL_PARTICLE_DEPTH_ENCODING_WINDOW;
    std::vector<float> depth(size_t(size) * size);
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) depth[size_t(y) * size + x] = float(depth_at(x, y));
    std::vector<float> window(depth.size());
    t.check_ok(opal_particle_depth_encode(&desc, depth.data(), uint32_t(depth.size()), window.data()),
               "opal_particle_depth_encode");
    return window;
}

const float kClear[4] = {0.2f, 0.3f, 0.4f, 1.0f};

bool draw(TestContext& t, opal_particle_renderer renderer, const Camera& camera, const opal_particle_draw_desc& desc,
          const std::vector<float>& window) {
    hosts::Host& host = t.host();
    if (!t.check(host.clear_targets(kClear, 1.0f), "clear_targets: " + host.error())) return false;
    if (!t.check(host.write_depth(window), "write_depth: " + host.error())) return false;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return false;
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    const bool ok = t.check_ok(opal_particle_renderer_render(renderer, &frame, &desc), "opal_particle_renderer_render");
    return t.check(host.end_frame(), "host end_frame: " + host.error()) && ok;
}

tools::Image read_color(TestContext& t) {
    std::vector<float> rgba;
    t.check(t.host().read_color(&rgba), "host read_color: " + t.host().error());
    tools::Image image(t.host().width(), t.host().height());
    if (rgba.size() == image.rgba.size()) image.rgba = rgba;
    return image;
}

// PSNR over RGBA with peak 1: 10 log10(1 / mean squared error).
double psnr(const tools::Image& a, const tools::Image& b) {
    double sum = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
        const double d = double(a.rgba[i]) - b.rgba[i];
        sum += d * d;
    }
    const double mse = sum / double(a.rgba.size());
    return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 200.0;
}

double max_abs(const tools::Image& a, const tools::Image& b, uint32_t x0, uint32_t x1) {
    double m = 0;
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = x0; x < x1; ++x)
            for (int c = 0; c < 4; ++c) m = std::max(m, std::fabs(double(a.at(x, y)[c]) - b.at(x, y)[c]));
    return m;
}

opal_particle_renderer create_renderer(TestContext& t) {
    opal_particle_renderer_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(desc), nullptr};
    opal_particle_renderer renderer = nullptr;
    t.check_ok(opal_particle_renderer_create(t.backend(), &desc, &renderer), "opal_particle_renderer_create");
    return renderer;
}

bool make_targets(TestContext& t) {
    return t.check(t.host().create_targets(kSize, kSize, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                   "create_targets: " + t.host().error());
}

uint64_t texture_bytes(TestContext& t) {
    opal_memory_usage usage = {};
    usage.header = {OPAL_STRUCTURE_TYPE_MEMORY_USAGE, sizeof(usage), nullptr};
    t.check_ok(opal_backend_get_memory_usage(t.backend(), &usage), "opal_backend_get_memory_usage");
    return usage.texture_bytes;
}

// The tilted host plane depth 7 + 0.3 x_view through the field (pixel ray (vx, vy, -1)).
double tilted_plane(uint32_t x, uint32_t) {
    const double vx = (2.0 * (x + 0.5) / kSize - 1.0) * std::tan(kFov / 2.0);
    return 7.0 / (1.0 - 0.3 * vx);
}

}  // namespace

OPAL_CTS_TEST(particle_lowres_smooth_field, "particle_render.lowres_smooth_field",
              "500 overlapping smoke particles (>= 20x mean overdraw) over a tilted host depth plane at 126x126: "
              "divisor 1 equals the direct path bit for bit; the 1/2 composite vs full resolution PSNR >= 38 dB, "
              "1/4 >= 50 dB; a Y-mirrored projection alike; the reduced targets add exactly their texels to the memory usage") {
    if (!make_targets(t)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = lowres_camera(t);
    const Field field = smooth_field(500);
    t.metric_at_least("mean_overdraw", field.overdraw, 20.0);
    const std::vector<float> window = host_depth(t, camera, tilted_plane);
    draw(t, renderer, camera, field_desc(field, 0), window);
    const tools::Image full = read_color(t);
    draw(t, renderer, camera, field_desc(field, 1), window);
    const tools::Image one = read_color(t);
    t.metric_at_most("divisor_1_vs_direct_max_abs", max_abs(one, full, 0, kSize), 0.0);
    t.keep_for_cross_backend("full", full, 4, kCrossBackendTolerance, 0.0);

    const uint64_t before = texture_bytes(t);
    draw(t, renderer, camera, field_desc(field, 2), window);
    const tools::Image half = read_color(t);
    const uint64_t half_size = (kSize + 1) / 2;
    // One R32F block-depth target and one RGBA16F colour target: 12 bytes a reduced texel.
    t.metric_at_most("half_target_bytes_error",
                     std::fabs(double(texture_bytes(t) - before) - double(half_size * half_size * 12)), 0.0);
    draw(t, renderer, camera, field_desc(field, 2), window);  // the targets are kept, not remade
    t.metric_at_most("half_target_bytes_second_render",
                     std::fabs(double(texture_bytes(t) - before) - double(half_size * half_size * 12)), 0.0);
    draw(t, renderer, camera, field_desc(field, 4), window);
    const tools::Image quarter = read_color(t);
    // Measured 62.7 dB (1/2) and 56.2 dB (1/4) on llvmpipe GL and Vulkan; 1/4 asserts 50 dB,
    // 6 dB below the measurement (four times fewer rays per axis, RGBA16F rounding).
    t.metric_at_least("half_psnr_db", psnr(half, full), 38.0);
    t.metric_at_least("quarter_psnr_db", psnr(quarter, full), 50.0);
    t.keep_for_cross_backend("half", half, 4, kCrossBackendTolerance, 0.0);
    t.keep_for_cross_backend("quarter", quarter, 4, kCrossBackendTolerance, 0.0);

    // A Y-mirrored projection (as Vulkan hosts often use): the reduced pass maps rows alike.
    Camera mirrored = camera;
    mirrored.projection.m[5] = -mirrored.projection.m[5];
    draw(t, renderer, mirrored, field_desc(field, 0), window);
    const tools::Image mirrored_full = read_color(t);
    draw(t, renderer, mirrored, field_desc(field, 2), window);
    t.metric_at_least("mirrored_half_psnr_db", psnr(read_color(t), mirrored_full), 38.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_lowres_depth_edge, "particle_render.lowres_depth_edge",
              "a sharp host depth edge (depth 3 in front of the field for x < 61, 12 behind it beyond): at 1/2 and "
              "1/4 the occluded side keeps the clear colour (max change <= 1e-3 up to the edge: nothing bleeds), "
              "the 8 columns beyond the edge stay within 0.02 (1/2) and 0.2 (1/4), PSNR >= 60 and 42 dB; a naive bilinear upsample of the 1/2 layer bleeds (>= 0.01)") {
    if (!make_targets(t)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = lowres_camera(t);
    const Field field = smooth_field(500);
    // Edge 61 splits the 2x2 and 4x4 blocks it crosses; edge 62 splits only 4x4 blocks.
    for (uint32_t edge : {61u, 62u}) {
        const std::string prefix = "edge" + std::to_string(edge) + "_";
        if (!make_targets(t)) return;
        const std::vector<float> window = host_depth(t, camera, [edge](uint32_t x, uint32_t) { return x < edge ? 3.0 : 12.0; });
        draw(t, renderer, camera, field_desc(field, 0), window);
        const tools::Image full = read_color(t);
        const uint32_t divisors[2] = {2, 4};
        for (uint32_t k : divisors) {
            draw(t, renderer, camera, field_desc(field, k), window);
            const tools::Image low = read_color(t);
            const std::string name = prefix + (k == 2 ? "half" : "quarter");
            t.metric_at_most(name + "_occluded_side_max_change", max_abs(low, full, 0, edge), 1e-3);
            // Measured 0.0042 (1/2) and 0.110 (1/4): the far pixels of straddling blocks.
            t.metric_at_most(name + "_visible_band_max_error", max_abs(low, full, edge, edge + 8), k == 2 ? 0.02 : 0.2);
            // Measured 70.1 and 47.7 dB.
            t.metric_at_least(name + "_psnr_db", psnr(low, full), k == 2 ? 60.0 : 42.0);
            t.keep_for_cross_backend(name, low, 4, kCrossBackendTolerance, 0.0);
        }

        // What a naive bilinear upsample of the same 1/2 layer would give: the layer is the
        // full-resolution path at 63x63 (the same block-centre rays) over the blocks' nearest
        // depths, drawn over transparent black; upsampled bilinearly and blended over the clear
        // colour on the CPU, it bleeds particles onto the occluded side of the edge.
        constexpr uint32_t kHalf = kSize / 2;
        if (!t.check(t.host().create_targets(kHalf, kHalf, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                     "create_targets: " + t.host().error()))
            return;
        const std::vector<float> block_min =
            host_depth(t, camera, [edge](uint32_t x, uint32_t) { return 2 * x < edge ? 3.0 : 12.0; }, kHalf);
        hosts::Host& host = t.host();
        const float transparent[4] = {0, 0, 0, 0};
        t.check(host.clear_targets(transparent, 1.0f), "clear_targets: " + host.error());
        t.check(host.write_depth(block_min), "write_depth: " + host.error());
        const void* targets = host.begin_frame();
        if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
        const opal_frame_desc frame = make_frame_desc(camera, targets);
        const opal_particle_draw_desc layer_desc = field_desc(field, 0);
        t.check_ok(opal_particle_renderer_render(renderer, &frame, &layer_desc), "opal_particle_renderer_render");
        t.check(host.end_frame(), "host end_frame: " + host.error());
        const tools::Image layer = read_color(t);
        tools::Image naive(kSize, kSize);
        for (uint32_t y = 0; y < kSize; ++y)
            for (uint32_t x = 0; x < kSize; ++x) {
                const double qx = (x + 0.5) / 2.0 - 0.5, qy = (y + 0.5) / 2.0 - 0.5;
                const int x0 = int(std::floor(qx)), y0 = int(std::floor(qy));
                const double fx = qx - x0, fy = qy - y0;
                double sum[4] = {0, 0, 0, 0};
                for (int j = 0; j < 2; ++j)
                    for (int i = 0; i < 2; ++i) {
                        const uint32_t tx = uint32_t(std::clamp(x0 + i, 0, int(kHalf) - 1));
                        const uint32_t ty = uint32_t(std::clamp(y0 + j, 0, int(kHalf) - 1));
                        const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
                        for (int c = 0; c < 4; ++c) sum[c] += w * layer.at(tx, ty)[c];
                    }
                float* out = &naive.rgba[(size_t(y) * kSize + x) * 4];
                for (int c = 0; c < 4; ++c) out[c] = float(sum[c] + (1.0 - sum[3]) * kClear[c]);
            }
        // Edge 62 lies on a 2x2 block boundary: bilinear mixes the far blocks' particles into the
        // near column 61. Edge 61 splits block 30, whose nearest-depth clip leaves it empty: there
        // the naive upsample loses particles on the far side instead (reported, not asserted).
        const double naive_bleed = max_abs(naive, full, 0, edge);
        if (edge == 62)
            t.metric_at_least(prefix + "naive_bilinear_half_occluded_side_max_change", naive_bleed, 0.01);
        else
            t.metric_at_least(prefix + "naive_bilinear_half_occluded_side_max_change", naive_bleed, 0.0);
        t.metric_at_least(prefix + "naive_bilinear_half_visible_band_max_error", max_abs(naive, full, edge, edge + 8), 0.0);
    }
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

}  // namespace opal::cts
