// The Vulkan entry points the backend uses, loaded at backend creation through the host's
// vkGetInstanceProcAddr (the library never links libvulkan, so a host may bring its own loader
// or a layer-wrapped dispatch).
#pragma once

#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan_core.h>

#include "core/result.h"

namespace opal::core { class Context; }

namespace opal::backends::vulkan {

// Instance-level functions, looked up with vkGetInstanceProcAddr(instance, name).
#define OPAL_VK_INSTANCE_FUNCTIONS(X)      \
    X(vkGetDeviceProcAddr)                 \
    X(vkGetPhysicalDeviceProperties)       \
    X(vkGetPhysicalDeviceMemoryProperties) \
    X(vkGetPhysicalDeviceFormatProperties)

// Device-level functions, looked up with vkGetDeviceProcAddr(device, name). vkCmdPushDescriptorSetKHR
// is only returned when the host enabled VK_KHR_push_descriptor, so its absence is reported by name.
#define OPAL_VK_DEVICE_FUNCTIONS(X) \
    X(vkAllocateMemory)             \
    X(vkFreeMemory)                 \
    X(vkMapMemory)                  \
    X(vkUnmapMemory)                \
    X(vkCreateBuffer)               \
    X(vkDestroyBuffer)              \
    X(vkGetBufferMemoryRequirements2) \
    X(vkBindBufferMemory)           \
    X(vkCreateImage)                \
    X(vkDestroyImage)               \
    X(vkGetImageMemoryRequirements2) \
    X(vkBindImageMemory)            \
    X(vkCreateImageView)            \
    X(vkDestroyImageView)           \
    X(vkCreateSampler)              \
    X(vkDestroySampler)             \
    X(vkCreateShaderModule)         \
    X(vkDestroyShaderModule)        \
    X(vkCreateDescriptorSetLayout)  \
    X(vkDestroyDescriptorSetLayout) \
    X(vkCreatePipelineLayout)       \
    X(vkDestroyPipelineLayout)      \
    X(vkCreateGraphicsPipelines)    \
    X(vkCreateComputePipelines)     \
    X(vkDestroyPipeline)            \
    X(vkCreateCommandPool)          \
    X(vkDestroyCommandPool)         \
    X(vkResetCommandPool)           \
    X(vkAllocateCommandBuffers)     \
    X(vkFreeCommandBuffers)         \
    X(vkBeginCommandBuffer)         \
    X(vkEndCommandBuffer)           \
    X(vkCreateFence)                \
    X(vkDestroyFence)               \
    X(vkWaitForFences)              \
    X(vkResetFences)                \
    X(vkQueueSubmit)                \
    X(vkQueueWaitIdle)              \
    X(vkDeviceWaitIdle)             \
    X(vkCmdPipelineBarrier)         \
    X(vkCmdCopyBuffer)              \
    X(vkCmdCopyBufferToImage)       \
    X(vkCmdCopyImageToBuffer)       \
    X(vkCmdCopyImage)               \
    X(vkCmdBlitImage)               \
    X(vkCmdUpdateBuffer)            \
    X(vkCmdBeginRendering)          \
    X(vkCmdEndRendering)            \
    X(vkCmdBindPipeline)            \
    X(vkCmdSetViewport)             \
    X(vkCmdSetScissor)              \
    X(vkCmdSetFrontFace)            \
    X(vkCmdPushConstants)           \
    X(vkCmdPushDescriptorSetKHR)    \
    X(vkCmdBindVertexBuffers)       \
    X(vkCmdBindIndexBuffer)         \
    X(vkCmdDraw)                    \
    X(vkCmdDrawIndexed)             \
    X(vkCmdDispatch)

struct Functions {
#define OPAL_VK_DECLARE(name) PFN_##name name = nullptr;
    OPAL_VK_INSTANCE_FUNCTIONS(OPAL_VK_DECLARE)
    OPAL_VK_DEVICE_FUNCTIONS(OPAL_VK_DECLARE)
#undef OPAL_VK_DECLARE
    // Optional (VK_EXT_debug_utils on the host's instance): names objects for validation
    // messages and captures; left null when the host did not enable the extension.
    PFN_vkSetDebugUtilsObjectNameEXT vkSetDebugUtilsObjectNameEXT = nullptr;
};

// Loads the instance-level functions. A missing one gives UNSUPPORTED + MISSING_FUNCTION.
core::Result load_instance_functions(const core::Context& context, PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                                     VkInstance instance, Functions* functions);
// Loads the device-level functions (after load_instance_functions).
core::Result load_device_functions(const core::Context& context, PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                                   VkInstance instance, VkDevice device, Functions* functions);

// "VK_ERROR_OUT_OF_DEVICE_MEMORY", ...; "VkResult(<n>)" for codes this build does not name.
const char* vk_result_name(VkResult result);

// Reports a failed Vulkan call: DEVICE_LOST, OUT_OF_MEMORY or BACKEND_ERROR, naming the call
// and the VkResult. Returns the opal_result so call sites can `return vk_fail(...)`.
core::Result vk_fail(const core::Context& context, VkResult result, const char* call);

// OPAL_OK for VK_SUCCESS, else vk_fail.
inline core::Result vk_check(const core::Context& context, VkResult result, const char* call) {
    return result == VK_SUCCESS ? OPAL_OK : vk_fail(context, result, call);
}

}  // namespace opal::backends::vulkan
