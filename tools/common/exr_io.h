// OpenEXR loading for the tools: an HDR environment map as linear float RGB, ready for
// opal_sh_project_equirect (row 0 is the top row of the picture, i.e. the map's +Z pole in
// opal_prt.h's equirectangular convention).
//
// Channels: R, G and B (any of HALF, FLOAT or UINT, converted to float); a luminance-only file
// (Y) fills all three; a missing chroma channel reads as 0. Alpha and other channels are ignored.
// Scan-line and tiled single-part files, every OpenEXR compression. Non-finite texels are
// replaced by 0 and counted.
//
// ERRORS: a file that is not OpenEXR, is truncated or corrupt, or has more than 2^28 pixels
// makes the loader return false with a message naming the file; *image is then unchanged.
// THREADING: no shared state of ours (OpenEXR's global thread pool is used for decoding).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace opal::tools {

struct HdrImage {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<float> rgb;          // width * height * 3, row 0 = top of the picture
    uint64_t non_finite_texels = 0;  // texels that held NaN or infinity (now 0)
};

// Loads the OpenEXR file at `path`. Returns false with *error on failure.
bool load_exr(const std::string& path, HdrImage* image, std::string* error);

// Loads an OpenEXR file from `size` bytes at `data`; `name` prefixes the error messages.
bool load_exr_from_memory(const void* data, size_t size, const std::string& name, HdrImage* image,
                          std::string* error);

// Writes `image` as an uncompressed FLOAT RGB OpenEXR file (for tests and tools). Returns false
// with *error on failure.
bool write_exr(const std::string& path, const HdrImage& image, std::string* error);

}  // namespace opal::tools
