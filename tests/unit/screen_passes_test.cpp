// The screen-space building blocks (src/screen/passes.h) on every backend: the texel copy and
// the depth downsample, against values computed here from their definitions.
#include "rhi_test_fixture.h"

#include "core/half.h"
#include "core/math.h"
#include "rhi/frame_view.h"
#include "screen/passes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace opal::test {
namespace {

constexpr float kNoGeometry = 3.0e38f;

// Texel data of `format` whose every texel differs (RGBA8: bytes; RGBA16F: exact halves).
std::vector<unsigned char> distinct_texels(rhi::Format format, uint32_t width, uint32_t height) {
    const uint32_t count = width * height * 4;
    std::vector<unsigned char> data(size_t(count) * (format == rhi::Format::RGBA16Float ? 2 : 1));
    for (uint32_t i = 0; i < count; ++i) {
        if (format == rhi::Format::RGBA16Float) {
            const uint16_t half = core::float_to_half(float(i) * 0.25f - 7.0f);
            std::memcpy(&data[size_t(i) * 2], &half, 2);
        } else {
            data[i] = static_cast<unsigned char>((i * 37u + 11u) & 0xFFu);
        }
    }
    return data;
}

// A view with a perspective projection ([0, 1] or [-1, 1] clip depth) and a viewport.
rhi::FrameView perspective_view(bool zero_to_one, const rhi::Viewport& viewport) {
    rhi::FrameView view;
    view.projection = core::mat4_perspective(1.0f, 1.5f, 0.5f, 40.0f, zero_to_one, false, false);
    EXPECT_TRUE(core::mat4_invert(view.projection, &view.inverse_projection));
    view.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    view.viewport = viewport;
    return view;
}

// The linear view depth of host pixel (x, y) with stored depth `window`, in double (the
// definition opal_linear_depth implements).
double linear_depth(const rhi::FrameView& view, double x, double y, double window) {
    const float* m = view.inverse_projection.m;
    const bool zero_to_one = view.clip_depth == OPAL_CLIP_DEPTH_ZERO_TO_ONE;
    const double p[4] = {2.0 * (x - view.viewport.x) / view.viewport.width - 1.0,
                         2.0 * (y - view.viewport.y) / view.viewport.height - 1.0,
                         zero_to_one ? window : 2.0 * window - 1.0, 1.0};
    double qz = 0, qw = 0;
    for (int c = 0; c < 4; ++c) {
        qz += double(m[c * 4 + 2]) * p[c];
        qw += double(m[c * 4 + 3]) * p[c];
    }
    if (std::fabs(qw) < 1e-30) return kNoGeometry;
    const double depth = -qz / qw;
    return depth >= 0 ? std::min(depth, double(kNoGeometry)) : kNoGeometry;
}

}  // namespace

// copy_color: texel (i, j) of the destination is texel (x + i, y + j) of the source, bit for bit,
// for 8-bit and half-float colour.
TEST_P(RhiTest, ScreenCopyColorCopiesTheRectangleTexelForTexel) {
    screen::Passes passes(context(), device());
    for (rhi::Format format : {rhi::Format::RGBA8Unorm, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        const uint32_t texel = rhi::readback_texel_bytes(format);
        const std::vector<unsigned char> data = distinct_texels(format, 8, 6);
        rhi::TextureDesc desc = target_desc(format, 8, 6);
        Owned<rhi::Texture> source = texture(desc, data.data(), data.size());
        desc = target_desc(format, 5, 3);
        Owned<rhi::Texture> destination = texture(desc);
        ASSERT_TRUE(source && destination);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        ASSERT_EQ(passes.copy_color(*commands, *source, 2, 3, *destination, OPAL_CLIP_DEPTH_BACKEND_DEFAULT), OPAL_OK)
            << core::last_error_message();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<unsigned char> read(size_t(5) * 3 * texel);
        ASSERT_EQ(device().read_texture(*destination, 0, 0, read.data(), read.size()), OPAL_OK);
        for (uint32_t j = 0; j < 3; ++j)
            for (uint32_t i = 0; i < 5; ++i)
                ASSERT_EQ(0, std::memcmp(&read[(size_t(j) * 5 + i) * texel], &data[(size_t(j + 3) * 8 + i + 2) * texel], texel))
                    << "texel " << i << "," << j;
    }
}

// downsample_depth: each texel is the nearest linear depth of its k x k block of pixels inside
// the viewport (blocks overhanging its right and top edges count only the pixels inside), for
// both clip conventions and k = 2 and 4; "no geometry" without host depth and for depths behind
// the eye.
TEST_P(RhiTest, ScreenDownsampleDepthKeepsTheNearestLinearDepthOfEachBlock) {
    screen::Passes passes(context(), device());
    const uint32_t width = 12, height = 9;
    std::vector<float> window(size_t(width) * height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x)
            window[size_t(y) * width + x] = 0.55f + 0.4f * float((x * 7 + y * 5) % 11) / 11.0f;
    window[size_t(4) * width + 6] = 1.0f;  // the far plane
    rhi::TextureDesc desc = target_desc(rhi::Format::R32Float, width, height);
    Owned<rhi::Texture> depth = texture(desc, window.data(), window.size() * sizeof(float));
    ASSERT_TRUE(depth);
    rhi::Viewport viewport;
    viewport.x = 1;
    viewport.y = 2;
    viewport.width = 10;  // 10 x 7 pixels from (1, 2): blocks of 4 overhang both edges
    viewport.height = 7;
    for (bool zero_to_one : {true, false})
        for (uint32_t k : {2u, 4u})
            for (bool host_depth : {true, false}) {
                SCOPED_TRACE(testing::Message() << (zero_to_one ? "[0, 1]" : "[-1, 1]") << " k " << k
                                                << (host_depth ? "" : " without depth"));
                const rhi::FrameView view = perspective_view(zero_to_one, viewport);
                const uint32_t low_w = (10 + k - 1) / k, low_h = (7 + k - 1) / k;
                Owned<rhi::Texture> nearest = texture(target_desc(rhi::Format::R32Float, low_w, low_h));
                ASSERT_TRUE(nearest);
                rhi::CommandList* commands = nullptr;
                ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
                ASSERT_EQ(passes.downsample_depth(*commands, view, *depth, host_depth, k, *nearest), OPAL_OK)
                    << core::last_error_message();
                ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
                std::vector<float> read(size_t(low_w) * low_h);
                ASSERT_EQ(device().read_texture(*nearest, 0, 0, read.data(), read.size() * sizeof(float)), OPAL_OK);
                for (uint32_t j = 0; j < low_h; ++j)
                    for (uint32_t i = 0; i < low_w; ++i) {
                        double expected = kNoGeometry;
                        for (uint32_t dy = 0; dy < k && host_depth; ++dy)
                            for (uint32_t dx = 0; dx < k; ++dx) {
                                const uint32_t x = 1 + k * i + dx, y = 2 + k * j + dy;
                                if (x >= 11 || y >= 9) continue;  // outside the viewport
                                expected = std::min(expected, linear_depth(view, x + 0.5, y + 0.5,
                                                                           window[size_t(y) * width + x]));
                            }
                        const float got = read[size_t(j) * low_w + i];
                        if (expected >= kNoGeometry)
                            EXPECT_EQ(got, kNoGeometry) << "block " << i << "," << j;
                        else
                            EXPECT_NEAR(got, expected, 2e-5 * expected) << "block " << i << "," << j;
                    }
            }
}

}  // namespace opal::test
