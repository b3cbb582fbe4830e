/*
 * opal_vulkan.h — Opal's Vulkan 1.3 backend on the host's device.
 *
 * REQUIREMENTS ON THE HOST'S DEVICE
 *   - Vulkan 1.3 (apiVersion of the instance and device >= 1.3) with the dynamicRendering
 *     feature enabled (VkPhysicalDeviceVulkan13Features::dynamicRendering).
 *   - The device extension VK_KHR_push_descriptor enabled: Opal pushes its descriptors into the
 *     host's command buffer, so it keeps no descriptor pools whose lifetime would depend on the
 *     host's frames in flight.
 *   - A queue (with its family) that supports graphics and compute. Opal uses it only inside
 *     calls documented as BLOCKING (resource creation with initial data and read-back), where it
 *     submits its own command buffer and waits on a fence. The host must not use that queue from
 *     another thread during such a call (Vulkan's external synchronisation of queues).
 *   Functions are loaded through get_instance_proc_addr; the library does not link libvulkan.
 *
 * PER FRAME
 *   The host passes an opal_vulkan_frame_targets with its command buffer in the recording state,
 *   outside any render pass. Opal records into it and never submits, presents or waits. The
 *   host's images arrive in layout_before and are left in layout_after; Opal synchronises them
 *   with a barrier from all prior commands (ALL_COMMANDS, MEMORY_WRITE) on entry and to all later
 *   commands on exit. Command buffers that Opal recorded into must be submitted in the order they
 *   were recorded. Required image usage: colour COLOR_ATTACHMENT; depth DEPTH_STENCIL_ATTACHMENT
 *   and SAMPLED (modules read the host depth); views must be 2D, mip 0, one layer. For the
 *   depth-stencil formats the depth view must show the DEPTH aspect only: Opal both attaches and
 *   samples it, and Vulkan samples one aspect at a time (Opal never touches stencil).
 *
 * THREADING: as the context; the host's VkDevice may be used by other threads meanwhile.
 */
#ifndef OPAL_VULKAN_H
#define OPAL_VULKAN_H

#include "opal.h"
#include <vulkan/vulkan_core.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct opal_vulkan_backend_desc {
    opal_struct_header header;                    /**< OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC */
    VkInstance instance;                          /**< required */
    VkPhysicalDevice physical_device;             /**< required */
    VkDevice device;                              /**< required, created from physical_device */
    uint32_t queue_family_index;                  /**< family of `queue` */
    VkQueue queue;                                /**< required: graphics + compute */
    PFN_vkGetInstanceProcAddr get_instance_proc_addr; /**< required */
    /** The host's allocator for Vulkan objects, or NULL. Must outlive the backend. */
    const VkAllocationCallbacks* allocation_callbacks;
    /** A pipeline cache to create pipelines with, or VK_NULL_HANDLE. Must outlive the backend. */
    VkPipelineCache pipeline_cache;
} opal_vulkan_backend_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_vulkan_backend_desc_defaults(opal_vulkan_backend_desc* desc);

/** Creates a Vulkan backend on the host's device.
 *  Errors: INVALID_ARGUMENT (NULL handles, struct type/size), UNSUPPORTED (device below 1.3,
 *  missing function: the message names it), OUT_OF_MEMORY, BACKEND_ERROR (a VkResult, named).
 *  Lifetime: until opal_backend_destroy; the device and instance must outlive it. */
OPAL_API opal_result opal_backend_create_vulkan(opal_context context, const opal_vulkan_backend_desc* desc,
                                                opal_backend* out);

/** One host image as Opal should use it this frame. */
typedef struct opal_vulkan_image {
    VkImage image;               /**< required */
    VkImageView view;            /**< required: 2D view of mip 0, layer 0 */
    VkFormat format;             /**< the image's format */
    VkImageLayout layout_before; /**< the layout it is in when the recorded commands execute */
    VkImageLayout layout_after;  /**< the layout Opal leaves it in (not UNDEFINED/PREINITIALIZED) */
    uint32_t width;              /**< > 0 */
    uint32_t height;             /**< > 0 */
} opal_vulkan_image;

/** Host render targets for one Vulkan frame, chained into opal_frame_desc.header.next.
 *  Colour formats: R8G8B8A8_UNORM/SRGB, B8G8R8A8_UNORM/SRGB, R16G16B16A16_SFLOAT,
 *  R32G32B32A32_SFLOAT. Depth formats: D16_UNORM, D32_SFLOAT, D24_UNORM_S8_UINT,
 *  D32_SFLOAT_S8_UINT. Both images must have the same extent. */
typedef struct opal_vulkan_frame_targets {
    opal_struct_header header;      /**< OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS */
    VkCommandBuffer command_buffer; /**< required: recording, outside a render pass */
    opal_vulkan_image color;
    opal_vulkan_image depth;
} opal_vulkan_frame_targets;

#ifdef __cplusplus
}
#endif

#endif /* OPAL_VULKAN_H */
