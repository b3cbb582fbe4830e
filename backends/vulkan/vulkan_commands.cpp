// Command recording: render passes with dynamic rendering, push descriptors, layout tracking.
#include "vulkan_device.h"
#include "vulkan_formats.h"

#include "core/context.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

namespace opal::backends::vulkan {

namespace {

bool same_subresource(const VulkanTexture::Subresource& a, const VulkanTexture::Subresource& b) {
    return a.layout == b.layout && same_state(a.sync, b.sync);
}

}  // namespace

void use_texture(BarrierBatch& batch, VulkanTexture& texture, const Access& next, const ImageRange& wanted) {
    const ImageRange range = texture.resolve(wanted);
    const VkImageAspectFlags aspects = full_aspects(texture.desc().format);
    const uint32_t end_mip = range.mip + range.mips, end_layer = range.layer + range.layers;
    // True when the range's layers of `mip` are all in the state of `first`.
    auto uniform = [&](uint32_t mip, const VulkanTexture::Subresource& first) {
        for (uint32_t layer = range.layer; layer < end_layer; ++layer)
            if (!same_subresource(texture.at(mip, layer), first)) return false;
        return true;
    };
    for (uint32_t mip = range.mip; mip < end_mip;) {
        VulkanTexture::Subresource state = texture.at(mip, range.layer);
        if (!uniform(mip, state)) {
            for (uint32_t layer = range.layer; layer < end_layer; ++layer) {
                VulkanTexture::Subresource& single = texture.at(mip, layer);
                batch.image(texture.image, aspects, single.layout, single.sync, next, {mip, 1, layer, 1});
            }
            ++mip;
            continue;
        }
        uint32_t run_end = mip + 1;
        while (run_end < end_mip && uniform(run_end, state)) ++run_end;
        // The whole texture keeps the range of every mip and layer (the usual barrier).
        const bool whole = mip == 0 && run_end == texture.desc().mip_levels && range.layer == 0 &&
                           range.layers == texture.layers;
        batch.image(texture.image, aspects, state.layout, state.sync, next,
                    whole ? ImageRange{} : ImageRange{mip, run_end - mip, range.layer, range.layers});
        for (; mip < run_end; ++mip)
            for (uint32_t layer = range.layer; layer < end_layer; ++layer) texture.at(mip, layer) = state;
    }
}

void record_texture_use(VulkanTexture& texture, const Access& use, const ImageRange& wanted) {
    const ImageRange range = texture.resolve(wanted);
    for (uint32_t mip = range.mip; mip < range.mip + range.mips; ++mip)
        for (uint32_t layer = range.layer; layer < range.layer + range.layers; ++layer)
            record_use(texture.at(mip, layer).sync, use);
}

VulkanCommandList::VulkanCommandList(VulkanDevice& device) : device_(device), barriers_(device.vk()) {}

void VulkanCommandList::use_image(VulkanTexture& texture, const Access& next, const ImageRange& range) {
    use_texture(barriers_, texture, next, range);
}

void VulkanCommandList::flush_barriers() {
    barriers_.record();
    batch_id_ = device_.new_batch_id();
}

void VulkanCommandList::reset(VkCommandBuffer command_buffer, bool frame) {
    command_buffer_ = command_buffer;
    frame_ = frame;
    in_render_pass_ = false;
    recorded_ = false;
    pipeline_ = nullptr;
    bindings_dirty_ = true;
    vertex_bytes_ = index_bytes_ = 0;
    index_size_ = 0;
    vertex_buffer_ = index_buffer_ = nullptr;
    barriers_.reset(command_buffer);
    batch_id_ = device_.new_batch_id();
    for (BoundResource& resource : bound_) resource = BoundResource{};
    depth_attachment_ = nullptr;
    depth_read_only_ = false;
    mirror_winding_ = false;
    status_ = OPAL_OK;
    error_message_[0] = '\0';
    error_id_ = OPAL_MESSAGE_NONE;
}

void VulkanCommandList::record_error(core::Result result, uint32_t id, const char* format, ...) {
    if (status_ != OPAL_OK) return;  // keep the first: later ones are usually its consequences
    va_list args;
    va_start(args, format);
    std::vsnprintf(error_message_, sizeof(error_message_), format, args);
    va_end(args);
    status_ = result;
    error_id_ = id;
    core::fail(&device_.context(), result, id, "%s", error_message_);
}

bool VulkanCommandList::usable(const char* command) {
    if (status_ != OPAL_OK) return false;
    if (!command_buffer_) {
        record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                     "%s: the command list is not recording (no begin_frame or begin_standalone)", command);
        return false;
    }
    recorded_ = true;  // every recording command starts here
    return true;
}

