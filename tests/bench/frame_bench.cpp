// Frame cost of Opal on each backend, as ratios to baselines measured in this process:
// - one opal_test_scene_render (lit mesh, 640x400, clear) in a host frame against the same host
//   frame with only the host's own clear;
// - on GL, the same render with the GL state save/restore against a backend created with
//   skip_state_restore = 1 (the price of leaving the host's state untouched);
// - a frame of three calls (PRT lighting, particles at 1/2 resolution with heat, the heat
//   shimmer) as three one-call frames against the same calls inside one opal_frame_begin /
//   opal_frame_end scope, with the GL state queries (glGet*, glIsEnabled*) and the Vulkan
//   pipeline barriers Opal issues per frame counted through the loader it is given.
// Run:
//   build/release/tests/bench/opal_frame_bench
// Ratios are printed after the Google Benchmark table; no timing is asserted anywhere.
#include "bench_ratio.h"
#include "core/math.h"
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_particles.h>
#include <opal/opal_prt.h>
#include <opal/opal_vulkan.h>

#include <GL/glcorearb.h>
#include <vulkan/vulkan_core.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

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


// ---- three calls: one-call frames against one frame scope ----------------------------------

// Calls through the loader Opal was given: state queries (GL) and pipeline barriers (Vulkan).
uint64_t g_state_queries = 0;
uint64_t g_barriers = 0;

#define OPAL_COUNTED_GL(X)                                                                  \
    X(glGetIntegerv, PFNGLGETINTEGERVPROC, (GLenum p, GLint* v), (p, v), void)               \
    X(glGetFloatv, PFNGLGETFLOATVPROC, (GLenum p, GLfloat* v), (p, v), void)                 \
    X(glGetDoublev, PFNGLGETDOUBLEVPROC, (GLenum p, GLdouble* v), (p, v), void)              \
    X(glGetIntegeri_v, PFNGLGETINTEGERI_VPROC, (GLenum p, GLuint i, GLint* v), (p, i, v), void) \
    X(glGetInteger64i_v, PFNGLGETINTEGER64I_VPROC, (GLenum p, GLuint i, GLint64* v), (p, i, v), void) \
    X(glGetFloati_v, PFNGLGETFLOATI_VPROC, (GLenum p, GLuint i, GLfloat* v), (p, i, v), void) \
    X(glGetDoublei_v, PFNGLGETDOUBLEI_VPROC, (GLenum p, GLuint i, GLdouble* v), (p, i, v), void) \
    X(glGetBooleani_v, PFNGLGETBOOLEANI_VPROC, (GLenum p, GLuint i, GLboolean* v), (p, i, v), void) \
    X(glIsEnabled, PFNGLISENABLEDPROC, (GLenum c), (c), GLboolean)                            \
    X(glIsEnabledi, PFNGLISENABLEDIPROC, (GLenum c, GLuint i), (c, i), GLboolean)

#define OPAL_DECLARE_COUNTED(name, type, params, args, ret) \
    type real_##name = nullptr;                               \
    ret APIENTRY counted_##name params {                     \
        ++g_state_queries;                                    \
        return real_##name args;                              \
    }
OPAL_COUNTED_GL(OPAL_DECLARE_COUNTED)
#undef OPAL_DECLARE_COUNTED

opal_gl_backend_desc g_gl_desc;  // the host's loader, wrapped by counting_gl_loader

