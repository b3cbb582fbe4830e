// opal-demo: renders the gallery headless through every available backend into
// out/gallery/*.png and prints each scene's time. Each module adds its scenes here.
#include "common/image.h"
#include "core/math.h"
#include "demo/particle_gallery.h"
#include "demo/prt_gallery.h"
#include "hosts/host.h"

#include <opal/opal.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>

using namespace opal;

namespace {

opal_frame_desc camera_frame(hosts::Host& host, const void* targets, float azimuth) {
    const bool zero_to_one = host.type() == OPAL_BACKEND_TYPE_VULKAN;
    const float eye[3] = {3.6f * std::sin(azimuth), 2.2f, 3.6f * std::cos(azimuth)};
    const float target[3] = {0.0f, 0.3f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    const core::Mat4 view = core::mat4_look_at(eye, target, up);
    const core::Mat4 projection = core::mat4_perspective(0.75f, float(host.width()) / float(host.height()), 0.3f,
                                                         30.0f, zero_to_one, false, false);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    std::memcpy(frame.view, view.m, sizeof(frame.view));
    std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
    frame.near_plane = 0.3f;
    frame.far_plane = 30.0f;
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    return frame;
}

bool render_scene(opal_backend backend, const opal_frame_desc& frame,
                  const opal_test_scene_desc& scene, std::string* error) {
    const opal_result result = opal_test_scene_render(backend, &frame, &scene);
    if (result != OPAL_OK) {
        *error = std::string("opal_test_scene_render: ") + opal_get_last_error_message();
        return false;
    }
    return true;
}

bool lit_mesh(hosts::Host& host, opal_backend backend, std::string* error) {
    const void* targets = host.begin_frame();
    if (!targets) return *error = host.error(), false;
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    scene.clear = 1;
    const float sky[4] = {0.16f, 0.22f, 0.32f, 1.0f}, clay[4] = {0.85f, 0.55f, 0.35f, 1.0f};
    std::memcpy(scene.clear_color, sky, sizeof(sky));
    std::memcpy(scene.base_color, clay, sizeof(clay));
    scene.ambient = 0.12f;
    if (!render_scene(backend, camera_frame(host, targets, 0.6f), scene, error)) return false;
    return host.end_frame() || (*error = host.error(), false);
}

bool host_depth(hosts::Host& host, opal_backend backend, std::string* error) {
    // The host fills its depth buffer with rippled terrain of its own; Opal's quad at distance
    // 5 shows only where the host's surface lies behind it.
    const bool zero_to_one = host.type() == OPAL_BACKEND_TYPE_VULKAN;
    const double n = 0.3, f = 30.0;
    std::vector<float> depth(size_t(host.width()) * host.height());
    for (uint32_t y = 0; y < host.height(); ++y)
        for (uint32_t x = 0; x < host.width(); ++x) {
            const double u = double(x) / host.width(), v = double(y) / host.height();
            const double distance = 5.0 + 1.2 * std::sin(u * 18.0) * std::cos(v * 11.0) + 1.5 * (v - 0.5);
            const double ndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * distance);  // GL [-1,1]
            const double ndc01 = f / (f - n) - f * n / ((f - n) * distance);           // [0,1]
            depth[size_t(y) * host.width() + x] = float(zero_to_one ? ndc01 : (ndc + 1.0) * 0.5);
        }
    const float ground[4] = {0.1f, 0.3f, 0.12f, 1.0f};
    if (!host.clear_targets(ground, 1.0f) || !host.write_depth(depth)) return *error = host.error(), false;
    const void* targets = host.begin_frame();
    if (!targets) return *error = host.error(), false;
    opal_test_scene_desc scene;
    opal_test_scene_desc_defaults(&scene);
    scene.scene = OPAL_TEST_SCENE_HOST_DEPTH_TEST;
    scene.quad_distance = 5.0f;
    const float water[4] = {0.15f, 0.45f, 0.85f, 1.0f};
    std::memcpy(scene.base_color, water, sizeof(water));
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    const core::Mat4 projection = core::mat4_perspective(0.9f, float(host.width()) / float(host.height()), float(n),
                                                         float(f), zero_to_one, false, false);
    std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    if (!render_scene(backend, frame, scene, error)) return false;
    return host.end_frame() || (*error = host.error(), false);
}

void log_to_stderr(uint32_t severity, uint32_t, const char* message, void*) {
    if (severity >= OPAL_LOG_SEVERITY_WARNING) std::fprintf(stderr, "opal: %s\n", message);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"opal-demo: renders Opal's gallery headless"};
    std::string out_dir = "out/gallery", backend_choice = "all", data_dir = "build/data";
    uint32_t width = 640, height = 400;
    app.add_option("--out", out_dir, "output directory for the PNGs");
    app.add_option("--data", data_dir, "the fetched real data (tools/data/fetch.sh)");
    app.add_option("--backend", backend_choice, "gl, vulkan or all")->check(CLI::IsMember({"gl", "vulkan", "all"}));
    app.add_option("--width", width, "image width")->check(CLI::Range(16u, 4096u));
    app.add_option("--height", height, "image height")->check(CLI::Range(16u, 4096u));
    std::string only;
    app.add_option("--only", only, "render only the scenes whose name starts with this prefix");
    CLI11_PARSE(app, argc, argv);

