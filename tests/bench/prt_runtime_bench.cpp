// Frame cost of the PrtLighting runtime on each backend at 640x480, as ratios to the
// integration test-scene frame (opal_test_scene_render, lit mesh) measured in the same run:
// - diffuse PRT of a ~100k-vertex sphere (201 x 501 vertices, 200k triangles) at order 5,
//   monochrome and RGB transfer (T . l per vertex in the vertex stage);
// - glossy PRT of the same mesh from CPCA-compressed matrices (order 5 in and out, 256 clusters,
//   8 PCA vectors; synthetic values): per frame 256 x 9 cluster products on the CPU, uploaded,
//   and per vertex a 9-term weighted sum evaluated in the reflected view direction;
// - each frame is the host's clear, one Opal draw and the host's end_frame (which waits for
//   the GPU), the baseline the same with opal_test_scene_render.
// The transfer is the analytic unshadowed one, T_lm = (A_l / pi) y_lm(n) (its values do not
// change the cost). Run:
//   build/release/tests/bench/opal_prt_runtime_bench
// Ratios are printed after the Google Benchmark table; no timing is asserted anywhere.
#include "core/math.h"
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_prt.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr uint32_t kWidth = 640, kHeight = 480;
constexpr uint32_t kRings = 200, kSegments = 500;
constexpr uint32_t kOrder = 5;
constexpr double kPi = 3.14159265358979323846;

struct Mesh {
    std::vector<float> positions, normals, mono, rgb;
    std::vector<uint32_t> indices;
    uint32_t vertex_count = 0;
};

const Mesh& sphere() {
    static Mesh mesh = [] {
        Mesh m;
        const uint32_t n = kOrder * kOrder;
        const double band[6] = {kPi, 2 * kPi / 3, kPi / 4, 0, -kPi / 24, 0};
        float y[36];
        for (uint32_t r = 0; r <= kRings; ++r)
            for (uint32_t s = 0; s <= kSegments; ++s) {
                const double theta = kPi * r / kRings, phi = 2 * kPi * s / kSegments;
                const float normal[3] = {float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                         float(std::sin(theta) * std::sin(phi))};
                for (int k = 0; k < 3; ++k) m.positions.push_back(0.9f * normal[k]);
                m.normals.insert(m.normals.end(), normal, normal + 3);
                opal_sh_evaluate(kOrder, normal, y, 36);
                for (uint32_t i = 0; i < n; ++i) {
                    const int l = int(std::sqrt(double(i)));
                    m.mono.push_back(float(band[l] / kPi * y[i]));
                }
            }
        m.vertex_count = (kRings + 1) * (kSegments + 1);
        for (uint32_t v = 0; v < m.vertex_count; ++v)
            for (int c = 0; c < 3; ++c)
                m.rgb.insert(m.rgb.end(), m.mono.begin() + size_t(v) * n, m.mono.begin() + size_t(v + 1) * n);
        for (uint32_t r = 0; r < kRings; ++r)
            for (uint32_t s = 0; s < kSegments; ++s) {
                const uint32_t a = r * (kSegments + 1) + s, b = a + kSegments + 1;
                const uint32_t quad[6] = {a, a + 1, b, a + 1, b + 1, b};
                m.indices.insert(m.indices.end(), quad, quad + 6);
            }
        return m;
    }();
    return mesh;
}

struct Backend {
    std::unique_ptr<opal::hosts::Host> host;
    opal_context context = nullptr;
    opal_backend backend = nullptr;
    opal_prt_lighting mono = nullptr;
    opal_prt_lighting rgb = nullptr;
    opal_prt_lighting glossy = nullptr;
};

constexpr uint32_t kClusters = 256, kPca = 8;

// Synthetic CPCA data of the glossy transfer (the cost does not depend on the values).
struct GlossyData {
    std::vector<float> means, bases, weights;
    std::vector<uint32_t> ids;
};

