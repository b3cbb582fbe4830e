// Backend creation, memory, blocking submissions and object naming.
#include "vulkan_device.h"
#include "vulkan_formats.h"

#include "core/context.h"

#include <cstdio>
#include <cstring>

namespace opal::backends::vulkan {

VulkanDevice::VulkanDevice(core::Context& context, const opal_vulkan_backend_desc& desc)
    : context_(context),
      desc_(desc),
      memory_(context),
      blocking_barriers_(vk_),
      frame_list_(*this),
      standalone_list_(*this),
      retired_(&context.allocator()) {
    info_.kind = rhi::BackendKind::Vulkan;
}

VulkanDevice::~VulkanDevice() {
    // The wrappers of host targets own nothing; drop them before the device handles go.
    frame_color_.reset();
    frame_depth_.reset();
    if (!vk_.vkDestroyCommandPool) return;  // initialisation failed before loading functions
    // The host has waited for its frames (opal_backend_destroy's contract): everything goes.
    destroy_released(UINT64_MAX);
    memory_.destroy();
    VkDevice device = desc_.device;
    if (fence_) vk_.vkDestroyFence(device, fence_, desc_.allocation_callbacks);
    // Destroying a pool frees its command buffers.
    for (VkCommandPool pool : {blocking_pool_, standalone_pool_})
        if (pool) vk_.vkDestroyCommandPool(device, pool, desc_.allocation_callbacks);
}

core::Result VulkanDevice::initialize() {
    const core::Context& context = context_;
    OPAL_TRY(load_instance_functions(context, desc_.get_instance_proc_addr, desc_.instance, &vk_));

    vk_.vkGetPhysicalDeviceProperties(desc_.physical_device, &properties_);
    if (properties_.apiVersion < VK_API_VERSION_1_3)
        return core::fail(&context, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "the Vulkan device \"%s\" reports apiVersion %u.%u.%u; Opal needs Vulkan 1.3",
                          properties_.deviceName, VK_API_VERSION_MAJOR(properties_.apiVersion),
                          VK_API_VERSION_MINOR(properties_.apiVersion), VK_API_VERSION_PATCH(properties_.apiVersion));
    vk_.vkGetPhysicalDeviceMemoryProperties(desc_.physical_device, &memory_properties_);
    for (uint32_t format = 1; format < kFormatCount; ++format) {
        VkFormatProperties properties;
        vk_.vkGetPhysicalDeviceFormatProperties(desc_.physical_device, to_vk_format(static_cast<rhi::Format>(format)),
                                                &properties);
        format_features_[format] = properties.optimalTilingFeatures;
    }
    OPAL_TRY(load_device_functions(context, desc_.get_instance_proc_addr, desc_.instance, desc_.device, &vk_));

    info_.api_version = properties_.apiVersion;
    std::snprintf(info_.device_name, sizeof(info_.device_name), "%s", properties_.deviceName);

    memory_.initialize(vk_, desc_.device, desc_.allocation_callbacks, memory_properties_);

    // The blocking and standalone command buffers may record at the same time, so each has its
    // own pool, reset whole (vkResetCommandPool) before it records again.
    struct Commands {
        VkCommandPool* pool;
        VkCommandBuffer* buffer;
        const char* name;
    };
    for (const Commands& commands : {Commands{&blocking_pool_, &blocking_commands_, "opal.blocking_commands"},
                                     Commands{&standalone_pool_, &standalone_commands_, "opal.standalone_commands"}}) {
        VkCommandPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
        pool_info.queueFamilyIndex = desc_.queue_family_index;
        OPAL_TRY(vk_check(context,
                          vk_.vkCreateCommandPool(desc_.device, &pool_info, desc_.allocation_callbacks, commands.pool),
                          "vkCreateCommandPool"));
        set_name(VK_OBJECT_TYPE_COMMAND_POOL, reinterpret_cast<uint64_t>(*commands.pool), commands.name);
        VkCommandBufferAllocateInfo allocate_info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        allocate_info.commandPool = *commands.pool;
        allocate_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        allocate_info.commandBufferCount = 1;
        OPAL_TRY(vk_check(context, vk_.vkAllocateCommandBuffers(desc_.device, &allocate_info, commands.buffer),
                          "vkAllocateCommandBuffers"));
    }

    VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    OPAL_TRY(vk_check(context, vk_.vkCreateFence(desc_.device, &fence_info, desc_.allocation_callbacks, &fence_),
                      "vkCreateFence"));
    return OPAL_OK;
}

void VulkanDevice::destroy_object(const Released& released) {
    VkDevice device = desc_.device;
    const VkAllocationCallbacks* callbacks = desc_.allocation_callbacks;
    const uint64_t handle = released.handle;
    switch (released.type) {
        case VK_OBJECT_TYPE_IMAGE: vk_.vkDestroyImage(device, reinterpret_cast<VkImage>(handle), callbacks); break;
        case VK_OBJECT_TYPE_IMAGE_VIEW:
            vk_.vkDestroyImageView(device, reinterpret_cast<VkImageView>(handle), callbacks);
            break;
        case VK_OBJECT_TYPE_BUFFER: vk_.vkDestroyBuffer(device, reinterpret_cast<VkBuffer>(handle), callbacks); break;
        case VK_OBJECT_TYPE_DEVICE_MEMORY: memory_.free(released.memory); break;
        case VK_OBJECT_TYPE_SAMPLER: vk_.vkDestroySampler(device, reinterpret_cast<VkSampler>(handle), callbacks); break;
        case VK_OBJECT_TYPE_PIPELINE: vk_.vkDestroyPipeline(device, reinterpret_cast<VkPipeline>(handle), callbacks); break;
        case VK_OBJECT_TYPE_PIPELINE_LAYOUT:
            vk_.vkDestroyPipelineLayout(device, reinterpret_cast<VkPipelineLayout>(handle), callbacks);
            break;
        case VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT:
            vk_.vkDestroyDescriptorSetLayout(device, reinterpret_cast<VkDescriptorSetLayout>(handle), callbacks);
            break;
        default: break;  // release() is only called with the types above
    }
}

void VulkanDevice::release(VkObjectType type, uint64_t handle) {
    if (!handle || type == VK_OBJECT_TYPE_DEVICE_MEMORY) return;  // memory: release(MemoryAllocation)
    enqueue(Released{0, handle, type, {}});
}

void VulkanDevice::release(const MemoryAllocation& memory) {
    if (!memory.memory) return;
    enqueue(Released{0, 0, VK_OBJECT_TYPE_DEVICE_MEMORY, memory});
}

void VulkanDevice::enqueue(const Released& released) {
    if (!vk_.vkDestroyImage) return;
    // Before the first host frame only Opal's own blocking submissions, all waited for, can
    // have used the object.
    if (!frames_recorded_) {
        destroy_object(released);
        return;
    }
    try {
        Released tagged = released;
        tagged.frame = newest_frame_;
        retired_.push_back(tagged);
    } catch (...) {
        // Out of host memory for the queue entry: waiting for the device is the one safe way
        // left (a recorded but unsubmitted host command buffer is the host's to not submit).
        core::log(&context_, OPAL_LOG_SEVERITY_ERROR, OPAL_MESSAGE_OUT_OF_MEMORY,
                  "out of host memory for the Vulkan release queue: waiting for the device to go idle before "
                  "destroying an object");
        vk_.vkDeviceWaitIdle(desc_.device);
        destroy_object(released);
    }
}

void VulkanDevice::destroy_released(uint64_t up_to_frame) {
    size_t kept = 0;
    for (size_t i = 0; i < retired_.size(); ++i) {
        if (retired_[i].frame <= up_to_frame) destroy_object(retired_[i]);
        else retired_[kept++] = retired_[i];
    }
    retired_.resize(kept);
}

core::Result VulkanDevice::advance_frame(uint64_t frame_index) {
    const uint32_t in_flight = desc_.frames_in_flight;
    if (in_flight == 0 && frame_index != 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FRAME_INDEX,
                          "opal_vulkan_frame_targets.frame_index is %llu, but the backend was created with "
                          "frames_in_flight = 0 (no frame pacing): pass 0, or create the backend with the number of "
                          "frames the host keeps in flight",
                          static_cast<unsigned long long>(frame_index));
    if (in_flight > 0 && frame_index == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FRAME_INDEX,
                          "opal_vulkan_frame_targets.frame_index is 0, but the backend was created with "
                          "frames_in_flight = %u: pass the host's frame counter (1, 2, 3, ...)",
                          in_flight);
    if (frame_index < newest_frame_)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FRAME_INDEX,
                          "opal_vulkan_frame_targets.frame_index is %llu, below the %llu of an earlier frame: frame "
                          "indices must never decrease",
                          static_cast<unsigned long long>(frame_index), static_cast<unsigned long long>(newest_frame_));
    newest_frame_ = frame_index;
    // Frame F is recorded only after frame F - N completed, so everything released while the
    // newest frame was at most F - N is no longer used.
    if (in_flight > 0 && frame_index >= in_flight) destroy_released(frame_index - in_flight);
    return OPAL_OK;
}