void VulkanCommandList::transition(rhi::Texture& texture, rhi::TextureState next) {
    if (!usable("transition")) return;
    if (in_render_pass_) {
        record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                     "transition: not allowed inside a render pass (declare the next use before begin_render_pass)");
        return;
    }
    auto& target = static_cast<VulkanTexture&>(texture);
    if (target.is_host_texture()) {
        // The host keeps its image in a sampled layout (import_texture): nothing to record.
        if (next != rhi::TextureState::Sampled)
            record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "transition: a host texture (import_texture) is only ever sampled; state %u is refused",
                         static_cast<unsigned>(next));
        return;
    }
    const bool depth = rhi::is_depth_format(target.desc().format);
    const bool wants_depth = next == rhi::TextureState::DepthTarget || next == rhi::TextureState::DepthReadOnly;
    if ((depth && (next == rhi::TextureState::ColorTarget || next == rhi::TextureState::Storage)) || (!depth && wants_depth)) {
        record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "transition: %s cannot be used in state %u", rhi::format_name(target.desc().format),
                     static_cast<unsigned>(next));
        return;
    }
    if (next == rhi::TextureState::Undefined) {
        // "Contents may be discarded": the next barrier starts from UNDEFINED, still waiting for
        // the earlier uses.
        const ImageRange all = target.resolve({});
        for (uint32_t mip = 0; mip < all.mips; ++mip)
            for (uint32_t layer = 0; layer < all.layers; ++layer) target.at(mip, layer).layout = VK_IMAGE_LAYOUT_UNDEFINED;
    } else {
        // Recorded with the next command, together with whatever else it needs.
        use_image(target, texture_access(target.desc().format, next));
    }
    bindings_dirty_ = true;  // descriptors carry the layout, so bound textures must be re-pushed
}

