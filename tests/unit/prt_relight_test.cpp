// opal_prt_relight_vertices: the CPU half of diffuse PRT (exit radiance = transfer . light),
// checked against closed forms of diffuse PRT (Sloan, Kautz & Snyder 2002) and against
// a double-precision sum of the same data.
#include "prt/bake/bake.h"

#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> random_floats(size_t count, uint64_t seed) {
    opal::prt::bake::Random random{seed};  // splitmix64
    std::vector<float> v(count);
    for (float& x : v) x = float(2.0 * random.uniform() - 1.0);
    return v;
}

// White furnace: the closed-form unshadowed transfer of a point with normal +z,
// T_l0 = rho * (0.282095, 0.325735, 0.157696, 0, -0.035262, 0) (exact values from the clamped
// cosine's zonal coefficients A_l / pi, times y_l0's normalisation), lit by a constant
// environment (l_00 = 2 sqrt(pi), everything else 0) gives exactly rho.
TEST(PrtRelight, WhiteFurnaceOfTheClosedFormTransferGivesTheAlbedo) {
    const double zonal[6] = {0.886227, 1.023327, 0.495416, 0.0, -0.110778, 0.0};  // clamped cosine, normal +z
    for (uint32_t order = 2; order <= 6; ++order) {
        const uint32_t n = order * order;
        std::vector<float> transfer(n, 0.0f), light(3 * n, 0.0f);
        for (uint32_t l = 0; l < order; ++l) transfer[l * l + l] = float(zonal[l] / kPi);  // rho = 1
        for (int c = 0; c < 3; ++c) light[c * n] = float(2.0 * std::sqrt(kPi));
        const float albedo[3] = {0.25f, 0.5f, 0.75f};
        float out[3] = {-1, -1, -1};
        ASSERT_EQ(opal_prt_relight_vertices(order, 1, transfer.data(), 1, light.data(), albedo, 1, out, 3), OPAL_OK);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c], albedo[c], 2e-6) << "order " << order << " channel " << c;
    }
}

// The float result is within float rounding of the double-precision dot product, for RGB and
// monochrome transfer, at every order.
TEST(PrtRelight, MatchesADoublePrecisionSum) {
    const uint32_t vertices = 1000;
    for (uint32_t order = 2; order <= 6; ++order)
        for (uint32_t channels : {1u, 3u}) {
            const uint32_t n = order * order;
            const std::vector<float> transfer = random_floats(size_t(vertices) * channels * n, order * 10 + channels);
            const std::vector<float> light = random_floats(3 * n, 99);
            const std::vector<float> albedo = random_floats(3 * vertices, 7);
            std::vector<float> out(3 * vertices);
            ASSERT_EQ(opal_prt_relight_vertices(order, channels, transfer.data(), vertices, light.data(), albedo.data(),
                                                2, out.data(), out.size()),
                      OPAL_OK);
            for (uint32_t v = 0; v < vertices; ++v)
                for (uint32_t c = 0; c < 3; ++c) {
                    const float* t = transfer.data() + (size_t(v) * channels + (channels == 3 ? c : 0)) * n;
                    double sum = 0.0, magnitude = 0.0;
                    for (uint32_t i = 0; i < n; ++i) {
                        sum += double(t[i]) * light[c * n + i];
                        magnitude += std::fabs(double(t[i]) * light[c * n + i]);
                    }
                    const double expected = sum * albedo[3 * v + c];
                    // n float additions: |error| <= n * 2^-24 * sum |terms| (then one multiply).
                    ASSERT_NEAR(out[3 * v + c], expected, (n + 2) * 6e-8 * magnitude + 1e-30)
                        << "order " << order << " channels " << channels << " vertex " << v << " channel " << c;
                }
        }
}

// Monochrome transfer replicated into three channels gives the same colours; the result is
// bit-identical for every thread count (fixed summation order, contiguous ranges).
TEST(PrtRelight, MonoEqualsReplicatedRgbAndThreadsDoNotChangeBits) {
    const uint32_t vertices = 40000, order = 5, n = 25;
    const std::vector<float> mono = random_floats(size_t(vertices) * n, 3);
    std::vector<float> rgb(size_t(vertices) * 3 * n);
    for (uint32_t v = 0; v < vertices; ++v)
        for (int c = 0; c < 3; ++c) std::memcpy(&rgb[(size_t(v) * 3 + c) * n], &mono[size_t(v) * n], n * sizeof(float));
    const std::vector<float> light = random_floats(3 * n, 11);
    std::vector<float> a(3 * vertices), b(3 * vertices), c(3 * vertices);
    ASSERT_EQ(opal_prt_relight_vertices(order, 1, mono.data(), vertices, light.data(), nullptr, 1, a.data(), a.size()), OPAL_OK);
    ASSERT_EQ(opal_prt_relight_vertices(order, 3, rgb.data(), vertices, light.data(), nullptr, 3, b.data(), b.size()), OPAL_OK);
    ASSERT_EQ(opal_prt_relight_vertices(order, 1, mono.data(), vertices, light.data(), nullptr, 0, c.data(), c.size()), OPAL_OK);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
}

TEST(PrtRelight, RejectsBadInputAndLeavesTheOutputUntouched) {
    const float transfer[9] = {1, 0, 0, 0, 0, 0, 0, 0, 0};
    float light[27] = {};
    float out[3] = {42, 42, 42};
    EXPECT_EQ(opal_prt_relight_vertices(1, 1, transfer, 1, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_SH_ORDER));
    EXPECT_EQ(opal_prt_relight_vertices(7, 1, transfer, 1, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_SH_ORDER));
    EXPECT_EQ(opal_prt_relight_vertices(3, 2, transfer, 1, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CHANNELS));
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, nullptr, 1, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, transfer, 0, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, transfer, 1, nullptr, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, transfer, 1, light, nullptr, 1, nullptr, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, transfer, 1, light, nullptr, 1, out, 2), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "out_count"), nullptr) << opal_get_last_error_message();
    light[13] = std::nanf("");
    EXPECT_EQ(opal_prt_relight_vertices(3, 1, transfer, 1, light, nullptr, 1, out, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "lighting[13]"), nullptr) << opal_get_last_error_message();
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_NOT_FINITE);
    for (float x : out) EXPECT_EQ(x, 42.0f);
}

}  // namespace
