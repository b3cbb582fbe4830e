// The particle renderer's detail volume on the CPU (src/particles/render/detail_volume.h):
// the half-float conversion, the procedural noise's normalisation, tiling and determinism, and
// the flipbook layout of host data.
#include "core/half.h"
#include "particles/render/detail_volume.h"
#include "common/reference_math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace {

namespace render = opal::particles::render;

TEST(ParticleDetailVolume, HalfConversionRoundsToNearestEven) {
    // Every half value converts back to itself; the midpoint between two neighbours rounds to
    // the one with an even mantissa; overflow gives infinity.
    for (uint32_t bits = 0; bits < 0x10000u; ++bits) {
        const uint16_t half = uint16_t(bits);
        if ((half & 0x7C00u) == 0x7C00u && (half & 0x3FFu)) continue;  // NaN payloads
        const float value = opal::tools::half_to_float(half);
        ASSERT_EQ(opal::core::float_to_half(value), half) << bits;
        if ((half & 0x7FFFu) < 0x7BFFu) {
            const float next = opal::tools::half_to_float(uint16_t(half + 1));
            const float mid = 0.5f * (value + next);
            if (std::isfinite(mid) && mid != value && mid != next) {
                ASSERT_EQ(opal::core::float_to_half(mid), (half & 1u) ? uint16_t(half + 1) : half) << bits;
            }
        }
    }
    EXPECT_EQ(opal::core::float_to_half(70000.0f), 0x7C00u);
    EXPECT_EQ(opal::core::float_to_half(-70000.0f), 0xFC00u);
    EXPECT_EQ(opal::core::float_to_half(1.0e-9f), 0u);
}

TEST(ParticleDetailVolume, ProceduralNoiseIsNormalisedTiledAndDeterministic) {
    const uint32_t w = 64, h = 64, d = 32;
    std::vector<float> a(size_t(w) * h * d), b(a.size()), c(a.size());
    render::periodic_noise(w, h, d, 7, a.data());
    render::periodic_noise(w, h, d, 7, b.data());
    render::periodic_noise(w, h, d, 8, c.data());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "same seed, same noise";
    double mean = 0, largest = 0, seed_difference = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        mean += a[i];
        largest = std::max(largest, double(std::fabs(a[i])));
        seed_difference = std::max(seed_difference, double(std::fabs(a[i] - c[i])));
    }
    EXPECT_NEAR(mean / double(a.size()), 0.0, 1e-6);
    EXPECT_NEAR(largest, 1.0, 1e-6);
    EXPECT_GT(seed_difference, 0.5) << "another seed gives other noise";
    // Tiling: the step across the wrap (last texel to first) is no larger than the largest
    // step between interior neighbours, along every axis.
    auto at = [&](uint32_t x, uint32_t y, uint32_t z) { return a[(size_t(z) * h + y) * w + x]; };
    double interior[3] = {0, 0, 0}, wrap[3] = {0, 0, 0};
    for (uint32_t z = 0; z < d; ++z)
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const float v = at(x, y, z);
                const float next[3] = {at((x + 1) % w, y, z), at(x, (y + 1) % h, z), at(x, y, (z + 1) % d)};
                const bool last[3] = {x + 1 == w, y + 1 == h, z + 1 == d};
                for (int axis = 0; axis < 3; ++axis) {
                    double& slot = last[axis] ? wrap[axis] : interior[axis];
                    slot = std::max(slot, double(std::fabs(next[axis] - v)));
                }
            }
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_GT(interior[axis], 0.0) << axis;
        EXPECT_LE(wrap[axis], interior[axis]) << "axis " << axis << " does not tile";
    }
}

TEST(ParticleDetailVolume, FlipbookAndSlicesGiveTheSameTexels) {
    const uint32_t w = 3, h = 2, d = 5, frames_x = 2;  // a 2 x 3 atlas with one empty tile
    std::vector<float> slices(size_t(w) * h * d * 3);
    for (size_t i = 0; i < slices.size(); ++i) slices[i] = float(i % 97) * 0.25f;
    std::vector<float> atlas(size_t(w) * frames_x * h * 3 * 3, -1.0f);
    for (uint32_t z = 0; z < d; ++z)
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                for (uint32_t c = 0; c < 3; ++c) {
                    const size_t row = (z / frames_x) * h + y, column = (z % frames_x) * w + x;
                    atlas[(row * w * frames_x + column) * 3 + c] = slices[((size_t(z) * h + y) * w + x) * 3 + c];
                }
    std::vector<float> scratch(size_t(w) * h * d);
    std::vector<uint16_t> from_slices(size_t(w) * h * d * 4), from_atlas(from_slices.size());
    render::detail_volume_texels(w, h, d, 0, slices.data(), 3, 0, scratch.data(), from_slices.data());
    render::detail_volume_texels(w, h, d, 0, atlas.data(), 3, frames_x, scratch.data(), from_atlas.data());
    EXPECT_EQ(from_slices, from_atlas);
    for (size_t i = 0; i < size_t(w) * h * d; ++i) {
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(from_slices[4 * i + c], opal::core::float_to_half(slices[3 * i + c])) << i;
        ASSERT_EQ(from_slices[4 * i + 3], opal::core::float_to_half(1.0f));
    }
    // One channel: v from the host, heat from the procedural noise of seed + 1 and + 2.
    std::vector<float> v(size_t(w) * h * d, 0.5f);
    render::detail_volume_texels(w, h, d, 4, v.data(), 1, 0, scratch.data(), from_slices.data());
    render::periodic_noise(w, h, d, 5, scratch.data());
    for (size_t i = 0; i < v.size(); ++i) {
        ASSERT_EQ(from_slices[4 * i], opal::core::float_to_half(0.5f));
        ASSERT_EQ(from_slices[4 * i + 1], opal::core::float_to_half(scratch[i]));
    }
}

TEST(ParticleDetailVolume, ProceduralDetailValueHasMeanOne) {
    const uint32_t w = 64, h = 64, d = 32;
    std::vector<float> scratch(size_t(w) * h * d);
    std::vector<uint16_t> texels(scratch.size() * 4);
    render::detail_volume_texels(w, h, d, 0, nullptr, 1, 0, scratch.data(), texels.data());
    double mean = 0, low = 10, high = -10;
    for (size_t i = 0; i < scratch.size(); ++i) {
        const double v = opal::tools::half_to_float(texels[4 * i]);
        mean += v;
        low = std::min(low, v);
        high = std::max(high, v);
    }
    EXPECT_NEAR(mean / double(scratch.size()), 1.0, 1e-3);
    EXPECT_GE(low, 0.25 - 1e-3);
    EXPECT_LE(high, 1.75 + 1e-3);
    EXPECT_LT(low, 0.5);
    EXPECT_GT(high, 1.5);
}

}  // namespace