void VulkanCommandList::begin_render_pass(const rhi::RenderPassDesc& desc) {
    if (!usable("begin_render_pass")) return;
    const Functions& vk = device_.vk();
    rhi::RenderPassExtent extent;
    uint32_t id = OPAL_MESSAGE_NONE;
    char why[320];
    const core::Result checked = rhi::check_render_pass(desc, in_render_pass_, &extent, &id, why, sizeof(why));
    if (checked != OPAL_OK) return record_error(checked, id, "%s", why);
    const uint32_t width = extent.width, height = extent.height;
    auto load_op = [](rhi::LoadOp op) {
        return op == rhi::LoadOp::Clear  ? VK_ATTACHMENT_LOAD_OP_CLEAR
               : op == rhi::LoadOp::Load ? VK_ATTACHMENT_LOAD_OP_LOAD
                                         : VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    };
    // Every view first, so that a failure leaves the textures' tracked uses as they were.
    VkRenderingAttachmentInfo colors[rhi::kMaxColorTargets] = {};
    VkRenderingAttachmentInfo depth = {VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    auto* depth_texture = static_cast<VulkanTexture*>(desc.depth.texture);
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        colors[i].sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
        colors[i].imageView =
            attachment_view(static_cast<VulkanTexture&>(*desc.colors[i].texture), desc.colors[i].mip, desc.colors[i].layer);
        if (!colors[i].imageView) return;
    }
    if (depth_texture && !(depth.imageView = attachment_view(*depth_texture, desc.depth.mip, desc.depth.layer))) return;
    // Exactly the selected subresource moves to the attachment layout (a 3D slice is its mip's).
    auto attach = [&](VulkanTexture& texture, uint32_t mip, uint32_t layer, const Access& use,
                      VkRenderingAttachmentInfo& info) {
        const ImageRange range = {mip, 1, texture.desc().type == rhi::TextureType::Texture3D ? 0 : layer, 1};
        use_image(texture, use, range);
        record_texture_use(texture, use, range);
        info.imageLayout = use.layout;
    };
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        const rhi::ColorAttachment& color = desc.colors[i];
        auto& texture = static_cast<VulkanTexture&>(*color.texture);
        attach(texture, color.mip, color.layer, texture_access(texture.desc().format, rhi::TextureState::ColorTarget),
               colors[i]);
        colors[i].loadOp = load_op(color.load);
        colors[i].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        for (int c = 0; c < 4; ++c) colors[i].clearValue.color.float32[c] = color.clear_color[c];
    }
    if (depth_texture) {
        // Read-only depth can be sampled in the same pass (its use covers that); the layout
        // covers stencil too, which Opal leaves untouched.
        const Access use = texture_access(depth_texture->desc().format, desc.depth.read_only
                                                                            ? rhi::TextureState::DepthReadOnly
                                                                            : rhi::TextureState::DepthTarget);
        attach(*depth_texture, desc.depth.mip, desc.depth.layer, use, depth);
        depth.loadOp = load_op(desc.depth.load);
        depth.storeOp = desc.depth.read_only ? VK_ATTACHMENT_STORE_OP_NONE : VK_ATTACHMENT_STORE_OP_STORE;
        depth.clearValue.depthStencil.depth = desc.depth.clear_depth;
    }
    const rhi::Viewport& v = desc.viewport;

    // The attachments' barriers, with those of earlier transitions and buffer writes.
    flush_barriers();
    VkRenderingInfo rendering = {VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {width, height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = desc.color_count;
    rendering.pColorAttachments = colors;
    rendering.pDepthAttachment = depth_texture ? &depth : nullptr;
    vk.vkCmdBeginRendering(command_buffer_, &rendering);
    in_render_pass_ = true;
    depth_attachment_ = depth_texture;
    depth_read_only_ = desc.depth.read_only;
    bindings_dirty_ = true;

    // Positive height, no flip: texel row 0 receives NDC y = -1 as on GL (rhi.h conventions).
    VkViewport viewport = {v.x, v.y, v.width, v.height, v.min_depth, v.max_depth};
    if (v.width == 0) {
        viewport.width = float(width);
        viewport.height = float(height);
    }
    vk.vkCmdSetViewport(command_buffer_, 0, 1, &viewport);
    VkRect2D scissor = {{0, 0}, {width, height}};
    vk.vkCmdSetScissor(command_buffer_, 0, 1, &scissor);
    // RHI front faces are CCW in NDC with +y up. Vulkan measures winding in framebuffer
    // coordinates, whose y axis runs the other way round in its area formula, so CCW maps to
    // VK_FRONT_FACE_CLOCKWISE; a mirroring projection swaps it back.
    mirror_winding_ = desc.mirror_winding;
    vk.vkCmdSetFrontFace(command_buffer_, desc.mirror_winding ? VK_FRONT_FACE_COUNTER_CLOCKWISE : VK_FRONT_FACE_CLOCKWISE);
}

void VulkanCommandList::end_render_pass() {
    // Closed even after an error so the host's command buffer stays valid.
    if (!in_render_pass_) {
        if (usable("end_render_pass"))
            record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "end_render_pass: no render pass is open");
        return;
    }
    device_.vk().vkCmdEndRendering(command_buffer_);
    in_render_pass_ = false;
    depth_attachment_ = nullptr;
    // The attachments' writes were recorded as their last use at begin_render_pass: whatever
    // uses them next waits for them.
}

VkImageView VulkanCommandList::attachment_view(VulkanTexture& texture, uint32_t mip, uint32_t layer) {
    if (mip == 0 && layer == 0 && texture.attachment_view) return texture.attachment_view;
    for (const VulkanTexture::AttachmentView& made : texture.attachment_views)
        if (made.mip == mip && made.layer == layer) return made.view;
    VkImageView view = VK_NULL_HANDLE;
    if (const core::Result result = device_.create_attachment_view(texture, mip, layer, &view); result != OPAL_OK) {
        record_error(result, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                     "begin_render_pass: no view of mip %u, layer %u could be made (%s)", mip, layer,
                     core::last_error_message());
        return VK_NULL_HANDLE;
    }
    return view;
}

void VulkanCommandList::set_pipeline(rhi::Pipeline& pipeline) {
    if (!usable("set_pipeline")) return;
    auto& target = static_cast<VulkanPipeline&>(pipeline);
    device_.vk().vkCmdBindPipeline(command_buffer_,
                                   target.is_compute() ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS,
                                   target.pipeline);
    pipeline_ = &target;
    bindings_dirty_ = true;
}

void VulkanCommandList::set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    if (!usable("set_scissor")) return;
    if (!in_render_pass_ || x < 0 || y < 0)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "set_scissor: needs an open render pass and a non-negative origin (got %d, %d)", x, y);
    VkRect2D scissor = {{x, y}, {width, height}};
    device_.vk().vkCmdSetScissor(command_buffer_, 0, 1, &scissor);
}