const GlossyData& glossy_data() {
    static GlossyData g = [] {
        GlossyData d;
        const uint32_t dimension = kOrder * kOrder * kOrder * kOrder, vertices = sphere().vertex_count;
        uint64_t state = 12345;
        const auto next = [&state] {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            return float((state >> 40) & 0xFFFF) / 65536.0f - 0.5f;
        };
        d.means.resize(size_t(kClusters) * dimension);
        for (float& x : d.means) x = 0.02f * next();
        d.bases.resize(size_t(kClusters) * kPca * dimension);
        for (float& x : d.bases) x = 0.04f * next();
        d.weights.resize(size_t(vertices) * kPca);
        for (float& x : d.weights) x = next();
        d.ids.resize(vertices);
        for (uint32_t v = 0; v < vertices; ++v) d.ids[v] = (v / 64) % kClusters;
        return d;
    }();
    return g;
}

opal_prt_lighting make_glossy_lighting(opal_backend backend) {
    const Mesh& mesh = sphere();
    const GlossyData& g = glossy_data();
    const opal_prt_cpca_view view = {kOrder * kOrder * kOrder * kOrder, kClusters, kPca, mesh.vertex_count,
                                     g.means.data(), g.bases.data(), g.ids.data(), g.weights.data()};
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.normals = mesh.normals.data();
    desc.indices = mesh.indices.data();
    desc.vertex_count = mesh.vertex_count;
    desc.triangle_count = uint32_t(mesh.indices.size() / 3);
    desc.order = kOrder;
    desc.glossy = &view;
    desc.glossy_order = kOrder;
    desc.glossy_channels = 1;
    opal_prt_lighting lighting = nullptr;
    if (opal_prt_lighting_create(backend, &desc, &lighting) != OPAL_OK) return nullptr;
    const float up[3] = {0.2f, 1.0f, 0.3f}, sky[3] = {1.2f, 1.0f, 0.8f}, ground[3] = {0.1f, 0.2f, 0.1f};
    float light[3 * kOrder * kOrder];
    opal_sh_project_hemisphere(kOrder, up, sky, ground, light, 3 * kOrder * kOrder);
    opal_prt_lighting_set_sh(lighting, kOrder, light, 3 * kOrder * kOrder);
    return lighting;
}

opal_prt_lighting make_lighting(opal_backend backend, uint32_t channels) {
    const Mesh& mesh = sphere();
    const std::vector<float>& transfer = channels == 1 ? mesh.mono : mesh.rgb;
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.indices = mesh.indices.data();
    desc.transfer = transfer.data();
    desc.transfer_count = transfer.size();
    desc.vertex_count = mesh.vertex_count;
    desc.triangle_count = uint32_t(mesh.indices.size() / 3);
    desc.order = kOrder;
    desc.channels = channels;
    opal_prt_lighting lighting = nullptr;
    if (opal_prt_lighting_create(backend, &desc, &lighting) != OPAL_OK) return nullptr;
    const float up[3] = {0.2f, 1.0f, 0.3f}, sky[3] = {1.2f, 1.0f, 0.8f}, ground[3] = {0.1f, 0.2f, 0.1f};
    float light[3 * kOrder * kOrder];
    opal_sh_project_hemisphere(kOrder, up, sky, ground, light, 3 * kOrder * kOrder);
    opal_prt_lighting_set_sh(lighting, kOrder, light, 3 * kOrder * kOrder);
    return lighting;
}

// One host, backend and pair of lightings per API for the whole run (creation is not measured).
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
        !b.host->create_targets(kWidth, kHeight, opal::hosts::ColorFormat::RGBA8, opal::hosts::DepthFormat::Depth32F)) {
        b.backend = nullptr;
        return nullptr;
    }
    b.mono = make_lighting(b.backend, 1);
    b.rgb = make_lighting(b.backend, 3);
    b.glossy = make_glossy_lighting(b.backend);
    return &b;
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

enum class Work { TestScene, PrtMono, PrtRgb, PrtGlossy };

