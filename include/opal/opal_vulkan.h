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
 *   host's images arrive in layout_before and are left in layout_after. Command buffers that Opal
 *   recorded into must be submitted to one queue in the order they were recorded (Opal tracks the
 *   layout and last use of each of its own buffers and images at record time, and derives every
 *   barrier from that last use to the next).
 *   What the host does with its images before and after the frame is unknown to Opal, so the
 *   layouts stand for it:
 *   - Opal's first barrier on a host image waits for the stages, and makes available the
 *     writes, of the use layout_before stands for (list below). The host's earlier work on the
 *     image must be ordered before that use, as the host's own barrier into layout_before for
 *     that use orders it. In a read-only layout the host's writes must also be visible to the
 *     listed reads already: Opal then reads the image in that layout without a barrier.
 *   - Opal's last barrier on the image makes its writes visible to the use layout_after stands
 *     for. The host's next use must lie within it, or the host records its own barrier after
 *     Opal's (Opal's last barrier waits for all of Opal's work on the image).
 *   The use each layout stands for (stages; accesses):
 *   - COLOR_ATTACHMENT_OPTIMAL: colour attachment output; colour attachment read and write.
 *   - DEPTH_STENCIL_ATTACHMENT_OPTIMAL, DEPTH_ATTACHMENT_OPTIMAL, STENCIL_ATTACHMENT_OPTIMAL and
 *     the two mixed depth/stencil attachment layouts: early and late fragment tests;
 *     depth/stencil attachment read and write.
 *   - DEPTH_STENCIL_READ_ONLY_OPTIMAL, DEPTH_READ_ONLY_OPTIMAL, STENCIL_READ_ONLY_OPTIMAL: early
 *     and late fragment tests, vertex, fragment and compute shaders; depth/stencil attachment
 *     read and shader read.
 *   - SHADER_READ_ONLY_OPTIMAL: vertex, fragment and compute shaders; shader read.
 *   - ATTACHMENT_OPTIMAL, READ_ONLY_OPTIMAL: as the colour or depth entries above, by the
 *     image's format.
 *   - TRANSFER_SRC_OPTIMAL: transfer; transfer read. TRANSFER_DST_OPTIMAL: transfer; transfer
 *     write.
 *   - PRESENT_SRC_KHR, SHARED_PRESENT_KHR: colour attachment output; no access. On entry the
 *     barrier chains with an acquire semaphore the host's submission waits for at that stage; on
 *     exit the host's semaphore signal orders the presentation after Opal's commands.
 *   - PREINITIALIZED (layout_before only): host; host write.
 *   - GENERAL and UNDEFINED name no use, so Opal takes every stage in which a host renders to,
 *     samples or copies an image: colour attachment output, early and late fragment tests,
 *     vertex, fragment and compute shaders and transfer, with all their reads and writes (never
 *     VK_PIPELINE_STAGE_ALL_COMMANDS_BIT or the MEMORY access bits). A host that uses its images
 *     in other stages (ray tracing, say) records its own barrier; a layout that names the use is
 *     both precise and cheaper.
 *
 * REQUIRED IMAGE USAGE
 *   colour: VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, plus VK_IMAGE_USAGE_SAMPLED_BIT for calls that
 *           read the scene colour (opal_particle_renderer_apply_heat_shimmer);
 *   depth:  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT and VK_IMAGE_USAGE_SAMPLED_BIT (modules
 *           read the host depth).
 *   Views must be 2D, mip 0, one layer. For the depth-stencil formats the depth view must show
 *   the DEPTH aspect only: Opal both attaches and samples it, and Vulkan samples one aspect at a
 *   time (Opal never touches stencil).
 *
 * FRAMES IN FLIGHT AND OBJECT LIFETIME
 *   A host records frame F+1 while the GPU may still execute frame F. Opal never destroys,
 *   reuses for other data or rewrites from the CPU an object of its own that a command buffer
 *   it recorded into may still execute:
 *   - Set opal_vulkan_backend_desc.frames_in_flight to N (1..16), the most frames the host lets
 *     the GPU work on at once, and pass each frame's opal_vulkan_frame_targets.frame_index: the
 *     host's frame counter, starting at 1 and increasing by one per frame (equal for every Opal
 *     call into the same frame). Promise: before recording frame F, the host has waited until
 *     frame F - N has completed on the GPU (the fence wait every engine does before reusing a
 *     frame's command buffer).
 *   - Objects Opal releases (a destroyed renderer's images, a replaced detail volume, a
 *     transient target evicted after a resize) go to a release queue tagged with the newest
 *     frame index seen, and are destroyed when a frame index N later arrives. Opal's transient
 *     targets (reduced-resolution layers, heat and scene copies) are recycled by size and format
 *     rather than recreated, so changing sizes every frame allocates nothing after warm-up.
 *   - frames_in_flight = 0 (the default) means the host gives no pacing: frame_index must then be
 *     0, and released objects wait until opal_backend_destroy. Only hosts that never release
 *     objects while frames are pending should run this way.
 *   - opal_backend_destroy destroys everything at once: the host must first wait until every
 *     command buffer Opal recorded into has completed (for example vkDeviceWaitIdle).
 *   opal_memory_usage counts live objects only; memory waiting in the release queue returns to
 *   Opal's memory blocks (MEMORY) as the frames complete.
 *
 * MEMORY
 *   Opal sub-allocates its buffers and images: each memory type it uses gets 16 MiB blocks (one
 *   vkAllocateMemory each, buffers and images in separate blocks, so bufferImageGranularity never
 *   applies), and small resources take aligned ranges of them. A resource gets its own
 *   allocation when it is larger than 4 MiB, when the driver requires a dedicated allocation for
 *   it (VkMemoryDedicatedRequirements), or when the driver prefers one and the resource has at
 *   least 1 MiB (a smaller one still takes a range: the preference is a hint). Host-visible, coherent blocks are mapped once and stay mapped. An
 *   empty block goes back to the driver while another of its kind remains; the last of each kind
 *   stays until opal_backend_destroy.
 *
 * DEVICE FEATURES
 *   Opal's shaders are SPIR-V 1.5 for Vulkan 1.2, so VkPhysicalDeviceVulkan13Features::
 *   maintenance4 is NOT required (compute workgroup sizes are literals, not LocalSizeId); a host
 *   may enable it or not. Opal's barriers are synchronization 1 (vkCmdPipelineBarrier), so the
 *   synchronization2 feature is not required either.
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

/* ---- identifiers -----------------------------------------------------------------------------
 * This header's owner number (opal.h, "identifier ranges"): its structure types lie in
 * 200..299 and its message ids in 2000..2999. */
#define OPAL_VULKAN_ID_OWNER 2

/** The structure types of the Vulkan backend (opal_struct_header.type). */
typedef enum opal_vulkan_structure_type {
    OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC = 200,
    OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS = 201,
    OPAL_STRUCTURE_TYPE_VULKAN_BUFFER = 202,
    OPAL_STRUCTURE_TYPE_VULKAN_TEXTURE = 203,
    OPAL_VULKAN_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_vulkan_structure_type;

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
    /** The most frames the host lets the GPU execute at once (1..16), or 0: no frame pacing (see
     *  FRAMES IN FLIGHT AND OBJECT LIFETIME). Added in 0.2; default 0. */
    uint32_t frames_in_flight;
    uint32_t reserved;                            /**< must be 0 */
} opal_vulkan_backend_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_vulkan_backend_desc_defaults(opal_vulkan_backend_desc* desc);
/** What opal_vulkan_backend_desc_defaults(desc) calls: size is sizeof(opal_vulkan_backend_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_vulkan_backend_desc_defaults_sized(opal_vulkan_backend_desc* desc, uint32_t size);
#define opal_vulkan_backend_desc_defaults(desc) opal_vulkan_backend_desc_defaults_sized((desc), (uint32_t)sizeof(opal_vulkan_backend_desc))

/** Creates a Vulkan backend on the host's device.
 *  Errors: INVALID_ARGUMENT (NULL handles, struct type/size, frames_in_flight above 16:
 *  OPAL_MESSAGE_FRAMES_IN_FLIGHT_RANGE, reserved not 0: OPAL_MESSAGE_RESERVED_NOT_ZERO), UNSUPPORTED (device below 1.3,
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
    /** The host's frame counter (1, 2, 3, ...; the same for every Opal call into one frame) on a
     *  backend with frames_in_flight > 0; 0 on a backend without pacing. It must never decrease.
     *  Added in 0.2; default 0. */
    uint64_t frame_index;
} opal_vulkan_frame_targets;

