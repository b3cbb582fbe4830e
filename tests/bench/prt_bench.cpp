// CPU cost of the PrtLighting module, as ratios to baselines measured in the same process:
// - SH projection of a 2048x1024 RGB float equirect map (order 3 and 5) against a streaming
//   read of the same bytes (the memory floor of any projection);
// - SH rotation of an RGB vector at order 5 and 6 (ns per rotation, no baseline);
// - a diffuse bake (interreflected, 1 bounce, 1024 rays per vertex) against raw Embree
//   occlusion rays: the same number of rays from the same vertices, same threads (target >= 0.7);
// - CPU relighting of a 409,600-vertex mesh at order 5 RGB against a streaming read of its
//   transfer (the memory floor; target >= 0.8), both on every hardware thread.
// Run:
//   build/release/tests/bench/opal_prt_bench
// The ratios are printed after the table as "efficiency X vs BASELINE = baseline time / X time".
// Nothing is asserted about time.
#include "bench_ratio.h"
#include "common/test_meshes.h"

#include <opal/opal_prt.h>

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

uint32_t hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

// Sums `count` floats with 8 independent lanes (vectorised, bandwidth-bound) on `threads` threads.
float stream_read(const float* data, size_t count, uint32_t threads) {
    std::vector<float> partial(threads, 0.0f);
    auto body = [&](uint32_t t) {
        const size_t first = count * t / threads, last = count * (t + 1) / threads;
        float lane[8] = {};
        size_t i = first;
        for (; i + 8 <= last; i += 8)
            for (int k = 0; k < 8; ++k) lane[k] += data[i + k];
        for (; i < last; ++i) lane[0] += data[i];
        float sum = 0.0f;
        for (float x : lane) sum += x;
        partial[t] = sum;
    };
    std::vector<std::thread> pool;
    for (uint32_t t = 1; t < threads; ++t) pool.emplace_back(body, t);
    body(0);
    for (auto& thread : pool) thread.join();
    float total = 0.0f;
    for (float x : partial) total += x;
    return total;
}

// ---- SH projection ---------------------------------------------------------------------------

constexpr uint32_t kMapWidth = 2048, kMapHeight = 1024;

const std::vector<float>& equirect_map() {
    static const std::vector<float> map = [] {
        std::vector<float> m(size_t(kMapWidth) * kMapHeight * 3);
        for (uint32_t row = 0; row < kMapHeight; ++row)
            for (uint32_t column = 0; column < kMapWidth; ++column)
                for (int c = 0; c < 3; ++c)
                    m[(size_t(row) * kMapWidth + column) * 3 + c] =
                        float(1.0 + 0.5 * std::sin(0.01 * column + c) * std::cos(0.02 * row));
        return m;
    }();
    return map;
}

void BM_EquirectStreamRead(benchmark::State& state) {
    const std::vector<float>& map = equirect_map();
    for (auto _ : state) benchmark::DoNotOptimize(stream_read(map.data(), map.size(), 1));
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(map.size() * sizeof(float)));
}

void BM_ShProjectEquirect(benchmark::State& state) {
    const std::vector<float>& map = equirect_map();
    opal_sh_equirect_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = map.data();
    desc.width = kMapWidth;
    desc.height = kMapHeight;
    desc.order = uint32_t(state.range(0));
    float out[3 * OPAL_SH_MAX_COEFFICIENTS];
    for (auto _ : state) {
        if (opal_sh_project_equirect(&desc, out, 3 * OPAL_SH_MAX_COEFFICIENTS) != OPAL_OK)
            state.SkipWithError(opal_get_last_error_message());
        benchmark::DoNotOptimize(out[0]);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(map.size() * sizeof(float)));
}

// ---- SH rotation -----------------------------------------------------------------------------