void frame(benchmark::State& state, opal_backend_type type, Work work) {
    Backend* b = backend_for(type);
    opal_prt_lighting lighting = !b                     ? nullptr
                                 : work == Work::PrtMono   ? b->mono
                                 : work == Work::PrtGlossy ? b->glossy
                                                           : b->rgb;
    if (!b || (work != Work::TestScene && !lighting)) {
        state.SkipWithError("no host/backend/lighting for this API");
        return;
    }
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    opal_prt_render_desc render;
    opal_prt_render_desc_defaults(&render);
    const float clear[4] = {0.1f, 0.2f, 0.3f, 1.0f};
    float angle = 0;
    for (auto _ : state) {
        // A new object rotation every frame: the CPU light rotation is part of the cost.
        angle += 0.01f;
        render.model[0] = std::cos(angle), render.model[2] = -std::sin(angle);
        render.model[8] = std::sin(angle), render.model[10] = std::cos(angle);
        if (!b->host->clear_targets(clear, 1.0f)) state.SkipWithError("host clear failed");
        const void* targets = b->host->begin_frame();
        const opal_frame_desc f = camera_frame(type, targets);
        const opal_result result = work == Work::TestScene ? opal_test_scene_render(b->backend, &f, &scene)
                                                           : opal_prt_lighting_render(lighting, &f, &render);
        if (result != OPAL_OK) state.SkipWithError(opal_get_last_error_message());
        if (!b->host->end_frame()) state.SkipWithError("host end_frame failed");
    }
    state.counters["vertices"] = work == Work::TestScene ? 0 : double(sphere().vertex_count);
}

void BM_GlTestSceneFrame640(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_GL, Work::TestScene); }
void BM_GlPrtDiffuseMonoFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_GL, Work::PrtMono); }
void BM_GlPrtDiffuseRgbFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_GL, Work::PrtRgb); }
void BM_GlPrtGlossyCpcaFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_GL, Work::PrtGlossy); }
void BM_VulkanPrtGlossyCpcaFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::PrtGlossy); }
void BM_VulkanTestSceneFrame640(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::TestScene); }
void BM_VulkanPrtDiffuseMonoFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::PrtMono); }
void BM_VulkanPrtDiffuseRgbFrame(benchmark::State& state) { frame(state, OPAL_BACKEND_TYPE_VULKAN, Work::PrtRgb); }
BENCHMARK(BM_GlTestSceneFrame640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlPrtDiffuseMonoFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlPrtDiffuseRgbFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlPrtGlossyCpcaFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanTestSceneFrame640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanPrtDiffuseMonoFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanPrtDiffuseRgbFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanPrtGlossyCpcaFrame)->Unit(benchmark::kMillisecond);

class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& run : runs)
            if (!run.error_occurred && run.iterations > 0)
                seconds_[run.benchmark_name()] = run.real_accumulated_time / double(run.iterations);
    }
    void Finalize() override {
        ConsoleReporter::Finalize();
        print_ratio("BM_GlPrtDiffuseMonoFrame", "BM_GlTestSceneFrame640");
        print_ratio("BM_GlPrtDiffuseRgbFrame", "BM_GlTestSceneFrame640");
        print_ratio("BM_GlPrtGlossyCpcaFrame", "BM_GlTestSceneFrame640");
        print_ratio("BM_VulkanPrtDiffuseMonoFrame", "BM_VulkanTestSceneFrame640");
        print_ratio("BM_VulkanPrtDiffuseRgbFrame", "BM_VulkanTestSceneFrame640");
        print_ratio("BM_VulkanPrtGlossyCpcaFrame", "BM_VulkanTestSceneFrame640");
    }

private:
    void print_ratio(const std::string& measured, const std::string& baseline) {
        auto m = seconds_.find(measured), b = seconds_.find(baseline);
        if (m == seconds_.end() || b == seconds_.end()) return;
        std::printf("ratio %s / %s = %.2f\n", measured.c_str(), baseline.c_str(), m->second / b->second);
    }
    std::map<std::string, double> seconds_;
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