void* counting_gl_loader(const char* name, void* user) {
    void* real = g_gl_desc.get_proc_address(name, user);
#define OPAL_WRAP_COUNTED(fn, type, params, args, ret)      \
    if (std::strcmp(name, #fn) == 0) {                        \
        real_##fn = reinterpret_cast<type>(real);             \
        return real ? reinterpret_cast<void*>(&counted_##fn) : nullptr; \
    }
    OPAL_COUNTED_GL(OPAL_WRAP_COUNTED)
#undef OPAL_WRAP_COUNTED
    return real;
}

PFN_vkGetInstanceProcAddr g_real_gipa = nullptr;
PFN_vkGetDeviceProcAddr g_real_gdpa = nullptr;
PFN_vkCmdPipelineBarrier g_real_barrier = nullptr;
PFN_vkCmdPipelineBarrier2 g_real_barrier2 = nullptr;

VKAPI_ATTR void VKAPI_CALL counted_barrier(VkCommandBuffer cb, VkPipelineStageFlags src, VkPipelineStageFlags dst,
                                           VkDependencyFlags flags, uint32_t mc, const VkMemoryBarrier* m, uint32_t bc,
                                           const VkBufferMemoryBarrier* b, uint32_t ic, const VkImageMemoryBarrier* i) {
    ++g_barriers;
    g_real_barrier(cb, src, dst, flags, mc, m, bc, b, ic, i);
}
VKAPI_ATTR void VKAPI_CALL counted_barrier2(VkCommandBuffer cb, const VkDependencyInfo* info) {
    ++g_barriers;
    g_real_barrier2(cb, info);
}
VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_gdpa(VkDevice device, const char* name) {
    PFN_vkVoidFunction real = g_real_gdpa(device, name);
    if (real && std::strcmp(name, "vkCmdPipelineBarrier") == 0) {
        g_real_barrier = reinterpret_cast<PFN_vkCmdPipelineBarrier>(real);
        return reinterpret_cast<PFN_vkVoidFunction>(&counted_barrier);
    }
    if (real && std::strcmp(name, "vkCmdPipelineBarrier2") == 0) {
        g_real_barrier2 = reinterpret_cast<PFN_vkCmdPipelineBarrier2>(real);
        return reinterpret_cast<PFN_vkVoidFunction>(&counted_barrier2);
    }
    return real;
}
VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_gipa(VkInstance instance, const char* name) {
    PFN_vkVoidFunction real = g_real_gipa(instance, name);
    if (real && std::strcmp(name, "vkGetDeviceProcAddr") == 0) {
        g_real_gdpa = reinterpret_cast<PFN_vkGetDeviceProcAddr>(real);
        return reinterpret_cast<PFN_vkVoidFunction>(&counting_gdpa);
    }
    return real;
}

// A backend on the API's host with the counting loader, a PRT fan and a particle renderer.
struct ThreeCalls {
    std::unique_ptr<opal::hosts::Host> host;
    opal_context context = nullptr;
    opal_backend backend = nullptr;
    opal_prt_lighting lighting = nullptr;
    opal_particle_renderer renderer = nullptr;
    std::vector<float> positions, transfer, x, y, z, radius, extinction, albedo, temperature;
    std::vector<uint32_t> indices;
};

ThreeCalls* three_calls_for(opal_backend_type type) {
    static std::map<int, ThreeCalls> all;
    ThreeCalls& c = all[type];
    if (c.host) return c.renderer ? &c : nullptr;
    std::string error;
    c.host = type == OPAL_BACKEND_TYPE_GL ? opal::hosts::create_gl_host(&error) : opal::hosts::create_vulkan_host(&error);
    if (!c.host) return nullptr;
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    if (opal_context_create(&desc, &c.context) != OPAL_OK) return nullptr;
    if (type == OPAL_BACKEND_TYPE_GL) {
        if (!opal::hosts::gl_host_backend_desc(*c.host, &g_gl_desc)) return nullptr;
        opal_gl_backend_desc counted = g_gl_desc;
        counted.get_proc_address = &counting_gl_loader;
        if (opal_backend_create_gl(c.context, &counted, &c.backend) != OPAL_OK) return nullptr;
    } else {
        opal_vulkan_backend_desc vk;
        if (!opal::hosts::vulkan_host_backend_desc(*c.host, &vk)) return nullptr;
        g_real_gipa = vk.get_instance_proc_addr;
        vk.get_instance_proc_addr = &counting_gipa;
        if (opal_backend_create_vulkan(c.context, &vk, &c.backend) != OPAL_OK) return nullptr;
    }
    if (!c.host->create_targets(kWidth, kHeight, opal::hosts::ColorFormat::RGBA16F, opal::hosts::DepthFormat::Depth32F))
        return nullptr;
    // A fan of 64 triangles with order-2 mono transfer in front of the camera.
    const uint32_t ring = 64;
    c.positions = {0.0f, 0.35f, 0.0f};
    for (uint32_t i = 0; i < ring; ++i) {
        const float a = 6.2831853f * float(i) / float(ring);
        c.positions.insert(c.positions.end(), {1.2f * std::cos(a), 0.35f + 0.9f * std::sin(a), -0.3f});
    }
    for (uint32_t i = 0; i < ring; ++i) c.indices.insert(c.indices.end(), {0u, 1 + i, 1 + (i + 1) % ring});
    for (uint32_t v = 0; v <= ring; ++v) c.transfer.insert(c.transfer.end(), {0.6f, 0.1f, 0.2f, 0.05f});
    opal_prt_lighting_desc prt = {};
    prt.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(prt), nullptr};
    prt.positions = c.positions.data();
    prt.indices = c.indices.data();
    prt.transfer = c.transfer.data();
    prt.transfer_count = c.transfer.size();
    prt.vertex_count = ring + 1;
    prt.triangle_count = ring;
    prt.order = 2;
    prt.channels = 1;
    const float light[12] = {1.0f, 0.9f, 0.8f, 0.2f, 0.1f, 0.0f, 0.3f, 0.3f, 0.2f, 0.1f, 0.2f, 0.4f};
    if (opal_prt_lighting_create(c.backend, &prt, &c.lighting) != OPAL_OK ||
        opal_prt_lighting_set_sh(c.lighting, 2, light, 12) != OPAL_OK)
        return nullptr;
    for (int i = 0; i < 64; ++i) {
        c.x.push_back(-1.0f + 0.03f * float(i));
        c.y.push_back(0.3f + 0.4f * std::sin(0.7f * float(i)));
        c.z.push_back(0.2f * std::cos(1.3f * float(i)));
        c.radius.push_back(0.25f);
        c.extinction.push_back(1.5f);
        c.albedo.push_back(0.3f);
        c.temperature.push_back(1500.0f + 20.0f * float(i));
    }
    opal_particle_renderer_desc rd = {};
    rd.header = {OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC, sizeof(rd), nullptr};
    if (opal_particle_renderer_create(c.backend, &rd, &c.renderer) != OPAL_OK) return nullptr;
    return &c;
}

void three_calls(benchmark::State& state, opal_backend_type type, bool scoped) {
    ThreeCalls* c = three_calls_for(type);
    if (!c) {
        state.SkipWithError("no host/backend for this API");
        return;
    }
    opal_prt_render_desc prt;
    opal_prt_render_desc_defaults(&prt);
    opal_particle_draw_desc draw;
    opal_particle_draw_desc_defaults(&draw);
    draw.count = uint32_t(c->x.size());
    draw.kind = OPAL_PARTICLE_KIND_FIRE;
    draw.billboard_mode = OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL;
    draw.position_x = c->x.data();
    draw.position_y = c->y.data();
    draw.position_z = c->z.data();
    draw.radius = c->radius.data();
    draw.extinction = c->extinction.data();
    draw.albedo = c->albedo.data();
    draw.temperature = c->temperature.data();
    draw.emission_scale = 1.0f;
    draw.heat_weight = 1.0f;
    draw.resolution_divisor = 2;
    opal_particle_heat_shimmer_desc shimmer;
    opal_particle_heat_shimmer_desc_defaults(&shimmer);
    const uint64_t queries_before = g_state_queries, barriers_before = g_barriers;
    uint64_t frames = 0;
    for (auto _ : state) {
        const void* targets = c->host->begin_frame();
        const opal_frame_desc frame = camera_frame(type, targets);
        // Without a scope, each later Vulkan call starts where the previous one left the images.
        opal_vulkan_frame_targets chained = {};
        opal_frame_desc later = frame;
        if (type == OPAL_BACKEND_TYPE_VULKAN) {
            chained = *static_cast<const opal_vulkan_frame_targets*>(targets);
            chained.color.layout_before = chained.color.layout_after;
            chained.depth.layout_before = chained.depth.layout_after;
            later.header.next = scoped ? nullptr : &chained;
        } else if (scoped) {
            later.header.next = nullptr;
        }
        bool ok = !scoped || opal_frame_begin(c->backend, &frame) == OPAL_OK;
        ok = ok && opal_prt_lighting_render(c->lighting, &frame, &prt) == OPAL_OK;
        ok = ok && opal_particle_renderer_render(c->renderer, &later, &draw) == OPAL_OK;
        ok = ok && opal_particle_renderer_apply_heat_shimmer(c->renderer, &later, &shimmer) == OPAL_OK;
        ok = ok && (!scoped || opal_frame_end(c->backend) == OPAL_OK);
        if (!ok) state.SkipWithError(opal_get_last_error_message());
        if (!c->host->end_frame()) state.SkipWithError("host end_frame failed");
        ++frames;
    }
    if (frames) {
        state.counters["gl_state_queries_per_frame"] = double(g_state_queries - queries_before) / double(frames);
        state.counters["vk_barriers_per_frame"] = double(g_barriers - barriers_before) / double(frames);
    }
}

void BM_GlThreeCallsPerCall(benchmark::State& state) { three_calls(state, OPAL_BACKEND_TYPE_GL, false); }
void BM_GlThreeCallsScoped(benchmark::State& state) { three_calls(state, OPAL_BACKEND_TYPE_GL, true); }
void BM_VulkanThreeCallsPerCall(benchmark::State& state) { three_calls(state, OPAL_BACKEND_TYPE_VULKAN, false); }
void BM_VulkanThreeCallsScoped(benchmark::State& state) { three_calls(state, OPAL_BACKEND_TYPE_VULKAN, true); }
BENCHMARK(BM_GlThreeCallsPerCall)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlThreeCallsScoped)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanThreeCallsPerCall)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VulkanThreeCallsScoped)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
    return opal::bench::run_with_ratios(argc, argv,
                                        {{"BM_GlTestSceneFrame", "BM_GlHostClearFrame", false},
                                         {"BM_GlTestSceneFrame", "BM_GlTestSceneFrameSkipRestore", false},
                                         {"BM_VulkanTestSceneFrame", "BM_VulkanHostClearFrame", false},
                                         {"BM_GlThreeCallsScoped", "BM_GlThreeCallsPerCall", false},
                                         {"BM_VulkanThreeCallsScoped", "BM_VulkanThreeCallsPerCall", false}});
}
