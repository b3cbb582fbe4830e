// Translations between RHI enums and Vulkan ones, and the layout/aspect rules the backend
// follows for every image.
#pragma once

#include "vulkan_functions.h"

#include "rhi/rhi.h"

namespace opal::backends::vulkan {

VkFormat to_vk_format(rhi::Format format);
// The RHI format of a host target format, Format::Undefined for formats Opal does not render to.
rhi::Format from_vk_color_format(VkFormat format);
rhi::Format from_vk_depth_format(VkFormat format);

// Every aspect of the image, as layout transitions must name them: with combined depth/stencil
// layouts (Opal does not need separateDepthStencilLayouts) both aspects move together.
VkImageAspectFlags full_aspects(rhi::Format format);
// The aspect views, copies and descriptors use: DEPTH for every depth format (Opal never reads
// or writes stencil, and a sampled view may hold one aspect only), COLOR otherwise.
VkImageAspectFlags view_aspect(rhi::Format format);

// The layout a texture is in for a TextureState (depth formats sample in
// DEPTH_STENCIL_READ_ONLY_OPTIMAL so they can be a read-only attachment at the same time).
VkImageLayout layout_for_state(rhi::Format format, rhi::TextureState state);
// True for layouts a combined image sampler may be read in.
bool is_sampled_layout(VkImageLayout layout);
// True when `layout` is one of the VkImageLayout values of core Vulkan 1.3 or VK_KHR_swapchain.
bool is_known_layout(VkImageLayout layout);

VkFormat to_vk_vertex_format(rhi::VertexFormat format);
VkPrimitiveTopology to_vk_topology(rhi::Topology topology);
VkCompareOp to_vk_compare(rhi::CompareOp op);
VkCullModeFlags to_vk_cull(rhi::CullMode mode);
VkBlendFactor to_vk_blend_factor(rhi::BlendFactor factor);
VkBlendOp to_vk_blend_op(rhi::BlendOp op);
VkFilter to_vk_filter(rhi::Filter filter);
VkSamplerMipmapMode to_vk_mip_filter(rhi::Filter filter);
VkSamplerAddressMode to_vk_address(rhi::AddressMode mode);
VkDescriptorType to_vk_descriptor_type(rhi::BindingType type);
VkShaderStageFlags to_vk_stages(uint32_t stage_bits);
// The pipeline stages of those shader stages (for barriers).
VkPipelineStageFlags to_vk_pipeline_stages(uint32_t stage_bits);

}  // namespace opal::backends::vulkan
