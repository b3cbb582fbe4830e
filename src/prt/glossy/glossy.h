// Glossy PRT transfer matrices (opal_prt_bake_glossy's CPU core) and the Phong-like lobe's
// convolution factors. The definitions, estimator and layout are documented in opal_prt.h
// ("GLOSSY TRANSFER"). No validation here: the C ABI layer checks every argument first.
#pragma once

#include "prt/bake/bake.h"
#include "prt/glossy/lobe.h"

#include <cstdint>
#include <vector>

namespace opal::prt::glossy {

struct Settings {
    int light_order = 3;     // n (columns)
    int transfer_order = 3;  // m <= n (rows)
    bake::Mode mode = bake::Mode::Shadowed;
    uint32_t rays_per_vertex = 256;
    uint32_t bounces = 0;  // Interreflected only
    uint64_t seed = 0;
    uint32_t thread_count = 1;
    int channels = 1;
    bool apply_lobe = false;
    double exponent = 0.0;
    bake::ProgressFn progress = nullptr;
    void* progress_user_data = nullptr;
};

// Writes vertex_count * channels * m^2 * n^2 values to *out, [((v*channels + c)*m^2 + j)*n^2 + i].
bake::Status bake_glossy(const bake::Mesh& mesh, const Settings& settings, std::vector<double>* out,
                         const char** error);

}  // namespace opal::prt::glossy