void VulkanDevice::track_buffer(int64_t sign, uint64_t bytes) {
    usage_.buffer_bytes += static_cast<uint64_t>(sign) * bytes;
    usage_.buffer_count += static_cast<uint64_t>(sign);
}

void VulkanDevice::track_texture(int64_t sign, uint64_t bytes) {
    usage_.texture_bytes += static_cast<uint64_t>(sign) * bytes;
    usage_.texture_count += static_cast<uint64_t>(sign);
}

core::Result VulkanDevice::bind_memory(VkBuffer buffer, VkImage image, VkMemoryPropertyFlags required,
                                       VkMemoryPropertyFlags preferred, const char* what, MemoryAllocation* out) {
    MemoryRequest request;
    request.required = required;
    request.preferred = preferred;
    request.image = image != VK_NULL_HANDLE;
    request.dedicated_buffer = buffer;
    request.dedicated_image = image;
    request.what = what;
    VkMemoryDedicatedRequirements dedicated = {VK_STRUCTURE_TYPE_MEMORY_DEDICATED_REQUIREMENTS};
    VkMemoryRequirements2 requirements = {VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2, &dedicated};
    if (request.image) {
        VkImageMemoryRequirementsInfo2 info = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_REQUIREMENTS_INFO_2};
        info.image = request.dedicated_image;
        vk_.vkGetImageMemoryRequirements2(desc_.device, &info, &requirements);
    } else {
        VkBufferMemoryRequirementsInfo2 info = {VK_STRUCTURE_TYPE_BUFFER_MEMORY_REQUIREMENTS_INFO_2};
        info.buffer = request.dedicated_buffer;
        vk_.vkGetBufferMemoryRequirements2(desc_.device, &info, &requirements);
    }
    request.requirements = requirements.memoryRequirements;
    request.dedicated = dedicated.requiresDedicatedAllocation ||
                        (dedicated.prefersDedicatedAllocation &&
                         request.requirements.size >= MemoryAllocator::kPreferredDedicatedFrom);
    OPAL_TRY(memory_.allocate(request, out));
    const VkResult bound =
        request.image ? vk_.vkBindImageMemory(desc_.device, request.dedicated_image, out->memory, out->offset)
                      : vk_.vkBindBufferMemory(desc_.device, request.dedicated_buffer, out->memory, out->offset);
    if (bound != VK_SUCCESS) {
        memory_.free(*out);  // never bound to anything
        *out = MemoryAllocation{};
        return vk_fail(context_, bound, request.image ? "vkBindImageMemory" : "vkBindBufferMemory");
    }
    return OPAL_OK;
}

