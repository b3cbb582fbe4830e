#include "prt/relight/relight.h"

#include <algorithm>
#include <cstring>
#include <thread>
#include <vector>

namespace opal::prt::relight {
namespace {

// Dot product of kCount floats with 8 interleaved partial sums (term i goes to lane i % 8)
// combined in a fixed tree, so the order never depends on threads. Lanes 0-3 and 4-7 are two
// 4-float vectors (GCC/Clang vector extensions: SSE on x86-64, NEON on AArch64); the tail
// terms go to their lanes one by one, which gives the same bits as the scalar definition.
typedef float Float4 __attribute__((vector_size(16)));

inline Float4 load4(const float* p) {
    Float4 v;
    std::memcpy(&v, p, sizeof(v));
    return v;
}

template <int kCount>
inline float dot(const float* a, const float* b) {
    Float4 low = {0.0f, 0.0f, 0.0f, 0.0f}, high = {0.0f, 0.0f, 0.0f, 0.0f};
    int i = 0;
    for (; i + 8 <= kCount; i += 8) {
        low += load4(a + i) * load4(b + i);
        high += load4(a + i + 4) * load4(b + i + 4);
    }
    for (; i < kCount; ++i) {
        if (i % 8 < 4)
            low[i % 4] += a[i] * b[i];
        else
            high[i % 4] += a[i] * b[i];
    }
    const Float4 pairs = low + high;  // the tree's first level: lane k + lane k + 4
    return (pairs[0] + pairs[1]) + (pairs[2] + pairs[3]);
}

template <int kOrder>
void relight_range(const Input& in, uint32_t first, uint32_t last, float* out) {
    constexpr int n = kOrder * kOrder;
    const float* l = in.lighting;
    if (in.channels == 3) {
        for (uint32_t v = first; v < last; ++v) {
            const float* t = in.transfer + size_t(v) * 3 * n;
            out[3 * size_t(v) + 0] = dot<n>(t, l);
            out[3 * size_t(v) + 1] = dot<n>(t + n, l + n);
            out[3 * size_t(v) + 2] = dot<n>(t + 2 * n, l + 2 * n);
        }
    } else {
        for (uint32_t v = first; v < last; ++v) {
            const float* t = in.transfer + size_t(v) * n;
            out[3 * size_t(v) + 0] = dot<n>(t, l);
            out[3 * size_t(v) + 1] = dot<n>(t, l + n);
            out[3 * size_t(v) + 2] = dot<n>(t, l + 2 * n);
        }
    }
    if (in.albedos)
        for (size_t e = 3 * size_t(first); e < 3 * size_t(last); ++e) out[e] *= in.albedos[e];
}

void relight_range_any(const Input& in, uint32_t first, uint32_t last, float* out) {
    switch (in.order) {
        case 2: relight_range<2>(in, first, last, out); break;
        case 3: relight_range<3>(in, first, last, out); break;
        case 4: relight_range<4>(in, first, last, out); break;
        case 5: relight_range<5>(in, first, last, out); break;
        default: relight_range<6>(in, first, last, out); break;
    }
}

}  // namespace

void relight(const Input& input, uint32_t threads, float* out) {
    // Below ~4k vertices per thread, starting a thread costs more than it saves.
    threads = std::max(1u, std::min({threads, 256u, input.vertex_count / 4096u}));
    const uint32_t count = input.vertex_count;
    auto range = [&](uint32_t t) { return uint32_t(uint64_t(count) * t / threads); };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (uint32_t t = 1; t < threads; ++t)
        pool.emplace_back([&, t] { relight_range_any(input, range(t), range(t + 1), out); });
    relight_range_any(input, 0, range(1), out);
    for (auto& thread : pool) thread.join();
}

}  // namespace opal::prt::relight
