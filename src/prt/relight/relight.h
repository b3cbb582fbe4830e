// CPU relighting of per-vertex diffuse transfer (opal_prt_relight_vertices's core): one dot
// product per vertex and colour channel. No validation here: the C ABI layer checks first.
#pragma once

#include <cstdint>

namespace opal::prt::relight {

struct Input {
    int order = 3;               // 2..6: transfer and lighting coefficients per channel = order^2
    int channels = 3;            // transfer channels, 1 (shared by R, G, B) or 3
    const float* transfer = nullptr;  // [(v * channels + c) * order^2 + i]
    uint32_t vertex_count = 0;
    const float* lighting = nullptr;  // [c * order^2 + i], c = 0..2
    const float* albedos = nullptr;   // [3 v + c] or nullptr = 1
};

// Writes 3 * vertex_count floats to out, splitting the vertices into `threads` contiguous
// ranges (the caller's thread takes the first). The result does not depend on `threads`.
void relight(const Input& input, uint32_t threads, float* out);

}  // namespace opal::prt::relight
