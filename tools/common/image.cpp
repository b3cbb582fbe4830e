#include "common/image.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>

namespace opal::tools {

Image image_from_scalar(uint32_t width, uint32_t height, const std::vector<float>& values, float scale, float bias) {
    Image image(width, height);
    for (size_t i = 0; i < size_t(width) * height; ++i) {
        const float v = values[i] * scale + bias;
        image.rgba[i * 4 + 0] = image.rgba[i * 4 + 1] = image.rgba[i * 4 + 2] = v;
        image.rgba[i * 4 + 3] = 1.0f;
    }
    return image;
}

bool write_png(const std::string& path, const Image& image, float exposure, std::string* error) {
    std::vector<unsigned char> bytes(size_t(image.width) * image.height * 4);
    for (uint32_t y = 0; y < image.height; ++y) {
        const uint32_t out_row = image.height - 1 - y;
        for (uint32_t x = 0; x < image.width; ++x)
            for (int c = 0; c < 4; ++c) {
                float v = image.at(x, y)[c] * (c < 3 ? exposure : 1.0f);
                if (!std::isfinite(v)) v = 0;
                v = std::clamp(v, 0.0f, 1.0f);
                bytes[(size_t(out_row) * image.width + x) * 4 + c] = static_cast<unsigned char>(std::lround(v * 255.0f));
            }
    }
    if (!stbi_write_png(path.c_str(), int(image.width), int(image.height), 4, bytes.data(), int(image.width * 4))) {
        if (error) *error = "cannot write " + path;
        return false;
    }
    return true;
}

Comparison compare_images(const Image& actual, const Image& expected, uint32_t channels, double max_abs_diff,
                          double max_failing_fraction, Image* diff, float diff_scale) {
    Comparison result;
    if (actual.width != expected.width || actual.height != expected.height) {
        result.max_abs_diff = INFINITY;
        result.failing_fraction = 1.0;
        return result;
    }
    if (diff) *diff = Image(actual.width, actual.height);
    double sum_sq = 0;
    const size_t pixels = size_t(actual.width) * actual.height;
    for (size_t i = 0; i < pixels; ++i) {
        bool failing = false;
        for (uint32_t c = 0; c < channels; ++c) {
            const double a = actual.rgba[i * 4 + c], e = expected.rgba[i * 4 + c];
            double d = std::fabs(a - e);
            if (std::isnan(d)) d = INFINITY;
            result.max_abs_diff = std::max(result.max_abs_diff, d);
            sum_sq += std::isfinite(d) ? d * d : 1e30;
            if (d > max_abs_diff) failing = true;
            if (diff) diff->rgba[i * 4 + c] = float(d) * diff_scale;
        }
        if (diff) diff->rgba[i * 4 + 3] = 1.0f;
        if (failing) ++result.failing_pixels;
    }
    result.failing_fraction = pixels ? double(result.failing_pixels) / double(pixels) : 0.0;
    result.rmse = pixels ? std::sqrt(sum_sq / double(pixels * channels)) : 0.0;
    result.passed = result.failing_fraction <= max_failing_fraction;
    return result;
}

}  // namespace opal::tools
