// Graphics and compute pipelines over the embedded SPIR-V, with push-descriptor set layouts.
#include "vulkan_device.h"
#include "vulkan_formats.h"

#include "core/context.h"

#include <cstdio>

namespace opal::backends::vulkan {

namespace {

// Destroys a shader module when the pipeline creation that needed it is done.
struct ShaderModule {
    const VulkanDevice* device = nullptr;
    VkShaderModule module = VK_NULL_HANDLE;
    ~ShaderModule() {
        if (module) device->vk().vkDestroyShaderModule(device->device(), module, device->allocator());
    }
};

}  // namespace

VulkanPipeline::~VulkanPipeline() {
    device_->release(VK_OBJECT_TYPE_PIPELINE, pipeline);
    device_->release(VK_OBJECT_TYPE_PIPELINE_LAYOUT, layout);
    device_->release(VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, set_layout);
}

core::Result VulkanDevice::create_shader_module(const char* name, rhi::ShaderStage stage, VkShaderModule* out) {
    const rhi::EmbeddedShader* shader = nullptr;
    OPAL_TRY(rhi::find_stage_shader(context_, name, stage, &shader));
    VkShaderModuleCreateInfo info = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = shader->spirv_words * sizeof(uint32_t);
    info.pCode = shader->spirv;
    VkResult result = vk_.vkCreateShaderModule(desc_.device, &info, desc_.allocation_callbacks, out);
    if (result != VK_SUCCESS)
        return core::fail(&context_, result == VK_ERROR_DEVICE_LOST ? OPAL_ERROR_DEVICE_LOST : OPAL_ERROR_BACKEND_ERROR,
                          OPAL_MESSAGE_SHADER_FAILED, "vkCreateShaderModule for \"%s\" failed with %s", name,
                          vk_result_name(result));
    set_name(VK_OBJECT_TYPE_SHADER_MODULE, reinterpret_cast<uint64_t>(*out), name);
    return OPAL_OK;
}

core::Result VulkanDevice::create_pipeline_layout(const rhi::BindingLayout& bindings, const char* name,
                                                  VulkanPipeline& pipeline) {
    if (bindings.slot_count > rhi::kMaxBindings)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: %u binding slots, at most %u", name, bindings.slot_count, rhi::kMaxBindings);
    if (bindings.push_constant_bytes > rhi::kMaxPushConstantBytes || bindings.push_constant_bytes % 16 != 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: push_constant_bytes %u must be a multiple of 16 and at most %u", name,
                          bindings.push_constant_bytes, rhi::kMaxPushConstantBytes);
    if (bindings.push_constant_bytes > 0 && to_vk_stages(bindings.push_constant_stages) == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: push constants need at least one stage", name);

    VkDescriptorSetLayoutBinding slots[rhi::kMaxBindings] = {};
    uint32_t used = 0;  // binding numbers seen, to reject duplicates
    for (uint32_t i = 0; i < bindings.slot_count; ++i) {
        const rhi::BindingSlot& slot = bindings.slots[i];
        const VkDescriptorType type = to_vk_descriptor_type(slot.type);
        if (slot.binding >= rhi::kMaxBindings || (used & (1u << slot.binding)) || type == VK_DESCRIPTOR_TYPE_MAX_ENUM ||
            to_vk_stages(slot.stages) == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "%s: binding slot %u (binding %u) is duplicated, out of range or has no stage", name, i,
                              slot.binding);
        // Storage images take the formats GLSL image declarations can name for writing.
        const bool storage_format_ok = slot.storage_format == rhi::Format::RGBA32Float ||
                                       slot.storage_format == rhi::Format::R32Float ||
                                       slot.storage_format == rhi::Format::RGBA16Float ||
                                       slot.storage_format == rhi::Format::RGBA8Unorm;
        if (slot.type == rhi::BindingType::StorageTexture && !storage_format_ok)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "%s: binding %u declares storage format %s, which no storage image can have", name,
                              slot.binding, rhi::format_name(slot.storage_format));
        used |= 1u << slot.binding;
        slots[i].binding = slot.binding;
        slots[i].descriptorType = type;
        slots[i].descriptorCount = 1;
        slots[i].stageFlags = to_vk_stages(slot.stages);
    }
    VkDescriptorSetLayoutCreateInfo set_info = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    // Push descriptors: Opal writes its descriptors into the command buffer and owns no pools
    // whose lifetime would depend on the host's frames in flight.
    set_info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    set_info.bindingCount = bindings.slot_count;
    set_info.pBindings = slots;
    OPAL_TRY(vk_check(context_,
                      vk_.vkCreateDescriptorSetLayout(desc_.device, &set_info, desc_.allocation_callbacks, &pipeline.set_layout),
                      "vkCreateDescriptorSetLayout"));

    VkPushConstantRange range = {to_vk_stages(bindings.push_constant_stages), 0, bindings.push_constant_bytes};
    VkPipelineLayoutCreateInfo layout_info = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &pipeline.set_layout;
    layout_info.pushConstantRangeCount = bindings.push_constant_bytes > 0 ? 1 : 0;
    layout_info.pPushConstantRanges = &range;
    return vk_check(context_, vk_.vkCreatePipelineLayout(desc_.device, &layout_info, desc_.allocation_callbacks, &pipeline.layout),
                    "vkCreatePipelineLayout");
}

core::Result VulkanDevice::create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc, Owned<rhi::Pipeline>* out) {
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : desc.vertex_shader ? desc.vertex_shader : "graphics pipeline";
    auto invalid = [&](const char* why) {
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE, "%s: %s", name, why);
    };
    if (desc.color_count > rhi::kMaxColorTargets) return invalid("color_count exceeds kMaxColorTargets");
    if (desc.color_count == 0 && desc.depth_format == rhi::Format::Undefined)
        return invalid("a graphics pipeline needs a colour or a depth attachment");
    VkFormat color_formats[rhi::kMaxColorTargets] = {};
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        color_formats[i] = to_vk_format(desc.color_formats[i]);
        if (color_formats[i] == VK_FORMAT_UNDEFINED || rhi::is_depth_format(desc.color_formats[i]))
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "%s: color_formats[%u] is not a colour format", name, i);
    }
    if (desc.depth_format != rhi::Format::Undefined && !rhi::is_depth_format(desc.depth_format))
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s: depth_format %s is not a depth format", name, rhi::format_name(desc.depth_format));
    if (desc.vertex_layout.attribute_count > rhi::kMaxVertexAttributes)
        return invalid("attribute_count exceeds kMaxVertexAttributes");
    if (desc.vertex_layout.attribute_count > 0 && desc.vertex_layout.stride == 0)
        return invalid("vertex attributes need a non-zero stride");
    const VkPrimitiveTopology topology = to_vk_topology(desc.topology);
    const VkCompareOp depth_compare = to_vk_compare(desc.depth_compare);
    if (topology == VK_PRIMITIVE_TOPOLOGY_MAX_ENUM || depth_compare == VK_COMPARE_OP_MAX_ENUM)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "%s: topology or depth_compare is out of range", name);

    auto pipeline = core::make_owned<VulkanPipeline>(context_.allocator(), *this, false, desc.bindings);
    if (!pipeline)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);
    std::snprintf(pipeline->name, sizeof(pipeline->name), "%s", name);
    ShaderModule vertex{this}, fragment{this};
    OPAL_TRY(create_shader_module(desc.vertex_shader, rhi::ShaderStage::Vertex, &vertex.module));
    if (desc.fragment_shader) OPAL_TRY(create_shader_module(desc.fragment_shader, rhi::ShaderStage::Fragment, &fragment.module));
    OPAL_TRY(create_pipeline_layout(desc.bindings, name, *pipeline));

    VkPipelineShaderStageCreateInfo stages[2] = {};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT,
                 vertex.module, "main", nullptr};
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT,
                 fragment.module, "main", nullptr};

    pipeline->vertex_stride = desc.vertex_layout.attribute_count > 0 ? desc.vertex_layout.stride : 0;
    VkVertexInputBindingDescription vertex_binding = {0, desc.vertex_layout.stride, VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attributes[rhi::kMaxVertexAttributes] = {};
    for (uint32_t i = 0; i < desc.vertex_layout.attribute_count; ++i) {
        const rhi::VertexAttribute& attribute = desc.vertex_layout.attributes[i];
        attributes[i] = {attribute.location, 0, to_vk_vertex_format(attribute.format), attribute.offset};
        if (attributes[i].format == VK_FORMAT_UNDEFINED)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                              "%s: vertex attribute %u has an unknown format", name, i);
    }
    VkPipelineVertexInputStateCreateInfo vertex_input = {VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (desc.vertex_layout.attribute_count > 0) {
        vertex_input.vertexBindingDescriptionCount = 1;
        vertex_input.pVertexBindingDescriptions = &vertex_binding;
        vertex_input.vertexAttributeDescriptionCount = desc.vertex_layout.attribute_count;
        vertex_input.pVertexAttributeDescriptions = attributes;
    }
    VkPipelineInputAssemblyStateCreateInfo input_assembly = {VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    input_assembly.topology = topology;
    VkPipelineViewportStateCreateInfo viewport = {VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster = {VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = to_vk_cull(desc.cull);
    raster.frontFace = VK_FRONT_FACE_CLOCKWISE;  // dynamic: set per render pass (see begin_render_pass)
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample = {VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth = {VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = desc.depth_test ? VK_TRUE : VK_FALSE;
    depth.depthWriteEnable = desc.depth_write ? VK_TRUE : VK_FALSE;
    depth.depthCompareOp = depth_compare;
    depth.minDepthBounds = 0.0f;
    depth.maxDepthBounds = 1.0f;
    VkPipelineColorBlendAttachmentState blends[rhi::kMaxColorTargets] = {};
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        const rhi::BlendState& blend = desc.blend[i];
        blends[i].blendEnable = blend.enable ? VK_TRUE : VK_FALSE;
        blends[i].srcColorBlendFactor = to_vk_blend_factor(blend.src_color);
        blends[i].dstColorBlendFactor = to_vk_blend_factor(blend.dst_color);
        blends[i].colorBlendOp = to_vk_blend_op(blend.color_op);
        blends[i].srcAlphaBlendFactor = to_vk_blend_factor(blend.src_alpha);
        blends[i].dstAlphaBlendFactor = to_vk_blend_factor(blend.dst_alpha);
        blends[i].alphaBlendOp = to_vk_blend_op(blend.alpha_op);
        blends[i].colorWriteMask = blend.write_mask & rhi::kColorAll;
        if (blends[i].srcColorBlendFactor == VK_BLEND_FACTOR_MAX_ENUM || blends[i].dstColorBlendFactor == VK_BLEND_FACTOR_MAX_ENUM ||
            blends[i].srcAlphaBlendFactor == VK_BLEND_FACTOR_MAX_ENUM || blends[i].dstAlphaBlendFactor == VK_BLEND_FACTOR_MAX_ENUM ||
            blends[i].colorBlendOp == VK_BLEND_OP_MAX_ENUM || blends[i].alphaBlendOp == VK_BLEND_OP_MAX_ENUM)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                              "%s: blend state %u holds an out-of-range factor or op", name, i);
    }
    VkPipelineColorBlendStateCreateInfo blend = {VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = desc.color_count;
    blend.pAttachments = blends;
    // Front face is dynamic because the winding rule depends on the frame's projection
    // (RenderPassDesc::mirror_winding) while the pipeline is shared between frames.
    const VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_FRONT_FACE};
    VkPipelineDynamicStateCreateInfo dynamic = {VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 3;
    dynamic.pDynamicStates = dynamic_states;

    // Opal never touches stencil: depth-stencil targets are attached through their depth aspect
    // only, so the pipeline declares no stencil attachment.
    VkPipelineRenderingCreateInfo rendering = {VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = desc.color_count;
    rendering.pColorAttachmentFormats = color_formats;
    rendering.depthAttachmentFormat = to_vk_format(desc.depth_format);

    VkGraphicsPipelineCreateInfo info = {VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = desc.fragment_shader ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &input_assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = pipeline->layout;
    OPAL_TRY(vk_check(context_,
                      vk_.vkCreateGraphicsPipelines(desc_.device, desc_.pipeline_cache, 1, &info, desc_.allocation_callbacks,
                                                    &pipeline->pipeline),
                      "vkCreateGraphicsPipelines"));
    set_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline->pipeline), name);
    *out = core::owned_cast<rhi::Pipeline>(std::move(pipeline));
    return OPAL_OK;
}

core::Result VulkanDevice::create_compute_pipeline(const rhi::ComputePipelineDesc& desc, Owned<rhi::Pipeline>* out) {
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : desc.compute_shader ? desc.compute_shader : "compute pipeline";
    auto pipeline = core::make_owned<VulkanPipeline>(context_.allocator(), *this, true, desc.bindings);
    if (!pipeline)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "%s: allocation failed", name);
    std::snprintf(pipeline->name, sizeof(pipeline->name), "%s", name);
    ShaderModule compute{this};
    OPAL_TRY(create_shader_module(desc.compute_shader, rhi::ShaderStage::Compute, &compute.module));
    OPAL_TRY(create_pipeline_layout(desc.bindings, name, *pipeline));
    VkComputePipelineCreateInfo info = {VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT,
                  compute.module, "main", nullptr};
    info.layout = pipeline->layout;
    OPAL_TRY(vk_check(context_,
                      vk_.vkCreateComputePipelines(desc_.device, desc_.pipeline_cache, 1, &info, desc_.allocation_callbacks,
                                                   &pipeline->pipeline),
                      "vkCreateComputePipelines"));
    set_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline->pipeline), name);
    *out = core::owned_cast<rhi::Pipeline>(std::move(pipeline));
    return OPAL_OK;
}

}  // namespace opal::backends::vulkan
