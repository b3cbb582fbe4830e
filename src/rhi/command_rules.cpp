// The rules of the command list's texture commands (copy_texture, begin_render_pass's
// attachments, generate_mips), checked once here for every backend.
#include "rhi.h"

#include <cstdarg>
#include <cstdio>

namespace opal::rhi {
namespace {

__attribute__((format(printf, 4, 5))) Result refuse(char* why, size_t why_size, Result result, const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(why, why_size, format, args);
    va_end(args);
    return result;
}

// The layers an attachment may select at `mip`: cube faces, the mip's slices of a 3D texture.
uint32_t attachment_layers(const TextureDesc& desc, uint32_t mip) {
    switch (desc.type) {
        case TextureType::Cube: return 6;
        case TextureType::Texture3D: return mip_extent(desc.depth, mip);
        case TextureType::Texture2D: break;
    }
    return 1;
}

const char* type_name(TextureType type) {
    switch (type) {
        case TextureType::Texture2D: return "2D";
        case TextureType::Texture3D: return "3D";
        case TextureType::Cube: return "cube";
    }
    return "unknown";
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
    const uint32_t src_w = mip_extent(src.width, region.src_mip), src_h = mip_extent(src.height, region.src_mip);
    const uint32_t dst_w = mip_extent(dst.width, region.dst_mip), dst_h = mip_extent(dst.height, region.dst_mip);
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

Result check_render_pass(const RenderPassDesc& desc, bool in_render_pass, RenderPassExtent* extent, uint32_t* id,
                         char* why, size_t why_size) {
    *id = OPAL_MESSAGE_INTERNAL_RULE;
    if (in_render_pass)
        return refuse(why, why_size, OPAL_ERROR_INVALID_STATE, "begin_render_pass: a render pass is already open");
    if (desc.color_count > kMaxColorTargets || (desc.color_count == 0 && !desc.depth.texture))
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "begin_render_pass: %u colour attachments%s; 1..%u colours or a depth attachment are needed",
                      desc.color_count, desc.depth.texture ? "" : " and no depth", kMaxColorTargets);
    RenderPassExtent found;
    char what[32];
    // One attachment: `index` is its colour index, kMaxColorTargets for the depth attachment.
    auto check = [&](const Texture* texture, uint32_t mip, uint32_t layer, uint32_t index) {
        const bool depth = index == kMaxColorTargets;
        if (depth)
            std::snprintf(what, sizeof(what), "the depth attachment");
        else
            std::snprintf(what, sizeof(what), "colors[%u]", index);
        if (!texture) {
            *id = OPAL_MESSAGE_NULL_ARGUMENT;
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "begin_render_pass: %s.texture is NULL", what);
        }
        const TextureDesc& t = texture->desc();
        if (is_depth_format(t.format) != depth) {
            *id = OPAL_MESSAGE_UNSUPPORTED_FORMAT;
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "begin_render_pass: %s has format %s; a %s format is needed",
                          what, format_name(t.format), depth ? "depth" : "colour");
        }
        const uint32_t usage = depth ? kTextureDepthTarget : kTextureColorTarget;
        if (!(t.usage & usage) || texture->is_host_texture())
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                          "begin_render_pass: %s was not created as a %s target (usage 0x%x)", what,
                          depth ? "depth" : "colour", t.usage);
        if (texture->is_host_target() && (mip != 0 || layer != 0))
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                          "begin_render_pass: %s selects mip %u, layer %u of a host frame target, which has only "
                          "mip 0, layer 0", what, mip, layer);
        if (mip >= t.mip_levels || layer >= attachment_layers(t, mip))
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                          "begin_render_pass: %s selects mip %u, layer %u of a %s texture with %u mips and %u layers "
                          "at that mip; the mip and layer must exist",
                          what, mip, layer, type_name(t.type), t.mip_levels,
                          mip < t.mip_levels ? attachment_layers(t, mip) : 0u);
        const uint32_t width = mip_extent(t.width, mip), height = mip_extent(t.height, mip);
        if (found.width == 0) {
            found = {width, height};
        } else if (width != found.width || height != found.height) {
            *id = OPAL_MESSAGE_TARGET_MISMATCH;
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                          "begin_render_pass: %s is %ux%u at mip %u, the attachments before it %ux%u; all attachments "
                          "must have the same extent",
                          what, width, height, mip, found.width, found.height);
        }
        return Result(OPAL_OK);
    };
    for (uint32_t i = 0; i < desc.color_count; ++i)
        if (Result result = check(desc.colors[i].texture, desc.colors[i].mip, desc.colors[i].layer, i); result != OPAL_OK)
            return result;
    if (desc.depth.texture) {
        if (Result result = check(desc.depth.texture, desc.depth.mip, desc.depth.layer, kMaxColorTargets); result != OPAL_OK)
            return result;
        if (desc.depth.read_only && desc.depth.load == LoadOp::Clear)
            return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                          "begin_render_pass: a read-only depth attachment cannot be cleared");
    }
    const Viewport& v = desc.viewport;
    if (!(v.width >= 0 && v.height >= 0) || (v.width == 0) != (v.height == 0) || !(v.min_depth >= 0 && v.max_depth <= 1))
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "begin_render_pass: viewport %gx%g with depths [%g, %g]; it must be 0x0 (the whole attachment) "
                      "or positive, with depths in [0, 1]",
                      double(v.width), double(v.height), double(v.min_depth), double(v.max_depth));
    if (uint32_t(desc.clip_depth) > OPAL_CLIP_DEPTH_ZERO_TO_ONE) {
        *id = OPAL_MESSAGE_ENUM_OUT_OF_RANGE;
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "begin_render_pass: clip_depth %u is not an opal_clip_depth",
                      uint32_t(desc.clip_depth));
    }
    *extent = found;
    return OPAL_OK;
}

Result check_generate_mips(const Texture& texture, bool in_render_pass, char* why, size_t why_size) {
    const TextureDesc& t = texture.desc();
    if (in_render_pass)
        return refuse(why, why_size, OPAL_ERROR_INVALID_STATE, "generate_mips: not allowed inside a render pass");
    if (texture.is_host_target())
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT, "generate_mips: the texture is a host %s, which Opal "
                      "does not write mips of", texture.is_host_texture() ? "texture (import_texture)" : "frame target");
    if (is_depth_format(t.format))
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "generate_mips: %s is a depth format; only colour textures have generated mips", format_name(t.format));
    if (!(t.usage & kTextureGenerateMips))
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "generate_mips: the texture was not created with kTextureGenerateMips (usage 0x%x)", t.usage);
    if (t.mip_levels < 2)
        return refuse(why, why_size, OPAL_ERROR_INVALID_ARGUMENT,
                      "generate_mips: the texture has %u mip level; mip_levels > 1 is needed", t.mip_levels);
    return OPAL_OK;
}

}  // namespace opal::rhi
