// Buffers, textures and samplers: creation with initial data and the blocking transfers.
#include "vulkan_device.h"
#include "vulkan_formats.h"

#include "core/context.h"

#include <algorithm>
#include <cstring>
#include <new>

namespace opal::backends::vulkan {

namespace {

// A host-visible buffer that lives for one blocking transfer (completed when it is destroyed).
struct Staging {
    VulkanDevice* device = nullptr;
    VkBuffer buffer = VK_NULL_HANDLE;
    MemoryAllocation memory;
    void* mapped = nullptr;

    ~Staging() {
        if (!device) return;
        if (buffer) device->vk().vkDestroyBuffer(device->device(), buffer, device->allocator());
        device->free_memory(memory);
    }
};

core::Result create_staging(VulkanDevice& device, uint64_t size, Staging* out) {
    const Functions& vk = device.vk();
    out->device = &device;
    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    OPAL_TRY(vk_check(device.context(), vk.vkCreateBuffer(device.device(), &info, device.allocator(), &out->buffer),
                      "vkCreateBuffer (staging)"));
    // Cached memory makes read-back faster where the driver offers it coherent.
    OPAL_TRY(device.bind_memory(out->buffer, VK_NULL_HANDLE,
                                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                VK_MEMORY_PROPERTY_HOST_CACHED_BIT, "a staging buffer", &out->memory));
    out->mapped = out->memory.mapped;  // host-visible, coherent memory is always mapped
    return OPAL_OK;
}

// The barrier that makes a copy into staging memory visible to the host's reads after the
// fence wait (a fence orders execution but makes nothing visible to the host).
void staging_to_host(BarrierBatch& barriers) {
    SyncState staging;
    barriers.buffer_written(staging, {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT},
                            {VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT});
}

uint32_t mip_extent(uint32_t extent, uint32_t level) {
    uint32_t value = extent >> level;
    return value ? value : 1;
}

uint32_t max_mip_levels(const rhi::TextureDesc& desc) {
    uint32_t largest = desc.width > desc.height ? desc.width : desc.height;
    if (desc.type == rhi::TextureType::Texture3D && desc.depth > largest) largest = desc.depth;
    uint32_t levels = 1;
    while (largest > 1) {
        largest >>= 1;
        ++levels;
    }
    return levels;
}

core::Result check_range(const core::Context& context, const rhi::Buffer& buffer, uint64_t offset, uint64_t size,
                         const void* data, const char* call) {
    if (buffer.is_host_buffer())
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: the buffer belongs to the host; Opal only binds host buffers", call);
    if (size > 0 && !data)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s: data must not be NULL",
                          call);
    const uint64_t capacity = buffer.desc().size;
    if (offset > capacity || size > capacity - offset)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: bytes [%llu, %llu) lie outside the %llu-byte buffer", call,
                          static_cast<unsigned long long>(offset), static_cast<unsigned long long>(offset + size),
                          static_cast<unsigned long long>(capacity));
    return OPAL_OK;
}

}  // namespace

// Opal's own objects go through the release queue: a host command buffer recorded earlier may
// still use them (opal_vulkan.h, FRAMES IN FLIGHT).
VulkanBuffer::~VulkanBuffer() {
    if (host_buffer_) return;  // the host's VkBuffer and memory
    device_->release(VK_OBJECT_TYPE_BUFFER, buffer);
    device_->release(memory);  // its block stays mapped; dedicated memory is unmapped by freeing
    if (counted) device_->track_buffer(-1, desc_.size);
}

VulkanTexture::VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc, bool host_target, bool host_texture)
    : rhi::Texture(desc, host_target, host_texture),
      device_(&device),
      attachment_views(&device.context().allocator()) {}

VulkanTexture::~VulkanTexture() {
    if (host_target_) return;  // the host's image and view
    for (VkImageView view : storage_views) device_->release(VK_OBJECT_TYPE_IMAGE_VIEW, view);
    for (const AttachmentView& made : attachment_views) device_->release(VK_OBJECT_TYPE_IMAGE_VIEW, made.view);
    device_->release(VK_OBJECT_TYPE_IMAGE_VIEW, sampled_view);
    device_->release(VK_OBJECT_TYPE_IMAGE_VIEW, attachment_view);
    device_->release(VK_OBJECT_TYPE_IMAGE, image);
    device_->release(memory);
    if (counted_bytes) device_->track_texture(-1, counted_bytes);
}