void BM_ShRotateRgb(benchmark::State& state) {
    const uint32_t order = uint32_t(state.range(0)), n = order * order;
    std::vector<float> in(3 * n), out(3 * n);
    for (uint32_t i = 0; i < 3 * n; ++i) in[i] = float(std::cos(0.7 * i));
    float angle = 0.1f;
    for (auto _ : state) {
        // A different rotation each time (about a tilted axis), so nothing can be cached.
        const double a = angle, c = std::cos(a), s = std::sin(a), k = 1.0 / std::sqrt(3.0);
        const double x = k, y = k, z = k, t = 1.0 - c;
        const float r[9] = {float(t * x * x + c),     float(t * x * y + s * z), float(t * x * z - s * y),
                            float(t * x * y - s * z), float(t * y * y + c),     float(t * y * z + s * x),
                            float(t * x * z + s * y), float(t * y * z - s * x), float(t * z * z + c)};
        if (opal_sh_rotate(order, r, 3, in.data(), out.data(), 3 * n) != OPAL_OK)
            state.SkipWithError(opal_get_last_error_message());
        benchmark::DoNotOptimize(out[0]);
        angle += 0.001f;
    }
}

// ---- bake throughput against raw Embree ------------------------------------------------------

constexpr uint32_t kBakeRays = 1024;

// A sphere resting above a ground plane: occlusion and interreflection both matter.
const opal::tools::TestMesh& bake_mesh() {
    static const opal::tools::TestMesh mesh = [] {
        const float center[3] = {0.0f, 1.05f, 0.0f};
        opal::tools::TestMesh m = opal::tools::icosphere(4, 1.0f, center);  // 2,562 vertices
        m.append(opal::tools::ground_plane(3.0f, 40, 0.0f));              // 1,681 vertices
        return m;
    }();
    return mesh;
}

void BM_BakeInterreflected1Bounce(benchmark::State& state) {
    const opal::tools::TestMesh& mesh = bake_mesh();
    opal_prt_bake_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    desc.header.size = sizeof(desc);
    desc.positions = mesh.positions.data();
    desc.normals = mesh.normals.data();
    desc.indices = mesh.indices.data();
    desc.vertex_count = mesh.vertex_count();
    desc.triangle_count = mesh.triangle_count();
    desc.order = 5;
    desc.mode = OPAL_PRT_BAKE_MODE_INTERREFLECTED;
    desc.rays_per_vertex = kBakeRays;
    desc.bounces = 1;
    desc.thread_count = hardware_threads();
    desc.channels = 1;
    std::vector<float> out(size_t(mesh.vertex_count()) * 25);
    for (auto _ : state)
        if (opal_prt_bake_diffuse(&desc, out.data(), out.size()) != OPAL_OK)
            state.SkipWithError(opal_get_last_error_message());
    state.SetItemsProcessed(int64_t(state.iterations()) * mesh.vertex_count() * kBakeRays);
    state.counters["rays/s"] = benchmark::Counter(double(state.iterations()) * mesh.vertex_count() * kBakeRays,
                                                  benchmark::Counter::kIsRate);
}