void VulkanCommandList::bind(uint32_t binding, const BoundResource& resource, const char* command) {
    if (!usable(command)) return;
    if (binding >= rhi::kMaxBindings)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE, "%s: binding %u is not below %u",
                            command, binding, rhi::kMaxBindings);
    bound_[binding] = resource;
    bound_[binding].bound = true;
    bindings_dirty_ = true;
}

static bool buffer_range_ok(const rhi::Buffer& buffer, uint64_t offset, uint64_t* size) {
    const uint64_t capacity = buffer.desc().size;
    if (offset >= capacity) return false;
    if (*size == 0) *size = capacity - offset;  // 0: to the end of the buffer
    return *size <= capacity - offset;
}

void VulkanCommandList::bind_uniform_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    if (!buffer_range_ok(buffer, offset, &size) || offset % device_.limits().minUniformBufferOffsetAlignment != 0)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_uniform_buffer: range at offset %llu is outside the buffer or misaligned",
                            static_cast<unsigned long long>(offset));
    // "To the end" of a large buffer may exceed what one uniform descriptor can address.
    const uint64_t max_range = device_.limits().maxUniformBufferRange;
    if (size > max_range)
        return record_error(OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                            "bind_uniform_buffer: %llu bytes exceed the device's maxUniformBufferRange (%llu)",
                            static_cast<unsigned long long>(size), static_cast<unsigned long long>(max_range));
    BoundResource resource;
    resource.type = rhi::BindingType::UniformBuffer;
    resource.buffer = static_cast<VulkanBuffer*>(&buffer);
    resource.offset = offset;
    resource.size = size;
    bind(binding, resource, "bind_uniform_buffer");
}

void VulkanCommandList::bind_storage_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    if (!buffer_range_ok(buffer, offset, &size) || offset % device_.limits().minStorageBufferOffsetAlignment != 0)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_storage_buffer: range at offset %llu is outside the buffer or misaligned",
                            static_cast<unsigned long long>(offset));
    BoundResource resource;
    resource.type = rhi::BindingType::StorageBuffer;
    resource.buffer = static_cast<VulkanBuffer*>(&buffer);
    resource.offset = offset;
    resource.size = size;
    bind(binding, resource, "bind_storage_buffer");
}

void VulkanCommandList::bind_texture(uint32_t binding, rhi::Texture& texture, rhi::Sampler& sampler) {
    auto& target = static_cast<VulkanTexture&>(texture);
    if (!target.sampled_view)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_texture: binding %u: the texture was not created for sampling", binding);
    // Depth formats often cannot be filtered; catching it here names the binding, where the
    // driver would otherwise sample undefined values.
    const rhi::SamplerDesc& filters = sampler.desc();
    const bool linear = filters.min_filter == rhi::Filter::Linear || filters.mag_filter == rhi::Filter::Linear ||
                        (filters.mip_filter == rhi::Filter::Linear && target.desc().mip_levels > 1);
    const VkFormatFeatureFlags features =
        target.is_host_texture() ? target.host_features : device_.format_features(target.desc().format);
    if (linear && !(features & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT))
        return record_error(OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                            "bind_texture: binding %u: this device cannot filter %s linearly; use a Nearest sampler",
                            binding, rhi::format_name(target.desc().format));
    BoundResource resource;
    resource.type = rhi::BindingType::SampledTexture;
    resource.texture = &target;
    resource.sampler = static_cast<VulkanSampler*>(&sampler);
    bind(binding, resource, "bind_texture");
}

void VulkanCommandList::bind_storage_texture(uint32_t binding, rhi::Texture& texture, uint32_t mip_level) {
    auto& target = static_cast<VulkanTexture&>(texture);
    if (mip_level >= kMaxMipLevels || !target.storage_views[mip_level])
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_storage_texture: binding %u: mip %u is not a storage mip of the texture", binding,
                            mip_level);
    BoundResource resource;
    resource.type = rhi::BindingType::StorageTexture;
    resource.texture = &target;
    resource.mip_level = mip_level;
    bind(binding, resource, "bind_storage_texture");
}

void VulkanCommandList::push_constants(const void* data, uint32_t size) {
    if (!usable("push_constants")) return;
    if (!pipeline_ || !data || size == 0 || size % 4 != 0 || size > pipeline_->bindings.push_constant_bytes)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "push_constants: %u bytes need a bound pipeline declaring at least that many (%u)", size,
                            pipeline_ ? pipeline_->bindings.push_constant_bytes : 0);
    device_.vk().vkCmdPushConstants(command_buffer_, pipeline_->layout,
                                    to_vk_stages(pipeline_->bindings.push_constant_stages), 0, size, data);
}