ImageRange VulkanTexture::resolve(const ImageRange& range) const {
    ImageRange resolved = range;
    if (range.mips == VK_REMAINING_MIP_LEVELS) resolved.mips = desc_.mip_levels - range.mip;
    if (range.layers == VK_REMAINING_ARRAY_LAYERS) resolved.layers = layers - range.layer;
    return resolved;
}

bool VulkanTexture::one_layout(VkImageLayout* out) const {
    *out = subresources_[0].layout;
    for (uint32_t i = 1; i < desc_.mip_levels * layers; ++i)
        if (subresources_[i].layout != *out) return false;
    return true;
}

bool VulkanTexture::has_contents() const {
    for (uint32_t i = 0; i < desc_.mip_levels * layers; ++i)
        if (subresources_[i].layout != VK_IMAGE_LAYOUT_UNDEFINED) return true;
    return false;
}

VulkanSampler::~VulkanSampler() { device_->release(VK_OBJECT_TYPE_SAMPLER, sampler); }

core::Result VulkanDevice::copy_buffer_blocking(VkBuffer staging, VulkanBuffer& buffer, uint64_t offset, uint64_t size,
                                                bool upload) {
    VkCommandBuffer commands;
    OPAL_TRY(begin_blocking(&commands));
    const Access copy = {VK_PIPELINE_STAGE_TRANSFER_BIT, upload ? VK_ACCESS_TRANSFER_WRITE_BIT : VK_ACCESS_TRANSFER_READ_BIT};
    blocking_barriers_.buffer(buffer.sync, copy);
    blocking_barriers_.record();
    const VkBufferCopy region = {upload ? 0 : offset, upload ? offset : 0, size};
    vk_.vkCmdCopyBuffer(commands, upload ? staging : buffer.buffer, upload ? buffer.buffer : staging, 1, &region);
    if (upload) {
        blocking_barriers_.buffer_written(buffer.sync, copy, buffer_read_scope(buffer));
    } else {
        record_use(buffer.sync, copy);
        staging_to_host(blocking_barriers_);
    }
    return finish_blocking();
}

core::Result VulkanDevice::create_buffer(const rhi::BufferDesc& desc, const void* initial_data, Owned<rhi::Buffer>* out) {
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : "buffer";
    if (desc.size == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "%s: size must be > 0", name);
    const uint32_t known = rhi::kBufferVertex | rhi::kBufferIndex | rhi::kBufferUniform | rhi::kBufferStorage |
                           rhi::kBufferTransferSource | rhi::kBufferTransferDestination;
    if (desc.usage == 0 || (desc.usage & ~known))
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: usage 0x%x is empty or holds unknown bits", name, desc.usage);

    auto buffer = core::make_owned<VulkanBuffer>(context_.allocator(), *this, desc);
    if (!buffer)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);

    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc.size;
    // Transfers are always allowed: blocking reads and writes go through copies when the memory
    // is not host-visible.
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    if (desc.usage & rhi::kBufferVertex) info.usage |= VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
    if (desc.usage & rhi::kBufferIndex) info.usage |= VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
    if (desc.usage & rhi::kBufferUniform) info.usage |= VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
    if (desc.usage & rhi::kBufferStorage) info.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    OPAL_TRY(vk_check(context_, vk_.vkCreateBuffer(desc_.device, &info, desc_.allocation_callbacks, &buffer->buffer),
                      "vkCreateBuffer"));
    set_name(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(buffer->buffer), desc.debug_name);

    // Staging buffers must be mappable; everything else prefers device-local memory (on unified
    // memory and software devices that memory is mappable too, and transfers become memcpy).
    // Host-visible, coherent memory is mapped for as long as its block lives.
    const bool staging = (desc.usage & rhi::kBufferTransferSource) != 0;
    const VkMemoryPropertyFlags required =
        staging ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT : 0;
    const VkMemoryPropertyFlags preferred = staging ? 0 : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    OPAL_TRY(bind_memory(buffer->buffer, VK_NULL_HANDLE, required, preferred, name, &buffer->memory));
    buffer->mapped = buffer->memory.mapped;

    if (initial_data) {
        if (buffer->mapped) {
            // A new buffer: the GPU cannot be using it, and the next submission sees host writes.
            std::memcpy(buffer->mapped, initial_data, desc.size);
        } else {
            Staging staging_buffer;
            OPAL_TRY(create_staging(*this, desc.size, &staging_buffer));
            std::memcpy(staging_buffer.mapped, initial_data, desc.size);
            OPAL_TRY(copy_buffer_blocking(staging_buffer.buffer, *buffer, 0, desc.size, true));
        }
    }
    buffer->counted = true;
    track_buffer(1, desc.size);
    *out = core::owned_cast<rhi::Buffer>(std::move(buffer));
    return OPAL_OK;
}

