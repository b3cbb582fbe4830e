// Frame cost of ParticleFX rendering at 1280x720 on each backend: one batch of smoke particles
// filling the view with >= 20x mean overdraw (400 particles, r 0.8..1.2 between depths 4.5 and 9),
// drawn at full resolution and through the reduced-resolution targets (divisor 2 and 4), in
// SPHERICAL mode, and at full resolution in PLANAR mode for comparison. Each frame is the
// host's clear, one opal_particle_renderer_render and the host's end_frame (which waits for the
// GPU). Run:
//   build/release/tests/bench/opal_particle_render_bench
// Ratios (half / full, quarter / full, spherical / planar) are printed after the table; no timing
// is asserted anywhere. Iterations are sized by wall time (the GPU work is not this process's CPU
// time on a real GPU). The one-particle runs give each path's fixed cost. With
// --benchmark_repetitions the ratios use the medians. Measured 2026-12-14 on 2 cores, llvmpipe GL
// and lavapipe (Mesa 22.3.6), --benchmark_repetitions=3: half / full 0.322 and 0.323 (3.10x and
// 3.09x), quarter / full 0.122 and 0.122, spherical / planar at full resolution 0.832 and 0.835
// (the spherical quad lies at z_p + r, farther, so it covers fewer pixels than the planar one at
// z_p); the reduced path's fixed cost (depth downsample, composite) 33.5 ms against 2.4 ms.
#include "core/math.h"
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_particles.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr uint32_t kWidth = 1280, kHeight = 720;
constexpr float kFov = 0.8f;
constexpr uint32_t kParticles = 400;

struct Field {
    std::vector<float> x, y, z, radius, extinction, albedo;
    double overdraw = 0;
};

const Field& field() {
    static Field f = [] {
        Field d;
        uint32_t state = 777u;
        auto next = [&state]() {
            state = state * 1664525u + 1013904223u;
            return float(state >> 8) / float(1u << 24);
        };
        const double tan_half = std::tan(kFov / 2.0), aspect = double(kWidth) / kHeight;
        for (uint32_t i = 0; i < kParticles; ++i) {
            const float depth = 4.5f + 4.5f * next();
            d.x.push_back((2.0f * next() - 1.0f) * float(depth * tan_half * aspect));
            d.y.push_back((2.0f * next() - 1.0f) * float(depth * tan_half));
            d.z.push_back(-depth);
            d.radius.push_back(0.8f + 0.4f * next());
            d.extinction.push_back(0.25f + 0.15f * next());
            d.albedo.push_back(0.5f + 0.4f * next());
            const double rx = d.radius.back() / (depth * tan_half * aspect), ry = d.radius.back() / (depth * tan_half);
            d.overdraw += 3.14159265 * rx * ry / 4.0;
        }
        return d;
    }();
    return f;
}

struct Backend {
    std::unique_ptr<opal::hosts::Host> host;
    opal_context context = nullptr;
    opal_backend backend = nullptr;
    opal_particle_renderer renderer = nullptr;
};

Backend* backend_for(opal_backend_type type) {
    static std::map<int, Backend> backends;
    Backend& b = backends[type];
    if (b.host) return b.renderer ? &b : nullptr;
    std::string error;
    b.host = type == OPAL_BACKEND_TYPE_GL ? opal::hosts::create_gl_host(&error) : opal::hosts::create_vulkan_host(&error);
    if (!b.host) return nullptr;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    if (opal_context_create(&desc, &b.context) != OPAL_OK || b.host->create_backend(b.context, &b.backend) != OPAL_OK ||
        !b.host->create_targets(kWidth, kHeight, opal::hosts::ColorFormat::RGBA8, opal::hosts::DepthFormat::Depth32F))
        return nullptr;
    opal_particle_renderer_desc renderer = {};
    renderer.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(renderer), nullptr};
    if (opal_particle_renderer_create(b.backend, &renderer, &b.renderer) != OPAL_OK) b.renderer = nullptr;
    return b.renderer ? &b : nullptr;
}

