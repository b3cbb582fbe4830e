#include "vulkan_formats.h"

namespace opal::backends::vulkan {

using rhi::Format;

VkFormat to_vk_format(Format format) {
    switch (format) {
        case Format::RGBA8Unorm: return VK_FORMAT_R8G8B8A8_UNORM;
        case Format::RGBA8Srgb: return VK_FORMAT_R8G8B8A8_SRGB;
        case Format::BGRA8Unorm: return VK_FORMAT_B8G8R8A8_UNORM;
        case Format::BGRA8Srgb: return VK_FORMAT_B8G8R8A8_SRGB;
        case Format::RGBA16Float: return VK_FORMAT_R16G16B16A16_SFLOAT;
        case Format::RGBA32Float: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case Format::R32Float: return VK_FORMAT_R32_SFLOAT;
        case Format::Depth16: return VK_FORMAT_D16_UNORM;
        case Format::Depth24Stencil8: return VK_FORMAT_D24_UNORM_S8_UINT;
        case Format::Depth32Float: return VK_FORMAT_D32_SFLOAT;
        case Format::Depth32FloatStencil8: return VK_FORMAT_D32_SFLOAT_S8_UINT;
        case Format::Undefined: break;
    }
    return VK_FORMAT_UNDEFINED;
}

Format from_vk_color_format(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R8G8B8A8_UNORM: return Format::RGBA8Unorm;
        case VK_FORMAT_R8G8B8A8_SRGB: return Format::RGBA8Srgb;
        case VK_FORMAT_B8G8R8A8_UNORM: return Format::BGRA8Unorm;
        case VK_FORMAT_B8G8R8A8_SRGB: return Format::BGRA8Srgb;
        case VK_FORMAT_R16G16B16A16_SFLOAT: return Format::RGBA16Float;
        case VK_FORMAT_R32G32B32A32_SFLOAT: return Format::RGBA32Float;
        default: return Format::Undefined;
    }
}

Format from_vk_depth_format(VkFormat format) {
    switch (format) {
        case VK_FORMAT_D16_UNORM: return Format::Depth16;
        case VK_FORMAT_D24_UNORM_S8_UINT: return Format::Depth24Stencil8;
        case VK_FORMAT_D32_SFLOAT: return Format::Depth32Float;
        case VK_FORMAT_D32_SFLOAT_S8_UINT: return Format::Depth32FloatStencil8;
        default: return Format::Undefined;
    }
}

VkImageAspectFlags full_aspects(Format format) {
    if (!rhi::is_depth_format(format)) return VK_IMAGE_ASPECT_COLOR_BIT;
    return rhi::has_stencil(format) ? VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT : VK_IMAGE_ASPECT_DEPTH_BIT;
}

