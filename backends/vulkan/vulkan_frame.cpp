// Frames in the host's targets: validation of opal_vulkan_frame_targets, wrapping the host's
// images, and the final layout transitions. Nothing here submits or waits.
#include "vulkan_device.h"
#include "vulkan_formats.h"

#include "core/context.h"
#include "core/structs.h"
#include "rhi/host_resources.h"

#include <cstddef>
#include <cstdio>

namespace opal::backends::vulkan {

namespace {

const char* layout_rule(VkImageLayout before, VkImageLayout after) {
    if (!is_known_layout(before)) return "layout_before is not a VkImageLayout value";
    if (!is_known_layout(after)) return "layout_after is not a VkImageLayout value";
    if (after == VK_IMAGE_LAYOUT_UNDEFINED || after == VK_IMAGE_LAYOUT_PREINITIALIZED)
        return "layout_after must not be UNDEFINED or PREINITIALIZED";
    return nullptr;
}

}  // namespace

core::Result VulkanDevice::wrap_host_image(const opal_vulkan_image& image, rhi::Format format, bool depth,
                                           Owned<VulkanTexture>* out) {
    rhi::TextureDesc desc;
    desc.type = rhi::TextureType::Texture2D;
    desc.format = format;
    desc.width = image.width;
    desc.height = image.height;
    // Both may be sampled by modules (the particles' host depth, the heat shimmer's colour):
    // the host's image then needs VK_IMAGE_USAGE_SAMPLED_BIT, as their headers say.
    desc.usage = (depth ? rhi::kTextureDepthTarget : rhi::kTextureColorTarget) | rhi::kTextureSampled;
    desc.debug_name = depth ? "host depth target" : "host colour target";
    auto texture = core::make_owned<VulkanTexture>(context_.allocator(), *this, desc, true);
    if (!texture)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "allocating the host target wrapper failed");
    texture->image = image.image;
    texture->format = image.format;
    texture->attachment_view = image.view;
    // Modules sample host targets through the host's view (for depth a single-aspect view:
    // Vulkan samples one aspect at a time).
    texture->sampled_view = image.view;
    texture->at(0, 0) = {image.layout_before, host_entry_state(image.layout_before, depth)};
    *out = std::move(texture);
    return OPAL_OK;
}

core::Result VulkanDevice::begin_frame(const opal_frame_desc& frame, rhi::Frame* out) {
    *out = rhi::Frame{};
    if (frame_open_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "begin_frame called while a frame is open (end_frame first)");
    const void* chained = nullptr;
    OPAL_TRY(rhi::find_backend_struct(context_, rhi::BackendKind::Vulkan, frame.header.next, "frame->header.next",
                                      rhi::BackendStruct::FrameTargets, true, &chained));
    opal_vulkan_frame_targets targets;
    // Version 0.1 ended before frame_index; an older caller's struct means frame_index 0.
    OPAL_TRY(core::read_struct(&context_, chained, OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS,
                               offsetof(opal_vulkan_frame_targets, frame_index),
                               "frame->header.next (opal_vulkan_frame_targets)", &targets));
    if (targets.header.next)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                          "opal_vulkan_frame_targets.header.next must be NULL (no extensions are defined)");
    if (!targets.command_buffer)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "opal_vulkan_frame_targets.command_buffer must not be NULL");

    struct Target {
        const opal_vulkan_image& image;
        const char* name;
        bool depth;
    };
    const Target checks[2] = {{targets.color, "opal_vulkan_frame_targets.color", false},
                              {targets.depth, "opal_vulkan_frame_targets.depth", true}};
    rhi::Format formats[2] = {};
    for (int i = 0; i < 2; ++i) {
        const opal_vulkan_image& image = checks[i].image;
        const char* name = checks[i].name;
        if (!image.image || !image.view)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                              "%s.%s must not be VK_NULL_HANDLE", name, image.image ? "view" : "image");
        if (image.width == 0 || image.height == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "%s is %ux%u; width and height must be > 0", name, image.width, image.height);
        formats[i] = checks[i].depth ? from_vk_depth_format(image.format) : from_vk_color_format(image.format);
        if (formats[i] == rhi::Format::Undefined)
            return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "%s.format is VkFormat %d, which Opal does not render to (see opal_vulkan_frame_targets)",
                              name, static_cast<int>(image.format));
        if (const char* why = layout_rule(image.layout_before, image.layout_after))
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                              "%s: %s (layout_before %d, layout_after %d)", name, why,
                              static_cast<int>(image.layout_before), static_cast<int>(image.layout_after));
    }
    if (targets.color.width != targets.depth.width || targets.color.height != targets.depth.height)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH,
                          "the colour target is %ux%u but the depth target is %ux%u; they must match",
                          targets.color.width, targets.color.height, targets.depth.width, targets.depth.height);

    OPAL_TRY(advance_frame(targets.frame_index));
    Owned<VulkanTexture> color, depth;
    OPAL_TRY(wrap_host_image(targets.color, formats[0], false, &color));
    OPAL_TRY(wrap_host_image(targets.depth, formats[1], true, &depth));
    frame_color_ = std::move(color);
    frame_depth_ = std::move(depth);
    frame_color_before_ = targets.color.layout_before;
    frame_depth_before_ = targets.depth.layout_before;
    frame_color_after_ = targets.color.layout_after;
    frame_depth_after_ = targets.depth.layout_after;
    frame_list_.reset(targets.command_buffer, true);
    frame_open_ = true;
    frames_recorded_ = true;
    frame_abandoned_ = false;

    out->commands = &frame_list_;
    out->targets.color = frame_color_.get();
    out->targets.depth = frame_depth_.get();
    out->targets.width = targets.color.width;
    out->targets.height = targets.color.height;
    return OPAL_OK;
}