// The same number of occlusion rays as the bake casts (kBakeRays cosine-free uniform hemisphere
// directions per vertex, offset like the baker's), on the same threads, with nothing else done.
void BM_EmbreeOcclusionRays(benchmark::State& state) {
    const opal::tools::TestMesh& mesh = bake_mesh();
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene scene = rtcNewScene(device);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                               3 * sizeof(float), mesh.vertex_count());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                               3 * sizeof(uint32_t), mesh.triangle_count());
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    const uint32_t threads = hardware_threads(), vertices = mesh.vertex_count();
    const float bias = 2e-5f * 8.5f;  // the baker's 2e-5 x bounding-box diagonal (about 8.5 here)
    for (auto _ : state) {
        std::atomic<uint32_t> next{0}, escaped{0};
        auto work = [&] {
            RTCIntersectContext context;
            rtcInitIntersectContext(&context);
            uint64_t state_bits = 0x9E3779B97F4A7C15ull;
            uint32_t local = 0;
            for (;;) {
                const uint32_t v = next.fetch_add(1, std::memory_order_relaxed);
                if (v >= vertices) break;
                const float* p = &mesh.positions[3 * size_t(v)];
                const float* nrm = &mesh.normals[3 * size_t(v)];
                // An orthonormal frame about the normal.
                const float sign = std::copysign(1.0f, nrm[2]);
                const float a = -1.0f / (sign + nrm[2]), b = nrm[0] * nrm[1] * a;
                const float t1[3] = {1.0f + sign * nrm[0] * nrm[0] * a, sign * b, -sign * nrm[0]};
                const float t2[3] = {b, sign + nrm[1] * nrm[1] * a, -nrm[1]};
                for (uint32_t j = 0; j < kBakeRays; ++j) {
                    state_bits = state_bits * 6364136223846793005ull + 1442695040888963407ull;
                    const float u1 = float(state_bits >> 40) * (1.0f / 16777216.0f);
                    const float u2 = float((state_bits >> 16) & 0xFFFFFF) * (1.0f / 16777216.0f);
                    const float z = u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = float(2.0 * kPi) * u2;
                    const float lx = r * std::cos(phi), ly = r * std::sin(phi);
                    RTCRay ray{};
                    ray.org_x = p[0] + bias * nrm[0];
                    ray.org_y = p[1] + bias * nrm[1];
                    ray.org_z = p[2] + bias * nrm[2];
                    ray.dir_x = lx * t1[0] + ly * t2[0] + z * nrm[0];
                    ray.dir_y = lx * t1[1] + ly * t2[1] + z * nrm[1];
                    ray.dir_z = lx * t1[2] + ly * t2[2] + z * nrm[2];
                    ray.tnear = 0.0f;
                    ray.tfar = INFINITY;
                    ray.mask = 0xFFFFFFFFu;
                    rtcOccluded1(scene, &context, &ray);
                    local += ray.tfar >= 0.0f ? 1u : 0u;
                }
            }
            escaped.fetch_add(local);
        };
        std::vector<std::thread> pool;
        for (uint32_t t = 1; t < threads; ++t) pool.emplace_back(work);
        work();
        for (auto& thread : pool) thread.join();
        benchmark::DoNotOptimize(escaped.load());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * vertices * kBakeRays);
    state.counters["rays/s"] =
        benchmark::Counter(double(state.iterations()) * vertices * kBakeRays, benchmark::Counter::kIsRate);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
}

// ---- CPU relighting against the memory floor -------------------------------------------------

constexpr uint32_t kRelightVertices = 409600, kRelightOrder = 5, kRelightN = 25;

const std::vector<float>& relight_transfer() {
    static const std::vector<float> transfer = [] {
        std::vector<float> t(size_t(kRelightVertices) * 3 * kRelightN);
        for (size_t e = 0; e < t.size(); ++e) t[e] = float((e * 2654435761u) % 1000) * 1e-3f - 0.5f;
        return t;
    }();
    return transfer;
}

void BM_TransferStreamRead(benchmark::State& state) {
    const std::vector<float>& transfer = relight_transfer();
    for (auto _ : state) benchmark::DoNotOptimize(stream_read(transfer.data(), transfer.size(), hardware_threads()));
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(transfer.size() * sizeof(float)));
}

void BM_RelightVertices(benchmark::State& state) {
    const std::vector<float>& transfer = relight_transfer();
    std::vector<float> light(3 * kRelightN), out(3 * size_t(kRelightVertices));
    for (uint32_t i = 0; i < 3 * kRelightN; ++i) light[i] = float(std::sin(0.3 * i));
    for (auto _ : state) {
        if (opal_prt_relight_vertices(kRelightOrder, 3, transfer.data(), kRelightVertices, light.data(), nullptr,
                                      hardware_threads(), out.data(), out.size()) != OPAL_OK)
            state.SkipWithError(opal_get_last_error_message());
        benchmark::DoNotOptimize(out[0]);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(transfer.size() * sizeof(float)));
}

BENCHMARK(BM_EquirectStreamRead)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShProjectEquirect)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShRotateRgb)->Arg(5)->Arg(6);
BENCHMARK(BM_EmbreeOcclusionRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BakeInterreflected1Bounce)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TransferStreamRead)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RelightVertices)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    return opal::bench::run_with_ratios(
        argc, argv,
        {{"BM_ShProjectEquirect/3", "BM_EquirectStreamRead", true},
         {"BM_ShProjectEquirect/5", "BM_EquirectStreamRead", true},
         {"BM_BakeInterreflected1Bounce/real_time", "BM_EmbreeOcclusionRays/real_time", true},
         {"BM_RelightVertices/real_time", "BM_TransferStreamRead/real_time", true}});
}