core::Result VulkanDevice::import_buffer(const rhi::HostBufferDesc& desc, Owned<rhi::Buffer>* out) {
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : "host buffer";
    if (desc.handle == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: the VkBuffer is VK_NULL_HANDLE", name);
    if (desc.size == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s: the size must be given (Vulkan cannot tell a VkBuffer's size)", name);
    const uint32_t known = rhi::kBufferVertex | rhi::kBufferIndex | rhi::kBufferStorage;
    if (desc.usage == 0 || (desc.usage & ~known))
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: usage 0x%x must be vertex, index and/or storage", name, desc.usage);
    rhi::BufferDesc wrapped;
    wrapped.size = desc.size;
    wrapped.usage = desc.usage;
    auto buffer = core::make_owned<VulkanBuffer>(context_.allocator(), *this, wrapped, true);
    if (!buffer)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);
    buffer->buffer = reinterpret_cast<VkBuffer>(desc.handle);
    *out = core::owned_cast<rhi::Buffer>(std::move(buffer));
    return OPAL_OK;
}

core::Result VulkanDevice::import_texture(const rhi::HostTextureDesc& desc, Owned<rhi::Texture>* out) {
    *out = nullptr;
    // Messages name the desc's fields after `name` ("desc->vk_layout").
    const char* name = desc.debug_name ? desc.debug_name : "host texture";
    if (desc.handle == 0 || desc.view == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s->%s must not be VK_NULL_HANDLE", name, desc.handle == 0 ? "vk_image" : "vk_image_view");
    if (desc.type != rhi::TextureType::Texture2D && desc.type != rhi::TextureType::Texture3D)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "%s: only 2D and 3D host textures can be imported", name);
    const bool is_3d = desc.type == rhi::TextureType::Texture3D;
    if (desc.width == 0 || desc.height == 0 || desc.depth == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s->width x height x depth is %ux%ux%u; Vulkan cannot query an image's size, so every "
                          "extent must be given and > 0", name, desc.width, desc.height, desc.depth);
    const uint32_t limit = is_3d ? limits().maxImageDimension3D : limits().maxImageDimension2D;
    if (std::max({desc.width, desc.height, is_3d ? desc.depth : 1u}) > limit || (!is_3d && desc.depth != 1))
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_EXTENT,
                          "%s->width x height x depth is %ux%ux%u, not a %s image size on this device (at most %u per "
                          "side%s)", name, desc.width,
                          desc.height, desc.depth, is_3d ? "3D" : "2D", limit, is_3d ? "" : ", depth 1");
    const VkImageLayout layout = static_cast<VkImageLayout>(desc.vk_layout);
    if (layout != VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL && layout != VK_IMAGE_LAYOUT_GENERAL)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "%s->vk_layout is %d; the image must stay in VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL (%d) "
                          "or VK_IMAGE_LAYOUT_GENERAL (%d) while Opal samples it",
                          name, desc.vk_layout, int(VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL), int(VK_IMAGE_LAYOUT_GENERAL));
    const VkFormat format = static_cast<VkFormat>(desc.vk_format);
    if (format == VK_FORMAT_UNDEFINED)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_FORMAT_UNDEFINED,
                          "%s->vk_format is VK_FORMAT_UNDEFINED; give the view's VkFormat", name);
    // Only values of the VkFormat enum reach the driver: the single-plane formats of Vulkan 1.3
    // (1.0's 1..184, the ASTC HDR blocks and the two 4444 formats; multi-planar formats need a
    // sampler YCbCr conversion, which Opal's samplers do not have).
    const int32_t f = desc.vk_format;
    const bool known = (f >= 1 && f <= 184) || (f >= 1000066000 && f <= 1000066013) || f == 1000340000 || f == 1000340001;
    if (!known)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "%s->vk_format is %d, not a single-plane VkFormat of Vulkan 1.3", name, f);
    switch (format) {
        case VK_FORMAT_D16_UNORM:
        case VK_FORMAT_X8_D24_UNORM_PACK32:
        case VK_FORMAT_D32_SFLOAT:
        case VK_FORMAT_S8_UINT:
        case VK_FORMAT_D16_UNORM_S8_UINT:
        case VK_FORMAT_D24_UNORM_S8_UINT:
        case VK_FORMAT_D32_SFLOAT_S8_UINT:
            return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "%s->vk_format is VkFormat %d, a depth/stencil format; a colour format is needed", name,
                              desc.vk_format);
        default: break;
    }
    // Integer formats never offer linear filtering, so this refuses them too.
    VkFormatProperties properties = {};
    vk_.vkGetPhysicalDeviceFormatProperties(desc_.physical_device, format, &properties);
    const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    if ((properties.optimalTilingFeatures & needed) != needed)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s->vk_format is VkFormat %d, which this device cannot sample with linear filtering in "
                          "optimal tiling (integer formats never can)", name, desc.vk_format);
    rhi::TextureDesc wrapped;
    wrapped.type = desc.type;
    wrapped.format = from_vk_color_format(format);  // Undefined where the RHI has no such format
    wrapped.width = desc.width;
    wrapped.height = desc.height;
    wrapped.depth = is_3d ? desc.depth : 1u;
    wrapped.usage = rhi::kTextureSampled;
    auto texture = core::make_owned<VulkanTexture>(context_.allocator(), *this, wrapped, true, true);
    if (!texture)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);
    texture->image = reinterpret_cast<VkImage>(desc.handle);
    texture->sampled_view = reinterpret_cast<VkImageView>(desc.view);
    texture->format = format;
    texture->at(0, 0).layout = layout;
    texture->host_features = properties.optimalTilingFeatures;
    *out = core::owned_cast<rhi::Texture>(std::move(texture));
    return OPAL_OK;
}

