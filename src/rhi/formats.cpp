#include "rhi.h"

namespace opal::rhi {

bool is_depth_format(Format format) {
    return format == Format::Depth16 || format == Format::Depth24Stencil8 || format == Format::Depth32Float ||
           format == Format::Depth32FloatStencil8;
}

uint32_t mip_extent(uint32_t extent, uint32_t mip) { return mip < 32 && extent >> mip > 0 ? extent >> mip : 1; }

bool has_stencil(Format format) { return format == Format::Depth24Stencil8 || format == Format::Depth32FloatStencil8; }

uint32_t readback_texel_bytes(Format format) {
    switch (format) {
        case Format::RGBA8Unorm:
        case Format::RGBA8Srgb:
        case Format::BGRA8Unorm:
        case Format::BGRA8Srgb: return 4;
        case Format::RGBA16Float: return 8;
        case Format::RGBA32Float: return 16;
        case Format::R32Float: return 4;
        case Format::Depth16:
        case Format::Depth24Stencil8:
        case Format::Depth32Float:
        case Format::Depth32FloatStencil8: return 4;  // depth reads back as float
        case Format::Undefined: break;
    }
    return 0;
}

uint32_t storage_texel_bytes(Format format) {
    switch (format) {
        case Format::Depth16: return 2;
        case Format::Depth32FloatStencil8: return 8;
        default: return readback_texel_bytes(format);
    }
}

const char* format_name(Format format) {
    switch (format) {
        case Format::Undefined: return "undefined";
        case Format::RGBA8Unorm: return "rgba8_unorm";
        case Format::RGBA8Srgb: return "rgba8_srgb";
        case Format::BGRA8Unorm: return "bgra8_unorm";
        case Format::BGRA8Srgb: return "bgra8_srgb";
        case Format::RGBA16Float: return "rgba16_float";
        case Format::RGBA32Float: return "rgba32_float";
        case Format::R32Float: return "r32_float";
        case Format::Depth16: return "depth16";
        case Format::Depth24Stencil8: return "depth24_stencil8";
        case Format::Depth32Float: return "depth32_float";
        case Format::Depth32FloatStencil8: return "depth32_float_stencil8";
    }
    return "unknown";
}

}  // namespace opal::rhi
