// opal-bake: bakes precomputed radiance transfer for a mesh file into a .opalprt asset through
// Opal's public C API only (opal_prt_bake_diffuse, the opal_prt_asset_* functions).
//   opal-bake INPUT -o OUTPUT [options]     (opal-bake --help lists the options)
// INPUT: .gltf / .glb (KHR_draco_mesh_compression included), .drc or .obj (tools/common/mesh_io.h).
// Exit codes: 0 success, 1 failure (unreadable mesh, bake or write error, cancelled by Ctrl-C:
// 130), 2 usage error.
#include "common/mesh_io.h"

#include <opal/opal.h>
#include <opal/opal_prt.h>

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string format_duration(double s) {
    char text[32];
    if (s < 60) std::snprintf(text, sizeof(text), "%.1f s", s);
    else std::snprintf(text, sizeof(text), "%d:%02d", int(s) / 60, int(s) % 60);
    return text;
}

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

// Progress on stderr: a redrawn bar with ETA on a terminal, else one line per 10 %.
struct Progress {
    const char* label = "";
    bool terminal = false;
    Clock::time_point start = Clock::now();
    Clock::time_point last_draw{};
    int last_step = -1;

    void begin(const char* name) {
        label = name;
        start = Clock::now();
        last_step = -1;
        last_draw = {};
    }

    static uint32_t callback(float fraction, void* user) {
        static_cast<Progress*>(user)->report(fraction);
        return g_interrupted ? 1u : 0u;
    }

    void report(float fraction) {
        const double elapsed = seconds_since(start);
        const double eta = fraction > 0.001f ? elapsed * (1.0 - fraction) / fraction : -1.0;
        if (terminal) {
            // Redraw at most 10 times a second (and always at 0 and 1).
            const Clock::time_point now = Clock::now();
            if (fraction > 0.0f && fraction < 1.0f && now - last_draw < std::chrono::milliseconds(100)) return;
            last_draw = now;
            constexpr int kWidth = 40;
            const int filled = int(fraction * kWidth + 0.5f);
            std::fprintf(stderr, "\r%-7s [%.*s%*s] %3d%%  %s elapsed  ETA %s ", label, filled,
                         "########################################", kWidth - filled, "", int(fraction * 100.0f + 0.5f),
                         format_duration(elapsed).c_str(), eta >= 0 ? format_duration(eta).c_str() : "--");
            if (fraction >= 1.0f) std::fputc('\n', stderr);
            std::fflush(stderr);
            return;
        }
        const int step = int(fraction * 10.0f + 1e-4f);
        if (step == last_step) return;
        last_step = step;
        std::fprintf(stderr, "%s: %3d%%  elapsed %s  ETA %s\n", label, step * 10, format_duration(elapsed).c_str(),
                     eta >= 0 ? format_duration(eta).c_str() : "--");
        std::fflush(stderr);
    }
};

bool parse_mode(const std::string& text, uint32_t* mode) {
    if (text == "unshadowed") return *mode = OPAL_PRT_BAKE_MODE_UNSHADOWED, true;
    if (text == "shadowed") return *mode = OPAL_PRT_BAKE_MODE_SHADOWED, true;
    if (text == "interreflected") return *mode = OPAL_PRT_BAKE_MODE_INTERREFLECTED, true;
    return false;
}

const char* mode_name(uint32_t mode) {
    return mode == OPAL_PRT_BAKE_MODE_UNSHADOWED ? "unshadowed"
           : mode == OPAL_PRT_BAKE_MODE_SHADOWED ? "shadowed"
                                                 : "interreflected";
}

int fail(const std::string& message) {
    std::fprintf(stderr, "opal-bake: %s\n", message.c_str());
    return 1;
}

