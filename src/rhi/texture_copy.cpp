// The rules of CommandList::copy_texture, shared by every backend.
#include "rhi.h"

#include <cstdarg>
#include <cstdio>

namespace opal::rhi {
namespace {

uint32_t mip_size(uint32_t size, uint32_t mip) { return size >> mip > 0 ? size >> mip : 1; }

__attribute__((format(printf, 4, 5))) Result refuse(char* why, size_t why_size, Result result, const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(why, why_size, format, args);
    va_end(args);
    return result;
}

}  // namespace

Result check_texture_copy(const Texture& source, const Texture& destination, const TextureCopy& region,
                          bool in_render_pass, TextureCopy* resolved, char* why, size_t why_size) {
    const TextureDesc& src = source.desc();
    const TextureDesc& dst = destination.desc();
    if (in_render_pass)
        return refuse(why, why_size, OPAL_ERROR_INVALID_STATE, "copy_texture: not allowed inside a render pass");
    if (&source == &destination)
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "copy_texture: a texture cannot be copied onto itself");
    if (destination.is_host_texture())
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "copy_texture: the destination is a host texture (import_texture), which may be a source only");
    if (src.type != TextureType::Texture2D || dst.type != TextureType::Texture2D)
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "copy_texture: only 2D textures are copied (source type %u, "
                      "destination type %u)", unsigned(src.type), unsigned(dst.type));
    if (src.format != dst.format)
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "copy_texture: the source is %s and the destination %s; both must have the same format",
                      format_name(src.format), format_name(dst.format));
    if (region.src_mip >= src.mip_levels || region.dst_mip >= dst.mip_levels)
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "copy_texture: src_mip %u of %u mips or dst_mip %u of %u mips does not exist", region.src_mip,
                      src.mip_levels, region.dst_mip, dst.mip_levels);
    const uint32_t src_w = mip_size(src.width, region.src_mip), src_h = mip_size(src.height, region.src_mip);
    const uint32_t dst_w = mip_size(dst.width, region.dst_mip), dst_h = mip_size(dst.height, region.dst_mip);
    TextureCopy copy = region;
    if (copy.width == 0) copy.width = src_w > copy.src_x ? src_w - copy.src_x : 0;
    if (copy.height == 0) copy.height = src_h > copy.src_y ? src_h - copy.src_y : 0;
    const auto inside = [](uint32_t x, uint32_t y, uint32_t w, uint32_t h, uint32_t width, uint32_t height) {
        return uint64_t(x) + w <= width && uint64_t(y) + h <= height;
    };
    if (copy.width == 0 || copy.height == 0 || !inside(copy.src_x, copy.src_y, copy.width, copy.height, src_w, src_h) ||
        !inside(copy.dst_x, copy.dst_y, copy.width, copy.height, dst_w, dst_h))
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "copy_texture: the %ux%u rectangle from (%u, %u) of source mip %u (%ux%u) to (%u, %u) of "
                      "destination mip %u (%ux%u) must lie inside both mips",
                      copy.width, copy.height, copy.src_x, copy.src_y, copy.src_mip, src_w, src_h, copy.dst_x,
                      copy.dst_y, copy.dst_mip, dst_w, dst_h);
    *resolved = copy;
    return OPAL_OK;
}

}  // namespace opal::rhi