void VulkanCommandList::bind_vertex_buffer(rhi::Buffer& buffer, uint64_t offset) {
    if (!usable("bind_vertex_buffer")) return;
    if (!(buffer.desc().usage & rhi::kBufferVertex) || offset >= buffer.desc().size)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_vertex_buffer: not a vertex buffer, or offset %llu outside it",
                            static_cast<unsigned long long>(offset));
    vertex_bytes_ = buffer.desc().size - offset;
    vertex_buffer_ = static_cast<VulkanBuffer*>(&buffer);
    VkBuffer handle = static_cast<VulkanBuffer&>(buffer).buffer;
    VkDeviceSize vk_offset = offset;
    device_.vk().vkCmdBindVertexBuffers(command_buffer_, 0, 1, &handle, &vk_offset);
}

void VulkanCommandList::bind_index_buffer(rhi::Buffer& buffer, uint64_t offset, rhi::IndexType type) {
    if (!usable("bind_index_buffer")) return;
    const uint64_t index_bytes = type == rhi::IndexType::Uint16 ? 2 : 4;
    if (!(buffer.desc().usage & rhi::kBufferIndex) || offset >= buffer.desc().size || offset % index_bytes != 0)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "bind_index_buffer: not an index buffer, or offset %llu outside it or misaligned",
                            static_cast<unsigned long long>(offset));
    index_bytes_ = buffer.desc().size - offset;
    index_size_ = uint32_t(index_bytes);
    index_buffer_ = static_cast<VulkanBuffer*>(&buffer);
    device_.vk().vkCmdBindIndexBuffer(command_buffer_, static_cast<VulkanBuffer&>(buffer).buffer, offset,
                                      type == rhi::IndexType::Uint16 ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32);
}

namespace {

// The use a draw or dispatch makes of what is bound at `slot`. Storage buffers are only read by
// graphics shaders (Opal's declare them readonly); compute shaders may write them.
Access binding_access(const rhi::BindingSlot& slot, const BoundResource& resource, bool compute) {
    Access use;
    use.stages = compute ? VkPipelineStageFlags(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT) : to_vk_pipeline_stages(slot.stages);
    switch (slot.type) {
        case rhi::BindingType::UniformBuffer: use.access = VK_ACCESS_UNIFORM_READ_BIT; break;
        case rhi::BindingType::StorageBuffer:
            use.access = VK_ACCESS_SHADER_READ_BIT | (compute ? VK_ACCESS_SHADER_WRITE_BIT : 0);
            break;
        case rhi::BindingType::SampledTexture:
            use.access = VK_ACCESS_SHADER_READ_BIT;
            use.layout = texture_access(resource.texture->desc().format, rhi::TextureState::Sampled).layout;
            break;
        case rhi::BindingType::StorageTexture:
            use.access = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
            use.layout = VK_IMAGE_LAYOUT_GENERAL;
            break;
    }
    return use;
}

// False for the host's resources, which the host synchronises.
bool tracked(const BoundResource& resource) {
    return resource.buffer ? !resource.buffer->is_host_buffer() : !resource.texture->is_host_texture();
}

// True when `use` of a tracked bound resource (any subresource of a texture) needs a barrier.
bool binding_needs_barrier(const BoundResource& resource, const Access& use) {
    if (resource.buffer) return needs_barrier(resource.buffer->sync, use, false);
    const VulkanTexture& texture = *resource.texture;
    for (uint32_t mip = 0; mip < texture.desc().mip_levels; ++mip)
        for (uint32_t layer = 0; layer < texture.layers; ++layer)
            if (needs_barrier(texture.at(mip, layer).sync, use, false)) return true;
    return false;
}

void record_binding_use(const BoundResource& resource, const Access& use) {
    if (resource.buffer)
        record_use(resource.buffer->sync, use);
    else
        record_texture_use(*resource.texture, use);
}

}  // namespace

