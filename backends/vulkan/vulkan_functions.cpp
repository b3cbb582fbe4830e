#include "vulkan_functions.h"

#include "core/context.h"

#include <cstdio>

namespace opal::backends::vulkan {

static core::Result missing(const core::Context& context, const char* name, const char* why) {
    return core::fail(&context, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_MISSING_FUNCTION,
                      "Vulkan function %s is not available%s", name, why);
}

core::Result load_instance_functions(const core::Context& context, PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                                     VkInstance instance, Functions* functions) {
#define OPAL_VK_LOAD_INSTANCE(name)                                                                   \
    functions->name = reinterpret_cast<PFN_##name>(get_instance_proc_addr(instance, #name));           \
    if (!functions->name) return missing(context, #name, " from get_instance_proc_addr");
    OPAL_VK_INSTANCE_FUNCTIONS(OPAL_VK_LOAD_INSTANCE)
#undef OPAL_VK_LOAD_INSTANCE
    functions->vkSetDebugUtilsObjectNameEXT = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        get_instance_proc_addr(instance, "vkSetDebugUtilsObjectNameEXT"));
    return OPAL_OK;
}

core::Result load_device_functions(const core::Context& context, PFN_vkGetInstanceProcAddr, VkInstance,
                                   VkDevice device, Functions* functions) {
    // Device-level dispatch through vkGetDeviceProcAddr skips the loader's trampoline. Core 1.3
    // entry points are absent when the instance was created for an older apiVersion; the
    // push-descriptor one when the host did not enable VK_KHR_push_descriptor.
#define OPAL_VK_LOAD_DEVICE(name)                                                                         \
    functions->name = reinterpret_cast<PFN_##name>(functions->vkGetDeviceProcAddr(device, #name));        \
    if (!functions->name)                                                                                 \
        return missing(context, #name,                                                                    \
                       " from vkGetDeviceProcAddr (the device needs Vulkan 1.3 and VK_KHR_push_descriptor " \
                       "enabled)");
    OPAL_VK_DEVICE_FUNCTIONS(OPAL_VK_LOAD_DEVICE)
#undef OPAL_VK_LOAD_DEVICE
    return OPAL_OK;
}

const char* vk_result_name(VkResult result) {
    switch (result) {
#define OPAL_VK_NAME(code) \
    case code: return #code;
        OPAL_VK_NAME(VK_SUCCESS)
        OPAL_VK_NAME(VK_NOT_READY)
        OPAL_VK_NAME(VK_TIMEOUT)
        OPAL_VK_NAME(VK_EVENT_SET)
        OPAL_VK_NAME(VK_EVENT_RESET)
        OPAL_VK_NAME(VK_INCOMPLETE)
        OPAL_VK_NAME(VK_ERROR_OUT_OF_HOST_MEMORY)
        OPAL_VK_NAME(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        OPAL_VK_NAME(VK_ERROR_INITIALIZATION_FAILED)
        OPAL_VK_NAME(VK_ERROR_DEVICE_LOST)
        OPAL_VK_NAME(VK_ERROR_MEMORY_MAP_FAILED)
        OPAL_VK_NAME(VK_ERROR_LAYER_NOT_PRESENT)
        OPAL_VK_NAME(VK_ERROR_EXTENSION_NOT_PRESENT)
        OPAL_VK_NAME(VK_ERROR_FEATURE_NOT_PRESENT)
        OPAL_VK_NAME(VK_ERROR_INCOMPATIBLE_DRIVER)
        OPAL_VK_NAME(VK_ERROR_TOO_MANY_OBJECTS)
        OPAL_VK_NAME(VK_ERROR_FORMAT_NOT_SUPPORTED)
        OPAL_VK_NAME(VK_ERROR_FRAGMENTED_POOL)
        OPAL_VK_NAME(VK_ERROR_UNKNOWN)
        OPAL_VK_NAME(VK_ERROR_OUT_OF_POOL_MEMORY)
        OPAL_VK_NAME(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        OPAL_VK_NAME(VK_ERROR_FRAGMENTATION)
        OPAL_VK_NAME(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        OPAL_VK_NAME(VK_PIPELINE_COMPILE_REQUIRED)
        OPAL_VK_NAME(VK_ERROR_SURFACE_LOST_KHR)
        OPAL_VK_NAME(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
        OPAL_VK_NAME(VK_SUBOPTIMAL_KHR)
        OPAL_VK_NAME(VK_ERROR_OUT_OF_DATE_KHR)
        OPAL_VK_NAME(VK_ERROR_VALIDATION_FAILED_EXT)
        OPAL_VK_NAME(VK_ERROR_INVALID_SHADER_NV)
#undef OPAL_VK_NAME
        default: break;
    }
    // Codes added after this build's headers: a per-thread buffer keeps the name valid for the
    // message that is formatted right after.
    thread_local char unknown[32];
    std::snprintf(unknown, sizeof(unknown), "VkResult(%d)", static_cast<int>(result));
    return unknown;
}

core::Result vk_fail(const core::Context& context, VkResult result, const char* call) {
    core::Result code = OPAL_ERROR_BACKEND_ERROR;
    uint32_t id = OPAL_MESSAGE_BACKEND_CALL_FAILED;
    if (result == VK_ERROR_DEVICE_LOST) {
        code = OPAL_ERROR_DEVICE_LOST;
        id = OPAL_MESSAGE_DEVICE_LOST;
    } else if (result == VK_ERROR_OUT_OF_HOST_MEMORY || result == VK_ERROR_OUT_OF_DEVICE_MEMORY ||
               result == VK_ERROR_OUT_OF_POOL_MEMORY) {
        code = OPAL_ERROR_OUT_OF_MEMORY;
        id = OPAL_MESSAGE_OUT_OF_MEMORY;
    }
    return core::fail(&context, code, id, "%s failed with %s", call, vk_result_name(result));
}

}  // namespace opal::backends::vulkan