void VulkanDevice::set_name(VkObjectType type, uint64_t handle, const char* name) const {
    if (!vk_.vkSetDebugUtilsObjectNameEXT || !name || !handle) return;
    VkDebugUtilsObjectNameInfoEXT name_info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    name_info.objectType = type;
    name_info.objectHandle = handle;
    name_info.pObjectName = name;
    // Naming is a debugging aid: a failure changes nothing Opal relies on.
    (void)vk_.vkSetDebugUtilsObjectNameEXT(desc_.device, &name_info);
}

core::Result VulkanDevice::begin_blocking(VkCommandBuffer* out) {
    if (blocking_open_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "a blocking Vulkan transfer is already being recorded");
    OPAL_TRY(vk_check(context_, vk_.vkResetCommandPool(desc_.device, blocking_pool_, 0), "vkResetCommandPool"));
    VkCommandBufferBeginInfo begin_info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin_info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    OPAL_TRY(vk_check(context_, vk_.vkBeginCommandBuffer(blocking_commands_, &begin_info), "vkBeginCommandBuffer"));
    blocking_barriers_.reset(blocking_commands_);
    blocking_open_ = true;
    *out = blocking_commands_;
    return OPAL_OK;
}

// Submits `commands` on the host's queue and waits for them on the backend's fence.
static core::Result submit_and_wait_on_fence(const core::Context& context, const Functions& vk, VkDevice device,
                                             VkQueue queue, VkFence fence, VkCommandBuffer commands) {
    OPAL_TRY(vk_check(context, vk.vkEndCommandBuffer(commands), "vkEndCommandBuffer"));
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &commands;
    OPAL_TRY(vk_check(context, vk.vkQueueSubmit(queue, 1, &submit, fence), "vkQueueSubmit"));
    VkResult waited = vk.vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX);
    // The fence is reset even after a failed wait so the next blocking call starts clean.
    VkResult reset = vk.vkResetFences(device, 1, &fence);
    OPAL_TRY(vk_check(context, waited, "vkWaitForFences"));
    return vk_check(context, reset, "vkResetFences");
}