/** The Vulkan part of an opal_host_buffer (chained into its header.next): a VkBuffer of the
 *  backend's VkDevice, bound to memory. `usage` repeats the buffer's VkBufferUsageFlags so Opal
 *  can refuse a binding the buffer was not made for (a vertex buffer needs
 *  VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, an index buffer VK_BUFFER_USAGE_INDEX_BUFFER_BIT). */
typedef struct opal_vulkan_buffer {
    opal_struct_header header;  /**< OPAL_STRUCTURE_TYPE_VULKAN_BUFFER; next must be NULL */
    VkBuffer buffer;            /**< required */
    VkBufferUsageFlags usage;   /**< the usage the buffer was created with */
    uint32_t reserved;          /**< must be 0 */
} opal_vulkan_buffer;

/** The Vulkan part of an opal_host_texture: a VkImage of the backend's VkDevice (optimal
 *  tiling, one sample, VK_IMAGE_USAGE_SAMPLED_BIT), the view Opal samples and the layout the
 *  image is in whenever Opal's recorded work runs. opal_host_texture's width, height and depth
 *  must be within the device's maxImageDimension2D / 3D (OPAL_MESSAGE_HOST_TEXTURE_EXTENT). */
typedef struct opal_vulkan_texture {
    opal_struct_header header;  /**< OPAL_STRUCTURE_TYPE_VULKAN_TEXTURE; next must be NULL */
    VkImage image;              /**< required */
    /** required: a view of opal_host_texture.type (2D or 3D), colour aspect; its mips and
     *  swizzle are what is sampled */
    VkImageView view;
    /** the view's format: a single-plane format of Vulkan 1.3 the device samples with linear
     *  filtering in optimal tiling (no integer, depth, stencil or multi-planar formats);
     *  VK_FORMAT_UNDEFINED is refused (OPAL_MESSAGE_HOST_TEXTURE_FORMAT_UNDEFINED) */
    VkFormat format;
    /** VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL or VK_IMAGE_LAYOUT_GENERAL */
    VkImageLayout layout;
} opal_vulkan_texture;

#ifdef __cplusplus
}
#endif

#endif /* OPAL_VULKAN_H */