bool VulkanCommandList::flush_bindings(const char* command) {
    if (!bindings_dirty_) return true;
    const rhi::BindingLayout& layout = pipeline_->bindings;
    VkWriteDescriptorSet writes[rhi::kMaxBindings] = {};
    VkDescriptorBufferInfo buffers[rhi::kMaxBindings] = {};
    VkDescriptorImageInfo images[rhi::kMaxBindings] = {};
    for (uint32_t i = 0; i < layout.slot_count; ++i) {
        const rhi::BindingSlot& slot = layout.slots[i];
        const BoundResource& resource = bound_[slot.binding];
        if (!resource.bound || resource.type != slot.type) {
            record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "%s: pipeline %s needs binding %u (type %u), which is %s", command, pipeline_->name,
                         slot.binding, static_cast<unsigned>(slot.type),
                         resource.bound ? "bound with another type" : "not bound");
            return false;
        }
        VkWriteDescriptorSet& write = writes[i];
        write.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        write.dstBinding = slot.binding;
        write.descriptorCount = 1;
        write.descriptorType = to_vk_descriptor_type(slot.type);
        // Inside a render pass no barrier can be recorded: what a draw reads must be covered
        // already (buffers always are, by the barrier after each write; textures by a
        // transition before the pass). Dispatches record their uses after the dispatch.
        if (in_render_pass_ && tracked(resource)) {
            const Access use = binding_access(slot, resource, false);
            if (binding_needs_barrier(resource, use)) {
                record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                             "%s: the %s at binding %u was written since its last barrier to this use; transition "
                             "it to Sampled before the render pass",
                             command, resource.buffer ? "buffer" : "texture", slot.binding);
                return false;
            }
            record_binding_use(resource, use);
        }
        if (resource.buffer) {
            buffers[i] = {resource.buffer->buffer, resource.offset, resource.size};
            write.pBufferInfo = &buffers[i];
            continue;
        }
        const VulkanTexture& texture = *resource.texture;
        const bool storage = slot.type == rhi::BindingType::StorageTexture;
        // The descriptor names one layout for every mip and layer of its view.
        VkImageLayout image_layout = VK_IMAGE_LAYOUT_UNDEFINED;
        const bool one = texture.one_layout(&image_layout);
        if (!one || (storage ? image_layout != VK_IMAGE_LAYOUT_GENERAL : !is_sampled_layout(image_layout))) {
            record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "%s: the texture at binding %u is %s %d; transition it to %s before the render pass", command,
                         slot.binding, one ? "in layout" : "in several layouts (mips or layers apart), one of them",
                         static_cast<int>(image_layout), storage ? "Storage" : "Sampled");
            return false;
        }
        images[i].imageView = storage ? texture.storage_views[resource.mip_level] : texture.sampled_view;
        images[i].imageLayout = image_layout;
        images[i].sampler = storage ? VK_NULL_HANDLE : resource.sampler->sampler;
        write.pImageInfo = &images[i];
    }
    if (layout.slot_count > 0)
        device_.vk().vkCmdPushDescriptorSetKHR(
            command_buffer_, pipeline_->is_compute() ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS,
            pipeline_->layout, 0, layout.slot_count, writes);
    bindings_dirty_ = false;
    return true;
}

void VulkanCommandList::record_vertex_reads() {
    if (pipeline_->vertex_stride > 0 && vertex_buffer_ && !vertex_buffer_->is_host_buffer())
        record_use(vertex_buffer_->sync, {VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT});
}

void VulkanCommandList::draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex,
                             uint32_t first_instance) {
    if (!usable("draw")) return;
    if (!in_render_pass_ || !pipeline_ || pipeline_->is_compute())
        return record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                            "draw: needs an open render pass and a graphics pipeline");
    if (pipeline_->vertex_stride > 0 && vertex_count > 0) {
        const uint64_t end = (uint64_t(first_vertex) + vertex_count) * pipeline_->vertex_stride;
        if (end > vertex_bytes_)
            return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                                "draw: vertices [%u, +%u) read past the %llu bytes of the bound vertex buffer",
                                first_vertex, vertex_count, static_cast<unsigned long long>(vertex_bytes_));
    }
    if (!flush_bindings("draw")) return;
    record_vertex_reads();
    device_.vk().vkCmdDraw(command_buffer_, vertex_count, instance_count, first_vertex, first_instance);
}

void VulkanCommandList::draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index,
                                     int32_t vertex_offset, uint32_t first_instance) {
    if (!usable("draw_indexed")) return;
    if (!in_render_pass_ || !pipeline_ || pipeline_->is_compute())
        return record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                            "draw_indexed: needs an open render pass and a graphics pipeline");
    if (index_size_ == 0 || (uint64_t(first_index) + index_count) * index_size_ > index_bytes_)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "draw_indexed: indices [%u, +%u) read past the %llu bytes of the bound index buffer",
                            first_index, index_count, static_cast<unsigned long long>(index_bytes_));
    if (!flush_bindings("draw_indexed")) return;
    record_vertex_reads();
    if (!index_buffer_->is_host_buffer())
        record_use(index_buffer_->sync, {VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, VK_ACCESS_INDEX_READ_BIT});
    device_.vk().vkCmdDrawIndexed(command_buffer_, index_count, instance_count, first_index, vertex_offset, first_instance);
}

