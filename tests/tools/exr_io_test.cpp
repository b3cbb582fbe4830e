// Tests of the tools' OpenEXR loader (tools/common/exr_io.h): a FLOAT RGB round trip with known
// texels, the row order (row 0 = top), non-finite texels, and corrupt files giving errors.
#include "common/exr_io.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

using opal::tools::HdrImage;

namespace {

std::filesystem::path temp_file(const std::string& name) {
    return std::filesystem::temp_directory_path() / ("opal_exr_io_" + std::to_string(::getpid()) + "_" + name);
}

HdrImage ramp(uint32_t width, uint32_t height) {
    HdrImage image;
    image.width = width;
    image.height = height;
    image.rgb.resize(size_t(width) * height * 3);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c)
                image.rgb[(size_t(y) * width + x) * 3 + c] = float(y * 100 + x) + 0.25f * float(c) + 1e3f * float(c == 2);
    return image;
}

std::vector<char> read_all(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(ToolExr, FloatRoundTripKeepsTexelsAndRowOrder) {
    const HdrImage image = ramp(7, 3);
    const std::filesystem::path path = temp_file("ramp.exr");
    std::string error;
    ASSERT_TRUE(opal::tools::write_exr(path.string(), image, &error)) << error;
    HdrImage loaded;
    ASSERT_TRUE(opal::tools::load_exr(path.string(), &loaded, &error)) << error;
    EXPECT_EQ(loaded.width, 7u);
    EXPECT_EQ(loaded.height, 3u);
    EXPECT_EQ(loaded.non_finite_texels, 0u);
    EXPECT_EQ(loaded.rgb, image.rgb);  // FLOAT channels: bit-exact
    // Texel (x = 4, y = 2): row 2 of the file is row 2 of the image (row 0 = top).
    EXPECT_EQ(loaded.rgb[(2 * 7 + 4) * 3 + 0], 204.0f);
    EXPECT_EQ(loaded.rgb[(2 * 7 + 4) * 3 + 2], 1204.5f);
    std::filesystem::remove(path);
}

TEST(ToolExr, NonFiniteTexelsBecomeZeroAndAreCounted) {
    HdrImage image = ramp(4, 2);
    image.rgb[3 * 3 + 1] = std::numeric_limits<float>::infinity();
    image.rgb[5 * 3 + 0] = std::nanf("");
    const std::filesystem::path path = temp_file("nan.exr");
    std::string error;
    ASSERT_TRUE(opal::tools::write_exr(path.string(), image, &error)) << error;
    HdrImage loaded;
    ASSERT_TRUE(opal::tools::load_exr(path.string(), &loaded, &error)) << error;
    EXPECT_EQ(loaded.non_finite_texels, 2u);
    EXPECT_EQ(loaded.rgb[3 * 3 + 1], 0.0f);
    EXPECT_EQ(loaded.rgb[5 * 3 + 0], 0.0f);
    EXPECT_EQ(loaded.rgb[3 * 3 + 0], image.rgb[3 * 3 + 0]);
    std::filesystem::remove(path);
}

TEST(ToolExr, CorruptFilesGiveErrors) {
    const std::filesystem::path path = temp_file("cut.exr");
    std::string error;
    ASSERT_TRUE(opal::tools::write_exr(path.string(), ramp(16, 8), &error)) << error;
    const std::vector<char> bytes = read_all(path);
    std::filesystem::remove(path);
    ASSERT_GT(bytes.size(), 100u);
    HdrImage image;
    image.width = 99;
    // Cut anywhere inside the header or the pixel data.
    for (size_t size = 1; size < bytes.size(); size += 7) {
        error.clear();
        EXPECT_FALSE(opal::tools::load_exr_from_memory(bytes.data(), size, "cut.exr", &image, &error)) << size;
        EXPECT_EQ(error.rfind("cut.exr: ", 0), 0u) << error;
    }
    EXPECT_EQ(image.width, 99u);  // unchanged on failure
    const char junk[] = "not an exr file, just text";
    EXPECT_FALSE(opal::tools::load_exr_from_memory(junk, sizeof(junk), "junk", &image, &error));
    EXPECT_FALSE(opal::tools::load_exr_from_memory(nullptr, 0, "empty", &image, &error));
    EXPECT_NE(error.find("no data"), std::string::npos);
    EXPECT_FALSE(opal::tools::load_exr("/nonexistent/x.exr", &image, &error));
    EXPECT_NE(error.find("cannot open"), std::string::npos);
}