int usage_error(const std::string& message) {
    std::fprintf(stderr, "opal-bake: %s\nRun 'opal-bake --help' for the options.\n", message.c_str());
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::string input, output, mode_text;
    uint32_t order = 5, rays = 256, bounces = 0, threads = 0, channels = 0, quantize = 12;
    uint64_t seed = 1;
    bool glossy = false, lossless = false;
    uint32_t clusters = 64, pca = 8, glossy_order = 3, iterations = 8;
    float exponent = 0.0f;

    CLI::App app{"Bakes precomputed radiance transfer (per-vertex SH transfer vectors, Embree ray casting)\n"
                 "for a mesh into a .opalprt asset. Input: .gltf/.glb (also KHR_draco_mesh_compression),\n"
                 ".drc, .obj. The same input, options and seed give a byte-identical file whatever --threads.",
                 "opal-bake"};
    app.add_option("INPUT", input, "mesh file (.gltf, .glb, .drc, .obj)")->required();
    app.add_option("-o,--output", output, "the .opalprt file to write (replaced atomically)")->required();
    app.add_option("--order", order, "SH order of the transfer, 2..6")->check(CLI::Range(2, 6))->capture_default_str();
    app.add_option("--rays", rays, "rays (hemisphere samples) per vertex, >= 1")
        ->check(CLI::Range(1u, 1u << 24))
        ->capture_default_str();
    app.add_option("--bounces", bounces, "interreflection bounces (> 0 implies --mode interreflected)")
        ->check(CLI::Range(0, OPAL_PRT_BAKE_MAX_BOUNCES))
        ->capture_default_str();
    app.add_option("--mode", mode_text, "unshadowed | shadowed | interreflected (default: shadowed, or "
                                        "interreflected with --bounces > 0)");
    app.add_option("--seed", seed, "random seed")->capture_default_str();
    app.add_option("--threads", threads, "bake threads including the main one, 0 = all cores")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
    app.add_option("--channels", channels, "1 (monochrome) or 3 (RGB); default 3 when the mesh has vertex "
                                           "colours, else 1")
        ->check(CLI::IsMember({1, 3}));
    app.add_flag("--glossy", glossy, "also bake glossy transfer and compress it with CPCA");
    app.add_option("--clusters", clusters, "CPCA clusters (with --glossy), >= 1")
        ->check(CLI::Range(1, 65536))
        ->capture_default_str();
    app.add_option("--pca", pca, "CPCA basis vectors per cluster (with --glossy), >= 0")
        ->check(CLI::Range(0, 4096))
        ->capture_default_str();
    app.add_option("--glossy-order", glossy_order, "SH order of the glossy transferred radiance (rows of each "
                                                   "transfer matrix), 2..--order (with --glossy)")
        ->check(CLI::Range(2, 6))
        ->capture_default_str();
    app.add_option("--iterations", iterations, "CPCA assign + fit rounds (with --glossy)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    app.add_option("--exponent", exponent, "Phong-like lobe exponent baked into the glossy matrices (with "
                                           "--glossy); 0 = none, the renderer applies its own lobe")
        ->check(CLI::Range(0.0f, 100000.0f))
        ->capture_default_str();
    app.add_option("--quantize", quantize, "quantisation bits of the transfer coefficients, 4..30 (positions "
                                           "16, normals 12, albedos 8 bits)")
        ->check(CLI::Range(4, 30))
        ->capture_default_str();
    app.add_flag("--lossless", lossless, "store every attribute bit-exactly (no quantisation)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {  // --help
            std::fputs(app.help().c_str(), stdout);
            return 0;
        }
        return usage_error(e.what());
    }
    uint32_t mode = bounces > 0 ? OPAL_PRT_BAKE_MODE_INTERREFLECTED : OPAL_PRT_BAKE_MODE_SHADOWED;
    if (!mode_text.empty() && !parse_mode(mode_text, &mode))
        return usage_error("--mode: \"" + mode_text + "\" is not unshadowed, shadowed or interreflected");
    if (mode != OPAL_PRT_BAKE_MODE_INTERREFLECTED && bounces > 0)
        return usage_error("--bounces " + std::to_string(bounces) + " needs --mode interreflected");
    if (lossless && app.count("--quantize") > 0) return usage_error("--lossless and --quantize exclude each other");
    if (!glossy && (app.count("--clusters") + app.count("--pca") + app.count("--glossy-order") +
                        app.count("--iterations") + app.count("--exponent") > 0))
        return usage_error("--clusters, --pca, --glossy-order, --iterations and --exponent need --glossy");
    if (app.count("--glossy-order") == 0) glossy_order = std::min(glossy_order, order);
    if (glossy && glossy_order > order)
        return usage_error("--glossy-order " + std::to_string(glossy_order) + " is above --order " + std::to_string(order));

    const Clock::time_point start = Clock::now();
    opal::tools::Mesh mesh;
    std::string error;
    if (!opal::tools::load_mesh(input, &mesh, &error)) return fail(error);
    const double load_seconds = seconds_since(start);
    if (channels == 0) channels = mesh.albedos.empty() ? 1 : 3;

    std::printf("opal-bake: %s: %u vertices, %u triangles (%u primitive%s%s), normals computed for %u\n",
                input.c_str(), mesh.vertex_count(), mesh.triangle_count(), mesh.primitive_count,
                mesh.primitive_count == 1 ? "" : "s",
                mesh.draco_primitive_count ? (", " + std::to_string(mesh.draco_primitive_count) + " Draco").c_str()
                                           : "",
                mesh.computed_normal_count);
    std::fflush(stdout);

    std::signal(SIGINT, on_interrupt);
    Progress progress;
    progress.terminal = isatty(STDERR_FILENO) != 0;
    auto interrupted = [&] {
        if (progress.terminal) std::fputc('\n', stderr);
        std::fprintf(stderr, "opal-bake: interrupted; nothing written\n");
        return 130;
    };

    // ---- diffuse transfer ----
    opal_prt_bake_desc bake{};
    bake.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    bake.header.size = sizeof(bake);
    bake.positions = mesh.positions.data();
    bake.normals = mesh.normals.data();
    bake.albedos = mesh.albedos.empty() ? nullptr : mesh.albedos.data();
    bake.indices = mesh.indices.data();
    bake.vertex_count = mesh.vertex_count();
    bake.triangle_count = mesh.triangle_count();
    bake.order = order;
    bake.mode = mode;
    bake.rays_per_vertex = rays;
    bake.bounces = bounces;
    bake.seed = seed;
    bake.thread_count = threads;
    bake.channels = channels;
    bake.progress = &Progress::callback;
    bake.progress_user_data = &progress;
    std::vector<float> transfer(uint64_t(mesh.vertex_count()) * channels * order * order);
    progress.begin("diffuse");
    opal_result result = opal_prt_bake_diffuse(&bake, transfer.data(), transfer.size());
    const double bake_seconds = seconds_since(progress.start);
    if (result == OPAL_ERROR_CANCELLED) return interrupted();
    if (result != OPAL_OK) return fail(std::string("opal_prt_bake_diffuse: ") + opal_get_last_error_message());
    // Rays: one per vertex sample (the bounce passes gather at the first pass's hits); UNSHADOWED
    // casts none.
    const uint64_t ray_count = mode == OPAL_PRT_BAKE_MODE_UNSHADOWED ? 0 : uint64_t(mesh.vertex_count()) * rays;

    // ---- glossy transfer + CPCA ----
    double glossy_seconds = 0, cpca_seconds = 0, cpca_error = 0, cpca_energy = 0;
    uint32_t cpca_iterations = 0;
    const uint32_t glossy_dimension = channels * glossy_order * glossy_order * order * order;
    std::vector<float> means, bases, weights;
    std::vector<uint32_t> cluster_ids;
    if (glossy) {
        if (glossy_dimension > OPAL_PRT_CPCA_MAX_DIMENSION)
            return usage_error("--glossy: " + std::to_string(glossy_dimension) +
                               " floats per vertex is more than CPCA accepts; lower --glossy-order, --order or "
                               "--channels");
        if (pca > glossy_dimension)
            return usage_error("--pca " + std::to_string(pca) + " is above the glossy vectors' dimension " +
                               std::to_string(glossy_dimension));
        opal_prt_glossy_bake_desc g{};
        g.header.type = OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC;
        g.header.size = sizeof(g);
        g.positions = bake.positions;
        g.normals = bake.normals;
        g.albedos = bake.albedos;
        g.indices = bake.indices;
        g.vertex_count = bake.vertex_count;
        g.triangle_count = bake.triangle_count;
        g.light_order = order;
        g.transfer_order = glossy_order;
        g.mode = mode;
        g.rays_per_vertex = rays;
        g.bounces = bounces;
        g.thread_count = threads;
        g.seed = seed;
        g.flags = exponent > 0 ? OPAL_PRT_GLOSSY_APPLY_LOBE : 0;
        g.channels = channels;
        g.exponent = exponent;
        g.progress = &Progress::callback;
        g.progress_user_data = &progress;
        std::vector<float> matrices(uint64_t(mesh.vertex_count()) * glossy_dimension);
        progress.begin("glossy");
        result = opal_prt_bake_glossy(&g, matrices.data(), matrices.size());
        glossy_seconds = seconds_since(progress.start);
        if (result == OPAL_ERROR_CANCELLED) return interrupted();
        if (result != OPAL_OK) return fail(std::string("opal_prt_bake_glossy: ") + opal_get_last_error_message());
        for (float x : matrices) cpca_energy += double(x) * x;

        opal_prt_cpca_desc c{};
        c.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC;
        c.header.size = sizeof(c);
        c.vectors = matrices.data();
        c.sample_count = mesh.vertex_count();
        c.dimension = glossy_dimension;
        c.cluster_count = clusters;
        c.pca_count = pca;
        c.iterations = iterations;
        c.thread_count = threads;
        c.seed = seed;
        c.progress = &Progress::callback;
        c.progress_user_data = &progress;
        means.resize(size_t(clusters) * glossy_dimension);
        bases.resize(size_t(clusters) * pca * glossy_dimension);
        weights.resize(size_t(mesh.vertex_count()) * pca);
        cluster_ids.resize(mesh.vertex_count());
        opal_prt_cpca_output out{};
        out.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
        out.header.size = sizeof(out);
        out.means = means.data();
        out.bases = pca ? bases.data() : nullptr;
        out.cluster_ids = cluster_ids.data();
        out.weights = pca ? weights.data() : nullptr;
        out.means_count = means.size();
        out.bases_count = bases.size();
        out.cluster_ids_count = cluster_ids.size();
        out.weights_count = weights.size();
        progress.begin("cpca");
        result = opal_prt_cpca_compress(&c, &out);
        cpca_seconds = seconds_since(progress.start);
        if (result == OPAL_ERROR_CANCELLED) return interrupted();
        if (result != OPAL_OK) return fail(std::string("opal_prt_cpca_compress: ") + opal_get_last_error_message());
        cpca_error = out.total_error;
        cpca_iterations = out.iterations_done;
    }

    // ---- the asset ----
    uint64_t file_size = 0;
    double save_seconds = 0, transfer_error = 0;
    const Clock::time_point save_start = Clock::now();
    opal_context_desc context_desc;
    opal_context_desc_defaults(&context_desc);
    opal_context context = nullptr;
    if (opal_context_create(&context_desc, &context) != OPAL_OK)
        return fail(std::string("opal_context_create: ") + opal_get_last_error_message());
    opal_prt_asset_desc asset_desc{};
    asset_desc.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
    asset_desc.header.size = sizeof(asset_desc);
    asset_desc.mesh.positions = mesh.positions.data();
    asset_desc.mesh.normals = mesh.normals.data();
    asset_desc.mesh.albedos = bake.albedos;
    asset_desc.mesh.indices = mesh.indices.data();
    asset_desc.mesh.vertex_count = mesh.vertex_count();
    asset_desc.mesh.triangle_count = mesh.triangle_count();
    asset_desc.transfer.coefficients = transfer.data();
    asset_desc.transfer.order = order;
    asset_desc.transfer.channels = channels;
    asset_desc.transfer.mode = mode;
    asset_desc.transfer.bounces = bounces;
    asset_desc.transfer.flags = OPAL_PRT_TRANSFER_ALBEDO_FACTORED;
    asset_desc.transfer.sample_layout = OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX;
    opal_prt_glossy_view glossy_view{};
    if (glossy) {
        glossy_view.cpca.dimension = glossy_dimension;
        glossy_view.cpca.cluster_count = clusters;
        glossy_view.cpca.pca_count = pca;
        glossy_view.cpca.sample_count = mesh.vertex_count();
        glossy_view.cpca.means = means.data();
        glossy_view.cpca.bases = pca ? bases.data() : nullptr;
        glossy_view.cpca.cluster_ids = cluster_ids.data();
        glossy_view.cpca.weights = pca ? weights.data() : nullptr;
        glossy_view.light_order = order;
        glossy_view.transferred_order = glossy_order;
        glossy_view.channels = channels;
        glossy_view.lobe_parameter = exponent;
        asset_desc.glossy = &glossy_view;
    }
    opal_prt_asset asset = nullptr;
    if (opal_prt_asset_create(context, &asset_desc, &asset) != OPAL_OK) {
        const std::string message = opal_get_last_error_message();
        opal_context_destroy(context);
        return fail("opal_prt_asset_create: " + message);
    }
    opal_prt_asset_save_desc save{};
    save.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC;
    save.header.size = sizeof(save);
    if (!lossless) {
        save.position_bits = 16;
        save.normal_bits = 12;
        save.albedo_bits = 8;
        save.transfer_bits = quantize;
    }
    result = opal_prt_asset_save_memory(asset, &save, nullptr, 0, &file_size);
    if (result == OPAL_OK) result = opal_prt_asset_save_file(asset, &save, output.c_str());
    const std::string save_message = result == OPAL_OK ? "" : opal_get_last_error_message();
    opal_prt_asset_destroy(asset);
    if (result != OPAL_OK) {
        opal_context_destroy(context);
        return fail("writing " + output + ": " + save_message);
    }
    save_seconds = seconds_since(save_start);
    // Read the file back: it must load, describe the same mesh and bake, and (quantised) say how
    // far the stored transfer is from the baked one.
    opal_prt_asset loaded = nullptr;
    std::string verify_error;
    if (opal_prt_asset_load_file(context, output.c_str(), &loaded) != OPAL_OK) {
        verify_error = std::string("opal_prt_asset_load_file: ") + opal_get_last_error_message();
    } else {
        opal_prt_asset_desc back{};
        back.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
        back.header.size = sizeof(back);
        if (opal_prt_asset_get_desc(loaded, &back) != OPAL_OK)
            verify_error = std::string("opal_prt_asset_get_desc: ") + opal_get_last_error_message();
        else if (back.mesh.vertex_count != mesh.vertex_count() || back.mesh.triangle_count != mesh.triangle_count() ||
                 back.transfer.order != order || back.transfer.channels != channels || (glossy != (back.glossy != nullptr)))
            verify_error = "the file read back describes a different asset";
        else
            for (size_t i = 0; i < transfer.size(); ++i)
                transfer_error = std::max(transfer_error, double(std::fabs(back.transfer.coefficients[i] - transfer[i])));
        opal_prt_asset_destroy(loaded);
    }
    opal_context_destroy(context);
    if (!verify_error.empty()) return fail("verifying " + output + ": " + verify_error);
    if (lossless && transfer_error != 0.0)
        return fail("verifying " + output + ": the lossless file's transfer differs from the bake");

    // ---- summary ----
    const uint64_t raw_bytes =
        sizeof(float) * (mesh.positions.size() + mesh.normals.size() + mesh.albedos.size() + transfer.size() +
                         (glossy ? uint64_t(mesh.vertex_count()) * glossy_dimension : 0)) +
        sizeof(uint32_t) * mesh.indices.size();
    const std::string bounce_text =
        mode == OPAL_PRT_BAKE_MODE_INTERREFLECTED ? " (" + std::to_string(bounces) + (bounces == 1 ? " bounce)" : " bounces)") : "";
    std::printf("opal-bake: baked order %u %s%s, %u rays/vertex, %u channel%s, seed %llu, %s threads\n", order,
                mode_name(mode), bounce_text.c_str(), rays, channels, channels == 1 ? "" : "s",
                (unsigned long long)seed, threads ? std::to_string(threads).c_str() : "all");
    std::printf("  vertices   %u\n  triangles  %u\n", mesh.vertex_count(), mesh.triangle_count());
    if (ray_count > 0)
        std::printf("  rays       %llu diffuse sample rays (vertices x rays), %.3g rays/s\n", (unsigned long long)ray_count,
                    bake_seconds > 0 ? double(ray_count) / bake_seconds : 0.0);
    else
        std::printf("  rays       none (unshadowed), %.3g samples/s\n",
                    bake_seconds > 0 ? double(mesh.vertex_count()) * rays / bake_seconds : 0.0);
    if (glossy)
        std::printf("  glossy     order %u -> %u matrices (%u floats/vertex), %.3f s; CPCA %u clusters x %u PCA, "
                    "%u iterations, %.3f s, squared error %.6g (%.3g%% of the energy)\n",
                    order, glossy_order, glossy_dimension, glossy_seconds, clusters, pca, cpca_iterations,
                    cpca_seconds, cpca_error, cpca_energy > 0 ? 100.0 * cpca_error / cpca_energy : 0.0);
    std::printf("  time       %.3f s total (load %.3f s, diffuse %.3f s%s, save %.3f s)\n", seconds_since(start),
                load_seconds, bake_seconds,
                glossy ? (", glossy " + std::to_string(glossy_seconds).substr(0, 6) + " s, cpca " +
                          std::to_string(cpca_seconds).substr(0, 6) + " s").c_str()
                       : "",
                save_seconds);
    const std::string encoding = lossless ? "lossless" : "transfer " + std::to_string(quantize) + " bits";
    std::printf("  output     %s: %llu bytes (%s), raw floats %llu bytes, compression %.2f:1\n", output.c_str(),
                (unsigned long long)file_size, encoding.c_str(), (unsigned long long)raw_bytes,
                file_size ? double(raw_bytes) / double(file_size) : 0.0);
    std::printf("  verified   read back: %s\n",
                lossless ? "transfer bit-exact"
                         : ("largest transfer coefficient error " + std::to_string(transfer_error)).c_str());
    return 0;
}