VkImageAspectFlags view_aspect(Format format) {
    return rhi::is_depth_format(format) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

VkImageLayout layout_for_state(Format format, rhi::TextureState state) {
    const bool depth = rhi::is_depth_format(format);
    switch (state) {
        case rhi::TextureState::Undefined: return VK_IMAGE_LAYOUT_UNDEFINED;
        case rhi::TextureState::Sampled:
            return depth ? VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        case rhi::TextureState::ColorTarget: return VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        case rhi::TextureState::DepthTarget: return VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
        case rhi::TextureState::DepthReadOnly: return VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
        case rhi::TextureState::Storage: return VK_IMAGE_LAYOUT_GENERAL;
        case rhi::TextureState::TransferSource: return VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        case rhi::TextureState::TransferDestination: return VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    }
    return VK_IMAGE_LAYOUT_UNDEFINED;
}

bool is_sampled_layout(VkImageLayout layout) {
    return layout == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL || layout == VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL ||
           layout == VK_IMAGE_LAYOUT_GENERAL;
}

bool is_known_layout(VkImageLayout layout) {
    switch (layout) {
        case VK_IMAGE_LAYOUT_UNDEFINED:
        case VK_IMAGE_LAYOUT_GENERAL:
        case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
        case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
        case VK_IMAGE_LAYOUT_PREINITIALIZED:
        case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_STENCIL_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_STENCIL_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR:
        case VK_IMAGE_LAYOUT_SHARED_PRESENT_KHR: return true;
        default: return false;
    }
}

VkFormat to_vk_vertex_format(rhi::VertexFormat format) {
    switch (format) {
        case rhi::VertexFormat::Float1: return VK_FORMAT_R32_SFLOAT;
        case rhi::VertexFormat::Float2: return VK_FORMAT_R32G32_SFLOAT;
        case rhi::VertexFormat::Float3: return VK_FORMAT_R32G32B32_SFLOAT;
        case rhi::VertexFormat::Float4: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case rhi::VertexFormat::UByte4Norm: return VK_FORMAT_R8G8B8A8_UNORM;
    }
    return VK_FORMAT_UNDEFINED;
}

VkPrimitiveTopology to_vk_topology(rhi::Topology topology) {
    switch (topology) {
        case rhi::Topology::TriangleList: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        case rhi::Topology::TriangleStrip: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
        case rhi::Topology::LineList: return VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
        case rhi::Topology::PointList: return VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
    }
    return VK_PRIMITIVE_TOPOLOGY_MAX_ENUM;
}

VkCompareOp to_vk_compare(rhi::CompareOp op) {
    switch (op) {
        case rhi::CompareOp::Never: return VK_COMPARE_OP_NEVER;
        case rhi::CompareOp::Less: return VK_COMPARE_OP_LESS;
        case rhi::CompareOp::LessEqual: return VK_COMPARE_OP_LESS_OR_EQUAL;
        case rhi::CompareOp::Greater: return VK_COMPARE_OP_GREATER;
        case rhi::CompareOp::GreaterEqual: return VK_COMPARE_OP_GREATER_OR_EQUAL;
        case rhi::CompareOp::Equal: return VK_COMPARE_OP_EQUAL;
        case rhi::CompareOp::NotEqual: return VK_COMPARE_OP_NOT_EQUAL;
        case rhi::CompareOp::Always: return VK_COMPARE_OP_ALWAYS;
    }
    return VK_COMPARE_OP_MAX_ENUM;
}

VkCullModeFlags to_vk_cull(rhi::CullMode mode) {
    switch (mode) {
        case rhi::CullMode::None: return VK_CULL_MODE_NONE;
        case rhi::CullMode::Back: return VK_CULL_MODE_BACK_BIT;
        case rhi::CullMode::Front: return VK_CULL_MODE_FRONT_BIT;
    }
    return VK_CULL_MODE_NONE;
}

VkBlendFactor to_vk_blend_factor(rhi::BlendFactor factor) {
    switch (factor) {
        case rhi::BlendFactor::Zero: return VK_BLEND_FACTOR_ZERO;
        case rhi::BlendFactor::One: return VK_BLEND_FACTOR_ONE;
        case rhi::BlendFactor::SrcColor: return VK_BLEND_FACTOR_SRC_COLOR;
        case rhi::BlendFactor::OneMinusSrcColor: return VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR;
        case rhi::BlendFactor::DstColor: return VK_BLEND_FACTOR_DST_COLOR;
        case rhi::BlendFactor::OneMinusDstColor: return VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR;
        case rhi::BlendFactor::SrcAlpha: return VK_BLEND_FACTOR_SRC_ALPHA;
        case rhi::BlendFactor::OneMinusSrcAlpha: return VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        case rhi::BlendFactor::DstAlpha: return VK_BLEND_FACTOR_DST_ALPHA;
        case rhi::BlendFactor::OneMinusDstAlpha: return VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
    }
    return VK_BLEND_FACTOR_MAX_ENUM;
}

VkBlendOp to_vk_blend_op(rhi::BlendOp op) {
    switch (op) {
        case rhi::BlendOp::Add: return VK_BLEND_OP_ADD;
        case rhi::BlendOp::Subtract: return VK_BLEND_OP_SUBTRACT;
        case rhi::BlendOp::ReverseSubtract: return VK_BLEND_OP_REVERSE_SUBTRACT;
        case rhi::BlendOp::Min: return VK_BLEND_OP_MIN;
        case rhi::BlendOp::Max: return VK_BLEND_OP_MAX;
    }
    return VK_BLEND_OP_MAX_ENUM;
}

VkFilter to_vk_filter(rhi::Filter filter) {
    return filter == rhi::Filter::Linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
}

VkSamplerMipmapMode to_vk_mip_filter(rhi::Filter filter) {
    return filter == rhi::Filter::Linear ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
}

VkSamplerAddressMode to_vk_address(rhi::AddressMode mode) {
    switch (mode) {
        case rhi::AddressMode::Repeat: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
        case rhi::AddressMode::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        case rhi::AddressMode::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    }
    return VK_SAMPLER_ADDRESS_MODE_MAX_ENUM;
}

VkDescriptorType to_vk_descriptor_type(rhi::BindingType type) {
    switch (type) {
        case rhi::BindingType::UniformBuffer: return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
        case rhi::BindingType::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        case rhi::BindingType::SampledTexture: return VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        case rhi::BindingType::StorageTexture: return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    }
    return VK_DESCRIPTOR_TYPE_MAX_ENUM;
}

namespace {
struct StageBit {
    uint32_t rhi;
    VkShaderStageFlagBits shader;
    VkPipelineStageFlagBits pipeline;
};
constexpr StageBit kStageBits[] = {
    {rhi::kStageVertex, VK_SHADER_STAGE_VERTEX_BIT, VK_PIPELINE_STAGE_VERTEX_SHADER_BIT},
    {rhi::kStageFragment, VK_SHADER_STAGE_FRAGMENT_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT},
    {rhi::kStageCompute, VK_SHADER_STAGE_COMPUTE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT},
};
}  // namespace

VkShaderStageFlags to_vk_stages(uint32_t stage_bits) {
    VkShaderStageFlags flags = 0;
    for (const StageBit& bit : kStageBits)
        if (stage_bits & bit.rhi) flags |= bit.shader;
    return flags;
}

VkPipelineStageFlags to_vk_pipeline_stages(uint32_t stage_bits) {
    VkPipelineStageFlags flags = 0;
    for (const StageBit& bit : kStageBits)
        if (stage_bits & bit.rhi) flags |= bit.pipeline;
    return flags;
}

}  // namespace opal::backends::vulkan
