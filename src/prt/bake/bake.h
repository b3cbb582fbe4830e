// Diffuse PRT transfer baking (opal_prt_bake_diffuse's CPU core): Embree 3 ray casting over a
// host triangle mesh, Monte-Carlo transfer per vertex, interreflection passes. No validation
// here: the C ABI layer checks every argument first.
#pragma once

#include <cstdint>
#include <vector>

namespace opal::prt::bake {

enum class Mode { Unshadowed = 0, Shadowed = 1, Interreflected = 2 };

struct Mesh {
    const float* positions = nullptr;  // float[3] per vertex
    const float* normals = nullptr;    // float[3] per vertex, non-zero (normalised by the core)
    const float* albedos = nullptr;    // float[3] per vertex in [0, 1], or nullptr = 1
    const uint32_t* indices = nullptr; // uint32[3] per triangle, each < vertex_count
    uint32_t vertex_count = 0;
    uint32_t triangle_count = 0;
};

struct Settings {
    int order = 3;
    Mode mode = Mode::Shadowed;
    uint32_t rays_per_vertex = 256;
    uint32_t bounces = 0;  // Interreflected only
    uint64_t seed = 0;
    uint32_t thread_count = 1;  // >= 1, including the caller
    int channels = 1;           // 1 or 3
    bool include_albedo = false;
    // Called on the calling thread with the fraction done; non-zero cancels.
    uint32_t (*progress)(float fraction, void* user_data) = nullptr;
    void* progress_user_data = nullptr;
};

enum class Status { Ok, Cancelled, EmbreeFailed };

// Writes vertex_count * channels * order^2 values to *out (resized), laid out
// [(v * channels + c) * order^2 + i]. `error` receives Embree's message on EmbreeFailed.
Status bake_diffuse(const Mesh& mesh, const Settings& settings, std::vector<double>* out, const char** error);

}  // namespace opal::prt::bake