core::Result VulkanDevice::write_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint64_t size) {
    OPAL_TRY(check_range(context_, buffer, offset, size, data, "write_buffer"));
    if (size == 0) return OPAL_OK;
    auto& target = static_cast<VulkanBuffer&>(buffer);
    // Frames the host already submitted may still read the buffer.
    OPAL_TRY(wait_queue_idle());
    if (target.mapped) {
        std::memcpy(static_cast<unsigned char*>(target.mapped) + offset, data, size);
        return OPAL_OK;
    }
    Staging staging;
    OPAL_TRY(create_staging(*this, size, &staging));
    std::memcpy(staging.mapped, data, size);
    return copy_buffer_blocking(staging.buffer, target, offset, size, true);
}

core::Result VulkanDevice::read_buffer(rhi::Buffer& buffer, uint64_t offset, void* data, uint64_t size) {
    OPAL_TRY(check_range(context_, buffer, offset, size, data, "read_buffer"));
    if (size == 0) return OPAL_OK;
    auto& source = static_cast<VulkanBuffer&>(buffer);
    OPAL_TRY(wait_queue_idle());
    if (source.mapped) {
        std::memcpy(data, static_cast<const unsigned char*>(source.mapped) + offset, size);
        return OPAL_OK;
    }
    Staging staging;
    OPAL_TRY(create_staging(*this, size, &staging));
    OPAL_TRY(copy_buffer_blocking(staging.buffer, source, offset, size, false));
    std::memcpy(data, staging.mapped, size);
    return OPAL_OK;
}