void VulkanCommandList::dispatch(uint32_t groups_x, uint32_t groups_y, uint32_t groups_z) {
    if (!usable("dispatch")) return;
    if (in_render_pass_ || !pipeline_ || !pipeline_->is_compute())
        return record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                            "dispatch: needs a compute pipeline and no open render pass");
    // Outside render passes barriers are allowed, so every binding gets the barrier from its
    // last use here (textures move to the layout their binding needs), instead of asking
    // modules for a transition before every dispatch.
    const rhi::BindingLayout& layout = pipeline_->bindings;
    auto for_each_tracked = [&](auto&& visit) {
        for (uint32_t i = 0; i < layout.slot_count; ++i) {
            const BoundResource& resource = bound_[layout.slots[i].binding];
            if (!resource.bound || resource.type != layout.slots[i].type) continue;  // flush_bindings reports it
            if (tracked(resource) && !visit(layout.slots[i], resource, binding_access(layout.slots[i], resource, true)))
                return false;
        }
        return true;
    };
    const bool ready = for_each_tracked([&](const rhi::BindingSlot& slot, const BoundResource& resource, const Access& use) {
        if (resource.buffer) {
            barriers_.buffer(resource.buffer->sync, use);
            return true;
        }
        VulkanTexture& texture = *resource.texture;
        if (!texture.has_contents() && slot.type == rhi::BindingType::SampledTexture) {
            record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "dispatch: the texture sampled at binding %u has no contents yet", slot.binding);
            return false;
        }
        VkImageLayout current = VK_IMAGE_LAYOUT_UNDEFINED;
        if (!texture.one_layout(&current) || current != use.layout) bindings_dirty_ = true;  // descriptors carry it
        use_image(texture, use);
        return true;
    });
    if (!ready) return;
    flush_barriers();
    if (!flush_bindings("dispatch")) return;
    device_.vk().vkCmdDispatch(command_buffer_, groups_x, groups_y, groups_z);
    // Storage buffers' writes get their barrier to later reads now (draws cannot record one);
    // textures wait for their next use.
    for_each_tracked([&](const rhi::BindingSlot& slot, const BoundResource& resource, const Access& use) {
        if (slot.type == rhi::BindingType::StorageBuffer)
            barriers_.buffer_written(resource.buffer->sync, use, buffer_read_scope(*resource.buffer));
        else
            record_binding_use(resource, use);
        return true;
    });
}

void VulkanCommandList::update_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint32_t size) {
    if (!usable("update_buffer")) return;
    if (in_render_pass_ || !data || size == 0 || size % 4 != 0 || size > 65536 || offset % 4 != 0 ||
        offset > buffer.desc().size || size > buffer.desc().size - offset)
        return record_error(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                            "update_buffer: %u bytes at %llu (multiples of 4, at most 65536, inside the %llu-byte "
                            "buffer, outside render passes)",
                            size, static_cast<unsigned long long>(offset),
                            static_cast<unsigned long long>(buffer.desc().size));
    auto& target = static_cast<VulkanBuffer&>(buffer);
    const Access write = {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT};
    const uint64_t end = offset + size;
    // Earlier commands may still read or write these bytes: wait for them. Updates of other
    // bytes of the buffer since the last recorded barrier are not among them (uploads in chunks
    // need no barrier between chunks).
    const bool same_batch = target.dirty_batch == batch_id_;
    const bool disjoint = same_batch && (offset >= target.dirty_end || end <= target.dirty_begin);
    if (!disjoint && needs_barrier(target.sync, write, false)) {
        barriers_.buffer(target.sync, write);
        flush_barriers();
    }
    device_.vk().vkCmdUpdateBuffer(command_buffer_, target.buffer, offset, size, data);
    // Later commands see the new bytes: the barrier to every read is queued for the next command
    // that could read them.
    barriers_.buffer_written(target.sync, write, buffer_read_scope(target));
    if (target.dirty_batch == batch_id_) {
        target.dirty_begin = std::min(target.dirty_begin, offset);
        target.dirty_end = std::max(target.dirty_end, end);
    } else {
        target.dirty_batch = batch_id_;
        target.dirty_begin = offset;
        target.dirty_end = end;
    }
}

