// Frame cost of Opal on each backend, as ratios to baselines measured in this process:
// - one opal_test_scene_render (lit mesh, 640x400, clear) in a host frame against the same host
//   frame with only the host's own clear;
// - on GL, the same render with the GL state save/restore against a backend created with
//   skip_state_restore = 1 (the price of leaving the host's state untouched).
// Run:
//   build/release/tests/bench/opal_frame_bench
// Ratios are printed after the Google Benchmark table; no timing is asserted anywhere.
#include "bench_ratio.h"
#include "core/math.h"
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>

namespace {

constexpr uint32_t kWidth = 640, kHeight = 400;

struct Backend {
    std::unique_ptr<opal::hosts::Host> host;
    opal_context context = nullptr;
    opal_backend backend = nullptr;
    opal_backend backend_without_restore = nullptr;  // GL only
};

// One host and backend per API for the whole run (creation is not what is measured).
Backend* backend_for(opal_backend_type type) {
    static std::map<int, Backend> backends;
    Backend& b = backends[type];
    if (b.host) return b.backend ? &b : nullptr;
    std::string error;
    b.host = type == OPAL_BACKEND_TYPE_GL ? opal::hosts::create_gl_host(&error) : opal::hosts::create_vulkan_host(&error);
    if (!b.host) return nullptr;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    if (opal_context_create(&desc, &b.context) != OPAL_OK || b.host->create_backend(b.context, &b.backend) != OPAL_OK ||
        !b.host->create_targets(kWidth, kHeight, opal::hosts::ColorFormat::RGBA8, opal::hosts::DepthFormat::Depth32F))
        b.backend = nullptr;
    opal_gl_backend_desc gl_desc;
    if (b.backend && type == OPAL_BACKEND_TYPE_GL && opal::hosts::gl_host_backend_desc(*b.host, &gl_desc)) {
        gl_desc.skip_state_restore = 1;
        if (opal_backend_create_gl(b.context, &gl_desc, &b.backend_without_restore) != OPAL_OK)
            b.backend_without_restore = nullptr;
    }
    return b.backend ? &b : nullptr;
}

opal_frame_desc camera_frame(opal_backend_type type, const void* targets) {
    const bool zero_to_one = type == OPAL_BACKEND_TYPE_VULKAN;
    const float eye[3] = {2.2f, 2.0f, 3.4f}, target[3] = {0, 0.35f, 0}, up[3] = {0, 1, 0};
    const opal::core::Mat4 view = opal::core::mat4_look_at(eye, target, up);
    const opal::core::Mat4 projection =
        opal::core::mat4_perspective(0.8f, float(kWidth) / kHeight, 0.5f, 20.0f, zero_to_one, false, false);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    std::memcpy(frame.view, view.m, sizeof(frame.view));
    std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    return frame;
}

enum class Work { HostClear, Scene, SceneWithoutRestore };

void host_frame(benchmark::State& state, opal_backend_type type, Work work) {
    Backend* b = backend_for(type);
    opal_backend backend = b ? (work == Work::SceneWithoutRestore ? b->backend_without_restore : b->backend) : nullptr;
    if (!backend) {
        state.SkipWithError("no host/backend for this API");
        return;
    }
    const bool with_opal = work != Work::HostClear;
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    scene.clear = 1;
    const float clear[4] = {0.1f, 0.2f, 0.3f, 1.0f};
    for (auto _ : state) {
        if (!with_opal && !b->host->clear_targets(clear, 1.0f)) state.SkipWithError("host clear failed");
        const void* targets = b->host->begin_frame();
        if (with_opal) {
            const opal_frame_desc frame = camera_frame(type, targets);
            if (opal_test_scene_render(backend, &frame, &scene) != OPAL_OK) state.SkipWithError(opal_get_last_error_message());
        }
        if (!b->host->end_frame()) state.SkipWithError("host end_frame failed");
    }
}

void BM_GlHostClearFrame(benchmark::State& state) { host_frame(state, OPAL_BACKEND_TYPE_GL, Work::HostClear); }
void BM_GlTestSceneFrame(benchmark::State& state) { host_frame(state, OPAL_BACKEND_TYPE_GL, Work::Scene); }
void BM_GlTestSceneFrameSkipRestore(benchmark::State& state) {
    host_frame(state, OPAL_BACKEND_TYPE_GL, Work::SceneWithoutRestore);
}
void BM_VulkanHostClearFrame(benchmark::State& state) { host_frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::HostClear); }
void BM_VulkanTestSceneFrame(benchmark::State& state) { host_frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::Scene); }
BENCHMARK(BM_GlHostClearFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlTestSceneFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlTestSceneFrameSkipRestore)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanHostClearFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanTestSceneFrame)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
    return opal::bench::run_with_ratios(argc, argv,
                                        {{"BM_GlTestSceneFrame", "BM_GlHostClearFrame", false},
                                         {"BM_GlTestSceneFrame", "BM_GlTestSceneFrameSkipRestore", false},
                                         {"BM_VulkanTestSceneFrame", "BM_VulkanHostClearFrame", false}});
}
