// Float RGBA images for tools and tests: PNG output and tolerance-based comparison.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace opal::tools {

// RGBA float pixels, row 0 first. Row 0 is NDC y = -1 (the bottom of the picture), so PNG
// output flips rows to show the image upright.
struct Image {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<float> rgba;  // width * height * 4

    Image() = default;
    Image(uint32_t w, uint32_t h) : width(w), height(h), rgba(size_t(w) * h * 4, 0.0f) {}
    float* at(uint32_t x, uint32_t y) { return &rgba[(size_t(y) * width + x) * 4]; }
    const float* at(uint32_t x, uint32_t y) const { return &rgba[(size_t(y) * width + x) * 4]; }
};

// A one-channel image (depth, distances) viewed as an Image with the value in RGB, alpha 1.
Image image_from_scalar(uint32_t width, uint32_t height, const std::vector<float>& values, float scale, float bias);

// Writes an 8-bit PNG: values clamped to [0,1] after `exposure` (linear, no tone curve),
// rows flipped so row 0 is at the bottom. Returns false with *error on failure.
bool write_png(const std::string& path, const Image& image, float exposure, std::string* error);

struct Comparison {
    double max_abs_diff = 0;          // over all channels and pixels
    double failing_fraction = 0;      // pixels with any channel above the tolerance
    uint64_t failing_pixels = 0;
    double rmse = 0;                  // over all channels
    bool passed = false;
};

// Compares `actual` with `expected`: a pixel fails when any of its first `channels` channels
// differs by more than `max_abs_diff`; the comparison passes when the failing fraction is at
// most `max_failing_fraction`. `diff` (optional) receives |actual - expected| scaled by `diff_scale`.
Comparison compare_images(const Image& actual, const Image& expected, uint32_t channels, double max_abs_diff,
                          double max_failing_fraction, Image* diff, float diff_scale);

}  // namespace opal::tools