void VulkanCommandList::copy_texture(rhi::Texture& source, rhi::Texture& destination, const rhi::TextureCopy& region) {
    if (!usable("copy_texture")) return;
    rhi::TextureCopy copy;
    char why[320];
    const core::Result result =
        rhi::check_texture_copy(source, destination, region, in_render_pass_, &copy, why, sizeof(why));
    if (result != OPAL_OK) return record_error(result, OPAL_MESSAGE_INTERNAL_RULE, "%s", why);
    if (source.is_host_texture())
        return record_error(OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                            "copy_texture: the source is a host texture (import_texture), which Vulkan only samples "
                            "(its image need not allow transfers)");
    auto& from = static_cast<VulkanTexture&>(source);
    auto& to = static_cast<VulkanTexture&>(destination);
    if (from.at(copy.src_mip, 0).layout == VK_IMAGE_LAYOUT_UNDEFINED)
        return record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                            "copy_texture: source mip %u has no contents yet (never uploaded, rendered or written)",
                            copy.src_mip);
    // Both mips get the barrier from their earlier uses, recorded together; later uses start
    // from the copy's (TransferSource, TransferDestination).
    const rhi::Format format = from.desc().format;
    const Access read = texture_access(format, rhi::TextureState::TransferSource);
    const Access write = texture_access(format, rhi::TextureState::TransferDestination);
    const ImageRange src_range = {copy.src_mip, 1, 0, 1}, dst_range = {copy.dst_mip, 1, 0, 1};
    use_image(from, read, src_range);
    use_image(to, write, dst_range);
    flush_barriers();
    const VkImageAspectFlags aspect = view_aspect(format);  // depth formats: the depth aspect only
    VkImageCopy vk_region = {};
    vk_region.srcSubresource = {aspect, copy.src_mip, 0, 1};
    vk_region.srcOffset = {int32_t(copy.src_x), int32_t(copy.src_y), 0};
    vk_region.dstSubresource = {aspect, copy.dst_mip, 0, 1};
    vk_region.dstOffset = {int32_t(copy.dst_x), int32_t(copy.dst_y), 0};
    vk_region.extent = {copy.width, copy.height, 1};
    device_.vk().vkCmdCopyImage(command_buffer_, from.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, to.image,
                                VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &vk_region);
    record_texture_use(from, read, src_range);
    record_texture_use(to, write, dst_range);
    bindings_dirty_ = true;  // descriptors carry the layout, so bound textures must be re-pushed
}

void VulkanCommandList::generate_mips(rhi::Texture& texture) {
    if (!usable("generate_mips")) return;
    char why[320];
    const core::Result result = rhi::check_generate_mips(texture, in_render_pass_, why, sizeof(why));
    if (result != OPAL_OK) return record_error(result, OPAL_MESSAGE_INTERNAL_RULE, "%s", why);
    // The format blits with linear filtering: create_texture checked kMipGenerationFeatures for
    // kTextureGenerateMips.
    auto& target = static_cast<VulkanTexture&>(texture);
    const rhi::TextureDesc& desc = target.desc();
    for (uint32_t layer = 0; layer < target.layers; ++layer)
        if (target.at(0, layer).layout == VK_IMAGE_LAYOUT_UNDEFINED)
            return record_error(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                                "generate_mips: mip 0 of layer %u has no contents yet (never uploaded, rendered or "
                                "written)", layer);
    // Each mip is blitted from the one above, every layer at once: the mip above is read
    // (TransferSource), this one written (TransferDestination), each after its own last use.
    const Access read = texture_access(desc.format, rhi::TextureState::TransferSource);
    const Access write = texture_access(desc.format, rhi::TextureState::TransferDestination);
    auto extent = [&](uint32_t mip) {
        return VkOffset3D{int32_t(rhi::mip_extent(desc.width, mip)), int32_t(rhi::mip_extent(desc.height, mip)),
                          int32_t(rhi::mip_extent(desc.depth, mip))};
    };
    for (uint32_t mip = 1; mip < desc.mip_levels; ++mip) {
        const ImageRange above = {mip - 1, 1, 0, target.layers}, below = {mip, 1, 0, target.layers};
        use_image(target, read, above);
        use_image(target, write, below);
        flush_barriers();
        VkImageBlit blit = {};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, mip - 1, 0, target.layers};
        blit.srcOffsets[1] = extent(mip - 1);
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, mip, 0, target.layers};
        blit.dstOffsets[1] = extent(mip);
        device_.vk().vkCmdBlitImage(command_buffer_, target.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target.image,
                                    VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
        record_texture_use(target, read, above);
        record_texture_use(target, write, below);
    }
    bindings_dirty_ = true;  // descriptors carry the layout, so bound textures must be re-pushed
}

}  // namespace opal::backends::vulkan