static core::Result check_texture_desc(const core::Context& context, const rhi::TextureDesc& desc, const char* name) {
    const bool depth = rhi::is_depth_format(desc.format);
    auto invalid = [&](const char* why) {
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE, "%s: %s", name, why);
    };
    if (desc.format == rhi::Format::Undefined || to_vk_format(desc.format) == VK_FORMAT_UNDEFINED)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s: format %u is not a texture format", name, static_cast<unsigned>(desc.format));
    if (desc.width == 0 || desc.height == 0 || desc.depth == 0 || desc.mip_levels == 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s: width %u, height %u, depth %u and mip_levels %u must all be > 0", name, desc.width,
                          desc.height, desc.depth, desc.mip_levels);
    if (desc.type != rhi::TextureType::Texture3D && desc.depth != 1) return invalid("depth must be 1 unless the type is 3D");
    if (desc.type == rhi::TextureType::Cube && desc.width != desc.height) return invalid("cube faces must be square");
    if (desc.mip_levels > max_mip_levels(desc) || desc.mip_levels > kMaxMipLevels)
        return invalid("mip_levels exceeds the full mip chain of its size");
    const uint32_t known = rhi::kTextureSampled | rhi::kTextureColorTarget | rhi::kTextureDepthTarget |
                           rhi::kTextureStorage | rhi::kTextureGenerateMips;
    if (desc.usage == 0 || (desc.usage & ~known)) return invalid("usage is empty or holds unknown bits");
    if ((desc.usage & rhi::kTextureColorTarget) && depth) return invalid("a depth format cannot be a colour target");
    if ((desc.usage & rhi::kTextureDepthTarget) && !depth) return invalid("a colour format cannot be a depth target");
    if ((desc.usage & rhi::kTextureStorage) && depth) return invalid("a depth format cannot be a storage texture");
    if ((desc.usage & rhi::kTextureGenerateMips) && depth) return invalid("a depth format cannot have generated mips");
    if (depth && desc.type == rhi::TextureType::Texture3D) return invalid("3D textures cannot have a depth format");
    return OPAL_OK;
}