core::Result VulkanDevice::end_frame() {
    if (!frame_open_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "end_frame called without begin_frame");
    frame_open_ = false;
    // The host's command buffer must come back valid whatever happened: an open pass is closed.
    const bool pass_left_open = frame_list_.in_render_pass();
    if (pass_left_open) frame_list_.end_render_pass();
    const core::Result status = frame_list_.status();
    // The barriers from Opal's last use of each host image to the host's next one, which the
    // final layout stands for, recorded with what the frame's last commands left queued.
    // An image Opal never touched in its layout needs none.
    auto hand_back = [&](VulkanTexture& texture, VkImageLayout before, VkImageLayout after) {
        const bool depth = rhi::is_depth_format(texture.desc().format);
        const VulkanTexture::Subresource& state = texture.at(0, 0);
        if (after == before && state.layout == before && same_state(state.sync, host_entry_state(before, depth)))
            return;
        frame_list_.use_image(texture, host_image_access(after, depth));
    };
    if (status == OPAL_OK && !pass_left_open && !frame_abandoned_) {
        hand_back(*frame_color_, frame_color_before_, frame_color_after_);
        hand_back(*frame_depth_, frame_depth_before_, frame_depth_after_);
    } else {
        // A failing Opal call changes nothing the host owns, so its images go back to
        // layout_before (the C ABI ends every frame it began, and abandons it when a check
        // after begin_frame failed). UNDEFINED needs no transition: the host may assume any
        // layout.
        auto restore = [&](VulkanTexture& texture, VkImageLayout before) {
            if (before != VK_IMAGE_LAYOUT_UNDEFINED) hand_back(texture, before, before);
        };
        restore(*frame_color_, frame_color_before_);
        restore(*frame_depth_, frame_depth_before_);
    }
    frame_list_.flush_barriers();
    char message[256] = {};
    std::snprintf(message, sizeof(message), "%s", frame_list_.error_message());
    const uint32_t id = frame_list_.error_id();
    frame_list_.reset(VK_NULL_HANDLE, false);
    frame_color_.reset();
    frame_depth_.reset();
    if (status != OPAL_OK)
        return core::fail(&context_, status, id, "the frame's commands are incomplete: %s", message);
    if (pass_left_open)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "end_frame: a render pass was still open (closed now; the images are back in layout_before)");
    return OPAL_OK;
}

}  // namespace opal::backends::vulkan