core::Result VulkanDevice::finish_blocking() {
    blocking_open_ = false;
    blocking_barriers_.record();  // the writes' barriers to their later reads
    blocking_barriers_.reset(VK_NULL_HANDLE);
    return submit_and_wait_on_fence(context_, vk_, desc_.device, desc_.queue, fence_, blocking_commands_);
}

core::Result VulkanDevice::wait_queue_idle() {
    return vk_check(context_, vk_.vkQueueWaitIdle(desc_.queue), "vkQueueWaitIdle");
}

core::Result VulkanDevice::begin_standalone(rhi::CommandList** out) {
    if (!out) return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "out must not be NULL");
    *out = nullptr;
    if (standalone_open_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "begin_standalone called while a standalone command list is already recording");
    OPAL_TRY(vk_check(context_, vk_.vkResetCommandPool(desc_.device, standalone_pool_, 0), "vkResetCommandPool"));
    VkCommandBufferBeginInfo begin_info = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin_info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    OPAL_TRY(vk_check(context_, vk_.vkBeginCommandBuffer(standalone_commands_, &begin_info), "vkBeginCommandBuffer"));
    standalone_list_.reset(standalone_commands_, false);
    standalone_open_ = true;
    *out = &standalone_list_;
    return OPAL_OK;
}

core::Result VulkanDevice::submit_and_wait() {
    if (!standalone_open_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "submit_and_wait called without begin_standalone");
    standalone_open_ = false;
    if (standalone_list_.in_render_pass()) {
        standalone_list_.end_render_pass();  // keeps the command buffer valid
        if (standalone_list_.status() == OPAL_OK) {
            (void)vk_.vkEndCommandBuffer(standalone_commands_);
            return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                              "submit_and_wait: a render pass is still open; nothing was submitted");
        }
    }
    standalone_list_.flush_barriers();
    if (standalone_list_.status() != OPAL_OK) {
        // Nothing recorded after the first error is trustworthy: drop the commands.
        (void)vk_.vkEndCommandBuffer(standalone_commands_);
        const core::Result status = standalone_list_.status();
        core::fail(&context_, status, standalone_list_.error_id(), "the standalone command list was not submitted: %s",
                   standalone_list_.error_message());
        standalone_list_.reset(VK_NULL_HANDLE, false);
        return status;
    }
    standalone_list_.reset(VK_NULL_HANDLE, false);  // recording into it after this is an error
    return submit_and_wait_on_fence(context_, vk_, desc_.device, desc_.queue, fence_, standalone_commands_);
}

}  // namespace opal::backends::vulkan

namespace opal::backends {

rhi::Result create_vulkan_device(core::Context& context, const opal_vulkan_backend_desc& desc,
                                 core::Owned<rhi::Device>* out) {
    *out = nullptr;
    struct Required {
        const void* handle;
        const char* name;
    };
    const Required required[] = {
        {reinterpret_cast<const void*>(desc.instance), "desc->instance"},
        {reinterpret_cast<const void*>(desc.physical_device), "desc->physical_device"},
        {reinterpret_cast<const void*>(desc.device), "desc->device"},
        {reinterpret_cast<const void*>(desc.queue), "desc->queue"},
        {reinterpret_cast<const void*>(desc.get_instance_proc_addr), "desc->get_instance_proc_addr"},
    };
    for (const Required& r : required)
        if (!r.handle)
            return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s must not be NULL",
                              r.name);
    auto device = core::make_owned<vulkan::VulkanDevice>(context.allocator(), context, desc);
    if (!device)
        return core::fail(&context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "allocating the Vulkan backend failed");
    OPAL_TRY(device->initialize());
    *out = core::owned_cast<rhi::Device>(std::move(device));
    return OPAL_OK;
}

}  // namespace opal::backends