void frame(benchmark::State& state, opal_backend_type type, uint32_t mode, uint32_t divisor, uint32_t count = kParticles) {
    Backend* b = backend_for(type);
    if (!b) {
        state.SkipWithError("no host/backend/renderer for this API");
        return;
    }
    const Field& f = field();
    opal_particle_draw_desc desc;
    opal_particle_draw_desc_defaults(&desc);
    desc.count = count;
    desc.billboard_mode = mode;
    desc.position_x = f.x.data();
    desc.position_y = f.y.data();
    desc.position_z = f.z.data();
    desc.radius = f.radius.data();
    desc.extinction = f.extinction.data();
    desc.albedo = f.albedo.data();
    const float light[3] = {0.3f, 0.8f, 0.52f}, irradiance[3] = {2.0f, 1.8f, 1.5f}, ambient[3] = {0.3f, 0.35f, 0.45f};
    std::memcpy(desc.light_direction, light, sizeof(light));
    std::memcpy(desc.light_irradiance, irradiance, sizeof(irradiance));
    std::memcpy(desc.ambient_radiance, ambient, sizeof(ambient));
    desc.resolution_divisor = divisor;
    const bool zero_to_one = type == OPAL_BACKEND_TYPE_VULKAN;
    const opal::core::Mat4 projection =
        opal::core::mat4_perspective(kFov, float(kWidth) / kHeight, 0.5f, 40.0f, zero_to_one, false, false);
    const float clear[4] = {0.2f, 0.3f, 0.4f, 1.0f};
    for (auto _ : state) {
        if (!b->host->clear_targets(clear, 1.0f)) state.SkipWithError("host clear failed");
        opal_frame_desc frame_desc;
        opal_frame_desc_defaults(&frame_desc);
        frame_desc.header.next = b->host->begin_frame();
        std::memcpy(frame_desc.projection, projection.m, sizeof(frame_desc.projection));
        frame_desc.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
        if (opal_particle_renderer_render(b->renderer, &frame_desc, &desc) != OPAL_OK)
            state.SkipWithError(opal_get_last_error_message());
        if (!b->host->end_frame()) state.SkipWithError("host end_frame failed");
    }
    state.counters["overdraw"] = f.overdraw;
}

constexpr uint32_t kSpherical = OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, kPlanar = OPAL_PARTICLE_BILLBOARD_MODE_PLANAR;
void BM_GlParticlesFull(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kSpherical, 1); }
void BM_GlParticlesHalf(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kSpherical, 2); }
void BM_GlParticlesQuarter(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kSpherical, 4); }
void BM_GlParticlesFullPlanar(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kPlanar, 1); }
void BM_VulkanParticlesFull(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kSpherical, 1); }
void BM_VulkanParticlesHalf(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kSpherical, 2); }
void BM_VulkanParticlesQuarter(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kSpherical, 4); }
void BM_VulkanParticlesFullPlanar(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kPlanar, 1); }
// The fixed cost of each path: one particle (the host's clear and end_frame, and at reduced
// resolution the depth downsample and the full-screen composite).
void BM_GlOneParticleFull(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kSpherical, 1, 1); }
void BM_GlOneParticleHalf(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_GL, kSpherical, 2, 1); }
void BM_VulkanOneParticleFull(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kSpherical, 1, 1); }
void BM_VulkanOneParticleHalf(benchmark::State& s) { frame(s, OPAL_BACKEND_TYPE_VULKAN, kSpherical, 2, 1); }
BENCHMARK(BM_GlParticlesFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlParticlesHalf)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlParticlesQuarter)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlParticlesFullPlanar)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanParticlesFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanParticlesHalf)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanParticlesQuarter)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanParticlesFullPlanar)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlOneParticleFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlOneParticleHalf)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanOneParticleFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VulkanOneParticleHalf)->Unit(benchmark::kMillisecond)->UseRealTime();

class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        // With --benchmark_repetitions the ratios use the medians; otherwise the single runs.
        for (const Run& run : runs) {
            if (run.error_occurred) continue;
            const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
            const std::string& name = run.run_name.function_name;
            if (median) {
                seconds_[name] = run.GetAdjustedRealTime();
                from_median_[name] = true;
            } else if (run.run_type == Run::RT_Iteration && run.iterations > 0 && !from_median_[name]) {
                seconds_[name] = run.GetAdjustedRealTime();
            }
        }
    }
    void Finalize() override {
        ConsoleReporter::Finalize();
        for (const char* api : {"Gl", "Vulkan"}) {
            const std::string p = std::string("BM_") + api + "Particles";
            print_ratio(p + "Half", p + "Full");
            print_ratio(p + "Quarter", p + "Full");
            print_ratio(p + "Full", p + "FullPlanar");
            const std::string one = std::string("BM_") + api + "OneParticle";
            print_ratio(one + "Half", one + "Full");
        }
    }

private:
    void print_ratio(const std::string& measured, const std::string& baseline) {
        auto m = seconds_.find(measured), b = seconds_.find(baseline);
        if (m == seconds_.end() || b == seconds_.end()) return;
        std::printf("ratio %s / %s = %.3f\n", measured.c_str(), baseline.c_str(), m->second / b->second);
    }
    std::map<std::string, double> seconds_;  // in the runs' time unit (ms)
    std::map<std::string, bool> from_median_;
};

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