core::Result VulkanDevice::create_texture(const rhi::TextureDesc& desc, const rhi::TextureData* initial_data,
                                          Owned<rhi::Texture>* out) {
    const char* name = desc.debug_name ? desc.debug_name : "texture";
    if (!out)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: create_texture out must not be NULL", name);
    *out = nullptr;
    OPAL_TRY(check_texture_desc(context_, desc, name));
    const uint32_t layers = desc.type == rhi::TextureType::Cube ? 6 : 1;
    const uint32_t texel = rhi::readback_texel_bytes(desc.format);
    const uint64_t level0_bytes = uint64_t(desc.width) * desc.height * desc.depth * layers * texel;
    if (initial_data) {
        if (rhi::is_depth_format(desc.format))
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "%s: depth textures take no initial data (render or clear them)", name);
        if (!initial_data->data || initial_data->size != level0_bytes)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "%s: initial data holds %zu bytes at %p; mip 0 of every layer needs exactly %llu", name,
                              initial_data->size, initial_data->data, static_cast<unsigned long long>(level0_bytes));
    }

    const VkFormat format = to_vk_format(desc.format);
    VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    VkFormatFeatureFlags features = VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
    if (desc.usage & rhi::kTextureSampled) {
        usage |= VK_IMAGE_USAGE_SAMPLED_BIT;
        features |= VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    }
    if (desc.usage & rhi::kTextureColorTarget) {
        usage |= VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
        features |= VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT;
    }
    if (desc.usage & rhi::kTextureDepthTarget) {
        usage |= VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        features |= VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT;
    }
    if (desc.usage & rhi::kTextureStorage) {
        usage |= VK_IMAGE_USAGE_STORAGE_BIT;
        features |= VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
    }
    if (desc.usage & rhi::kTextureGenerateMips) features |= kMipGenerationFeatures;  // transfers suffice as usage
    if ((format_features(desc.format) & features) != features)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s: the device does not support %s with usage 0x%x (optimal-tiling features 0x%x of 0x%x)",
                          name, rhi::format_name(desc.format), desc.usage, format_features(desc.format), features);

    auto texture = core::make_owned<VulkanTexture>(context_.allocator(), *this, desc, false);
    if (!texture)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);
    texture->format = format;
    texture->layers = layers;

    VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.flags = desc.type == rhi::TextureType::Cube ? VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT : 0;
    // A slice of a 3D colour target is attached through a 2D view of it.
    if (desc.type == rhi::TextureType::Texture3D && (desc.usage & rhi::kTextureColorTarget))
        info.flags |= VK_IMAGE_CREATE_2D_ARRAY_COMPATIBLE_BIT;
    info.imageType = desc.type == rhi::TextureType::Texture3D ? VK_IMAGE_TYPE_3D : VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {desc.width, desc.height, desc.depth};
    info.mipLevels = desc.mip_levels;
    info.arrayLayers = layers;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkResult created = vk_.vkCreateImage(desc_.device, &info, desc_.allocation_callbacks, &texture->image);
    if (created == VK_ERROR_FORMAT_NOT_SUPPORTED)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s: vkCreateImage does not support %s at %ux%ux%u", name, rhi::format_name(desc.format),
                          desc.width, desc.height, desc.depth);
    OPAL_TRY(vk_check(context_, created, "vkCreateImage"));
    set_name(VK_OBJECT_TYPE_IMAGE, reinterpret_cast<uint64_t>(texture->image), desc.debug_name);

    OPAL_TRY(bind_memory(VK_NULL_HANDLE, texture->image, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name,
                         &texture->memory));
    OPAL_TRY(create_texture_views(*texture));
    if (initial_data) OPAL_TRY(upload_texture(*texture, *initial_data));

    // Accounting follows rhi::storage_texel_bytes so every backend reports the same numbers.
    uint64_t bytes = 0;
    for (uint32_t level = 0; level < desc.mip_levels; ++level)
        bytes += uint64_t(mip_extent(desc.width, level)) * mip_extent(desc.height, level) *
                 mip_extent(desc.depth, level) * layers * rhi::storage_texel_bytes(desc.format);
    texture->counted_bytes = bytes;
    track_texture(1, bytes);
    *out = core::owned_cast<rhi::Texture>(std::move(texture));
    return OPAL_OK;
}

core::Result VulkanDevice::create_texture_views(VulkanTexture& texture) {
    const rhi::TextureDesc& desc = texture.desc();
    VkImageViewCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    info.image = texture.image;
    info.format = texture.format;
    info.subresourceRange.aspectMask = view_aspect(desc.format);
    auto make = [&](VkImageViewType type, uint32_t base_mip, uint32_t mips, uint32_t layer_count, VkImageView* view) {
        info.viewType = type;
        info.subresourceRange.baseMipLevel = base_mip;
        info.subresourceRange.levelCount = mips;
        info.subresourceRange.baseArrayLayer = 0;
        info.subresourceRange.layerCount = layer_count;
        return vk_check(context_, vk_.vkCreateImageView(desc_.device, &info, desc_.allocation_callbacks, view),
                        "vkCreateImageView");
    };
    const VkImageViewType whole = desc.type == rhi::TextureType::Cube        ? VK_IMAGE_VIEW_TYPE_CUBE
                                  : desc.type == rhi::TextureType::Texture3D ? VK_IMAGE_VIEW_TYPE_3D
                                                                             : VK_IMAGE_VIEW_TYPE_2D;
    if (desc.usage & rhi::kTextureSampled)
        OPAL_TRY(make(whole, 0, desc.mip_levels, texture.layers, &texture.sampled_view));
    if (desc.usage & (rhi::kTextureColorTarget | rhi::kTextureDepthTarget))
        OPAL_TRY(create_attachment_view(texture, 0, 0, &texture.attachment_view));
    if (desc.usage & rhi::kTextureStorage) {
        // Storage images are bound one mip at a time; cube faces as a 2D array (image2DArray).
        const VkImageViewType storage_type = desc.type == rhi::TextureType::Cube ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : whole;
        for (uint32_t level = 0; level < desc.mip_levels; ++level)
            OPAL_TRY(make(storage_type, level, 1, texture.layers, &texture.storage_views[level]));
    }
    return OPAL_OK;
}