    std::vector<demo::GalleryScene> scenes = {
        {"foundation_lit_mesh", "lit, depth-tested mesh in the host's targets", lit_mesh},
        {"foundation_host_depth", "Opal geometry hidden by the host's own depth buffer", host_depth},
    };
    std::filesystem::create_directories(out_dir);
    int failures = 0;
    // A module's scenes are prepared only when --only can select one of them.
    const auto wanted = [&only](const std::string& prefix) {
        return only.compare(0, prefix.size(), prefix) == 0 || prefix.compare(0, only.size(), only) == 0;
    };
    std::string prt_error, particle_error;
    if (wanted("prt_") && !demo::make_prt_scenes(data_dir, &scenes, &prt_error)) {
        std::fprintf(stderr, "prt: %s\n", prt_error.c_str());
        ++failures;
    }
    if (wanted("particle_") && !demo::make_particle_scenes(&scenes, &particle_error)) {
        std::fprintf(stderr, "particles: %s\n", particle_error.c_str());
        ++failures;
    }
    const auto unwanted = [&only](const demo::GalleryScene& s) { return s.name.compare(0, only.size(), only) != 0; };
    scenes.erase(std::remove_if(scenes.begin(), scenes.end(), unwanted), scenes.end());
    for (const char* backend_name : {"gl", "vulkan"}) {
        if (backend_choice != "all" && backend_choice != backend_name) continue;
        std::string error;
        std::unique_ptr<hosts::Host> host = std::strcmp(backend_name, "gl") == 0 ? hosts::create_gl_host(&error)
                                                                                  : hosts::create_vulkan_host(&error);
        if (!host) {
            std::fprintf(stderr, "%s: no host (%s)\n", backend_name, error.c_str());
            ++failures;
            continue;
        }
        std::printf("%s: %s\n", backend_name, host->description().c_str());
        opal_context_desc context_desc;
        opal_context_desc_defaults(&context_desc);
        context_desc.log_callback = log_to_stderr;
        opal_context context = nullptr;
        opal_backend backend = nullptr;
        if (opal_context_create(&context_desc, &context) != OPAL_OK || host->create_backend(context, &backend) != OPAL_OK) {
            std::fprintf(stderr, "%s: %s\n", backend_name, opal_get_last_error_message());
            ++failures;
            if (context) opal_context_destroy(context);
            continue;
        }
        for (const demo::GalleryScene& scene : scenes) {
            const uint32_t scene_width = scene.width ? scene.width : width;
            const uint32_t scene_height = scene.height ? scene.height : height;
            if (!host->create_targets(scene_width, scene_height, scene.color_format, hosts::DepthFormat::Depth32F)) {
                std::fprintf(stderr, "%s: %s\n", backend_name, host->error().c_str());
                ++failures;
                continue;
            }
            const auto start = std::chrono::steady_clock::now();
            std::string scene_error;
            bool ok = scene.render(*host, backend, &scene_error);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            tools::Image image(scene_width, scene_height);
            if (ok) ok = host->read_color(&image.rgba) || (scene_error = host->error(), false);
            if (ok && scene.tone_map) scene.tone_map(&image);
            const std::string path = out_dir + "/" + scene.name + "_" + backend_name + ".png";
            if (ok) ok = tools::write_png(path, image, 1.0f, &scene_error);
            if (!ok) {
                std::fprintf(stderr, "  FAILED %-26s %s\n", scene.name.c_str(), scene_error.c_str());
                ++failures;
                continue;
            }
            std::printf("  %-26s %8.1f ms  %s  (%s)\n", scene.name.c_str(), ms, path.c_str(), scene.caption.c_str());
            if (host->debug_message_count() > 0) {  // the API's debug layer (Vulkan validation, GL KHR_debug)
                const std::string messages = host->debug_messages();
                std::fprintf(stderr, "  warning: %u debug-layer messages, the first: %s\n", host->debug_message_count(),
                             messages.substr(0, messages.find('\n')).c_str());
                host->clear_debug_messages();
            }
        }
        opal_backend_destroy(backend);
        opal_context_destroy(context);
    }
    std::printf("gallery: %s\n", out_dir.c_str());
    return failures == 0 ? 0 : 1;
}