core::Result VulkanDevice::create_attachment_view(VulkanTexture& texture, uint32_t mip, uint32_t layer, VkImageView* out) {
    const rhi::TextureDesc& desc = texture.desc();
    // Only rendered through: a 2D view of a 3D image may not be sampled without
    // image2DViewOf3D, and the view says so.
    VkImageViewUsageCreateInfo usage = {VK_STRUCTURE_TYPE_IMAGE_VIEW_USAGE_CREATE_INFO};
    usage.usage = rhi::is_depth_format(desc.format) ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT
                                                    : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    VkImageViewCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, &usage};
    info.image = texture.image;
    info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    info.format = texture.format;
    info.subresourceRange = {view_aspect(desc.format), mip, 1, layer, 1};
    VkImageView view = VK_NULL_HANDLE;
    OPAL_TRY(vk_check(context_, vk_.vkCreateImageView(desc_.device, &info, desc_.allocation_callbacks, &view),
                      "vkCreateImageView (attachment)"));
    if (mip == 0 && layer == 0) {
        *out = view;
        return OPAL_OK;
    }
    try {
        texture.attachment_views.push_back({mip, layer, view});
    } catch (const std::bad_alloc&) {
        vk_.vkDestroyImageView(desc_.device, view, desc_.allocation_callbacks);
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for an attachment view");
    }
    *out = view;
    return OPAL_OK;
}

core::Result VulkanDevice::upload_texture(VulkanTexture& texture, const rhi::TextureData& data) {
    const rhi::TextureDesc& desc = texture.desc();
    Staging staging;
    OPAL_TRY(create_staging(*this, data.size, &staging));
    std::memcpy(staging.mapped, data.data, data.size);
    VkCommandBuffer commands;
    OPAL_TRY(begin_blocking(&commands));
    const Access copy = texture_access(desc.format, rhi::TextureState::TransferDestination);
    use_texture(blocking_barriers_, texture, copy);
    blocking_barriers_.record();
    // Rows, slices and cube faces are tightly packed in the order Vulkan copies them.
    VkBufferImageCopy region = {};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, texture.layers};
    region.imageExtent = {desc.width, desc.height, desc.depth};
    vk_.vkCmdCopyBufferToImage(commands, staging.buffer, texture.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    record_texture_use(texture, copy);
    // Ready for its first use: sampled (in any shader stage) without a transition, like a
    // texture created with data on GL.
    const rhi::TextureState ready = (desc.usage & rhi::kTextureSampled)   ? rhi::TextureState::Sampled
                                    : (desc.usage & rhi::kTextureStorage) ? rhi::TextureState::Storage
                                                                          : rhi::TextureState::ColorTarget;
    use_texture(blocking_barriers_, texture, texture_access(desc.format, ready));
    return finish_blocking();
}

core::Result VulkanDevice::read_texture(rhi::Texture& texture, uint32_t mip_level, uint32_t layer, void* data,
                                        size_t size) {
    auto& source = static_cast<VulkanTexture&>(texture);
    const rhi::TextureDesc& desc = source.desc();
    const char* name = desc.debug_name ? desc.debug_name : "texture";
    if (!data) return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "read_texture: data must not be NULL");
    if (source.is_host_target())
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "read_texture: %s is a host target; the host reads its own images", name);
    if (recording_open())
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: not allowed while a frame or standalone command list is recording (the "
                          "recorded commands have not run yet)");
    if (mip_level >= desc.mip_levels || layer >= source.layers)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: %s has %u mips and %u layers; mip %u layer %u does not exist", name,
                          desc.mip_levels, source.layers, mip_level, layer);
    // A 3D level is read whole (all its slices); 2D and cube levels one layer at a time.
    const uint32_t width = mip_extent(desc.width, mip_level), height = mip_extent(desc.height, mip_level);
    const uint32_t depth = mip_extent(desc.depth, mip_level);
    const uint64_t texels = uint64_t(width) * height * depth;
    const uint64_t expected = texels * rhi::readback_texel_bytes(desc.format);
    if (size != expected)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: size is %zu; mip %u of %s needs exactly %llu bytes", size, mip_level, name,
                          static_cast<unsigned long long>(expected));
    // One mip of one layer (a 3D mip is one subresource).
    const ImageRange range = {mip_level, 1, desc.type == rhi::TextureType::Texture3D ? 0 : layer, 1};
    const VkImageLayout previous = source.at(range.mip, range.layer).layout;
    if (previous == VK_IMAGE_LAYOUT_UNDEFINED)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: mip %u, layer %u of %s has no contents yet (never uploaded, rendered or "
                          "written)", mip_level, layer, name);

    // The copy of a depth aspect is packed: D16 as 16 bits, D24 in the low 24 bits of 32, D32F
    // (with or without stencil) as 32-bit floats.
    const uint32_t copied_texel = desc.format == rhi::Format::Depth16 ? 2 : rhi::readback_texel_bytes(desc.format);
    Staging staging;
    OPAL_TRY(create_staging(*this, texels * copied_texel, &staging));
    OPAL_TRY(wait_queue_idle());  // host frames that wrote the texture may still run
    VkCommandBuffer commands;
    OPAL_TRY(begin_blocking(&commands));
    const Access copy = texture_access(desc.format, rhi::TextureState::TransferSource);
    use_texture(blocking_barriers_, source, copy, range);
    blocking_barriers_.record();
    VkBufferImageCopy region = {};
    region.imageSubresource = {view_aspect(desc.format), range.mip, range.layer, 1};
    region.imageExtent = {width, height, depth};
    vk_.vkCmdCopyImageToBuffer(commands, source.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &region);
    record_texture_use(source, copy, range);
    staging_to_host(blocking_barriers_);
    // Back to where later recorded work expects it, ready for the use that layout stands for.
    use_texture(blocking_barriers_, source, texture_access_in(desc.format, previous), range);
    OPAL_TRY(finish_blocking());

    if (desc.format == rhi::Format::Depth16 || desc.format == rhi::Format::Depth24Stencil8) {
        auto* out_depth = static_cast<float*>(data);
        for (uint64_t i = 0; i < texels; ++i) {
            if (desc.format == rhi::Format::Depth16) {
                uint16_t value;
                std::memcpy(&value, static_cast<const unsigned char*>(staging.mapped) + 2 * i, 2);
                out_depth[i] = float(value) / 65535.0f;
            } else {
                uint32_t value;
                std::memcpy(&value, static_cast<const unsigned char*>(staging.mapped) + 4 * i, 4);
                out_depth[i] = float(value & 0xFFFFFFu) / 16777215.0f;  // the top byte is undefined
            }
        }
    } else {
        std::memcpy(data, staging.mapped, size);
    }
    return OPAL_OK;
}

core::Result VulkanDevice::create_sampler(const rhi::SamplerDesc& desc, Owned<rhi::Sampler>* out) {
    *out = nullptr;
    auto sampler = core::make_owned<VulkanSampler>(context_.allocator(), *this, desc);
    if (!sampler)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "sampler: allocation failed");
    VkSamplerCreateInfo info = {VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = to_vk_filter(desc.mag_filter);
    info.minFilter = to_vk_filter(desc.min_filter);
    info.mipmapMode = to_vk_mip_filter(desc.mip_filter);
    info.addressModeU = to_vk_address(desc.address_u);
    info.addressModeV = to_vk_address(desc.address_v);
    info.addressModeW = to_vk_address(desc.address_w);
    if (info.addressModeU == VK_SAMPLER_ADDRESS_MODE_MAX_ENUM || info.addressModeV == VK_SAMPLER_ADDRESS_MODE_MAX_ENUM ||
        info.addressModeW == VK_SAMPLER_ADDRESS_MODE_MAX_ENUM)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "sampler: an address mode is out of range");
    info.maxLod = VK_LOD_CLAMP_NONE;
    info.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
    OPAL_TRY(vk_check(context_, vk_.vkCreateSampler(desc_.device, &info, desc_.allocation_callbacks, &sampler->sampler),
                      "vkCreateSampler"));
    *out = core::owned_cast<rhi::Sampler>(std::move(sampler));
    return OPAL_OK;
}

}  // namespace opal::backends::vulkan
