/* vulkan_engine.h — the "engine" side shared by the Vulkan examples: a headless Vulkan 1.3 device
 * with what opal_vulkan.h requires, the engine's frames in flight, its own barriers and render
 * passes, the description of a frame for Opal, a PNG dump and cleanup. Nothing here is Opal's API
 * except create_opal_vulkan() and describe_frame(): the examples' .c files show the Opal calls.
 * Header-only (static inline functions: an example that uses only some gets no warning).
 *
 * FRAMES IN FLIGHT
 *   The engine records frame F while the GPU may still execute frame F - 1. Each of the
 *   FRAMES_IN_FLIGHT frame slots has its own command buffer, fence, colour + depth targets and
 *   read-back buffer, and frame F (1, 2, 3, ...) uses slot (F - 1) % FRAMES_IN_FLIGHT. Before
 *   recording frame F, begin_frame() waits for that slot's fence, that is until frame
 *   F - FRAMES_IN_FLIGHT has completed on the GPU: exactly the promise Opal asks for with
 *   opal_vulkan_backend_desc.frames_in_flight = FRAMES_IN_FLIGHT, and every Opal call of frame F
 *   passes opal_vulkan_frame_targets.frame_index = F. Only then are that slot's command buffer,
 *   targets and read-back buffer reused.
 *
 * Before including it, an example may define WIDTH, HEIGHT, EXAMPLE_NAME (for messages) and
 * FRAMES_IN_FLIGHT (default 2). */
#ifndef OPAL_EXAMPLES_VULKAN_ENGINE_H
#define OPAL_EXAMPLES_VULKAN_ENGINE_H

#include <opal/opal.h>
#include <opal/opal_vulkan.h>
#include <vulkan/vulkan.h>

#include "example_common.h" /* WIDTH, HEIGHT, opal_ok, create_opal_context, describe_camera, stb */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FRAMES_IN_FLIGHT
#define FRAMES_IN_FLIGHT 2
#endif

#define DEPTH_FORMAT VK_FORMAT_D32_SFLOAT

/* An image with its memory and a 2D view of mip 0. */
typedef struct Image {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
    VkFormat format;
} Image;

/* What one frame in flight owns. */
typedef struct FrameSlot {
    VkCommandBuffer commands;
    VkFence fence;          /* signalled when the GPU has finished the slot's last frame */
    uint64_t frame_index;   /* that frame (0: none yet) */
    Image color, depth;     /* the slot's render targets */
    VkBuffer readback;      /* host-visible: the frame copies its pictures here */
    VkDeviceMemory readback_memory;
    void* readback_data;    /* mapped for the program's lifetime */
} FrameSlot;

/* Everything the "engine" owns. Zero-initialised so cleanup() can run after any failure. */
typedef struct App {
    VkInstance instance;
    VkPhysicalDevice physical_device;
    VkDevice device;
    uint32_t queue_family;
    VkQueue queue;
    VkCommandPool pool;
    FrameSlot frames[FRAMES_IN_FLIGHT];
    uint64_t frame_index; /* the host's frame counter: the frame being recorded (1, 2, 3, ...) */
    opal_context context;
    opal_backend backend;
} App;

static inline int vk_ok(VkResult result, const char* call)
{
    if (result == VK_SUCCESS)
        return 1;
    fprintf(stderr, EXAMPLE_NAME ": %s failed with VkResult %d\n", call, (int)result);
    return 0;
}

/* ---- the device ---------------------------------------------------------------------------- */

static inline int has_device_extension(VkPhysicalDevice device, const char* name)
{
    uint32_t count = 0, i;
    VkExtensionProperties* extensions;
    int found = 0;
    vkEnumerateDeviceExtensionProperties(device, NULL, &count, NULL);
    extensions = (VkExtensionProperties*)calloc(count ? count : 1, sizeof(*extensions));
    if (!extensions)
        return 0;
    vkEnumerateDeviceExtensionProperties(device, NULL, &count, extensions);
    for (i = 0; i < count; ++i)
        if (strcmp(extensions[i].extensionName, name) == 0)
            found = 1;
    free(extensions);
    return found;
}

/* Instance, device and queue with what opal_vulkan.h requires: Vulkan 1.3 with the
 * dynamicRendering feature, VK_KHR_push_descriptor, and a queue that does graphics and compute.
 * Nothing more: Opal's shaders need no other feature (maintenance4 included). The program enables
 * no layer itself; the tests add the validation layer through the loader's environment. */
static inline int create_device(App* app)
{
    VkApplicationInfo application = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
    VkInstanceCreateInfo instance_info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    VkPhysicalDevice devices[16];
    uint32_t device_count = 16, i, j;
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    VkPhysicalDeviceVulkan13Features features13 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    const char* extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    VkDeviceCreateInfo device_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};

    application.pApplicationName = EXAMPLE_NAME;
    application.apiVersion = VK_API_VERSION_1_3; /* Opal calls core 1.3 entry points */
    instance_info.pApplicationInfo = &application;
    if (!vk_ok(vkCreateInstance(&instance_info, NULL, &app->instance), "vkCreateInstance"))
        return 0;

    /* The first device with 1.3, push descriptors and a graphics+compute queue family. */
    if (!vk_ok(vkEnumeratePhysicalDevices(app->instance, &device_count, devices), "vkEnumeratePhysicalDevices"))
        return 0;
    for (i = 0; i < device_count && !app->physical_device; ++i) {
        VkPhysicalDeviceProperties properties;
        VkQueueFamilyProperties families[16];
        uint32_t family_count = 16;
        vkGetPhysicalDeviceProperties(devices[i], &properties);
        if (properties.apiVersion < VK_API_VERSION_1_3 ||
            !has_device_extension(devices[i], VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME))
            continue;
        vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &family_count, families);
        for (j = 0; j < family_count; ++j) {
            const VkQueueFlags needed = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
            if ((families[j].queueFlags & needed) == needed) {
                app->physical_device = devices[i];
                app->queue_family = j;
                printf("device: %s\n", properties.deviceName);
                break;
            }
        }
    }
    if (!app->physical_device) {
        fprintf(stderr, EXAMPLE_NAME ": no Vulkan 1.3 device with VK_KHR_push_descriptor\n");
        return 0;
    }

    queue_info.queueFamilyIndex = app->queue_family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    features13.dynamicRendering = VK_TRUE; /* Opal (and this engine) render with vkCmdBeginRendering */
    device_info.pNext = &features13;
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.enabledExtensionCount = 1;
    device_info.ppEnabledExtensionNames = extensions;
    if (!vk_ok(vkCreateDevice(app->physical_device, &device_info, NULL, &app->device), "vkCreateDevice"))
        return 0;
    vkGetDeviceQueue(app->device, app->queue_family, 0, &app->queue);
    return 1;
}

static inline uint32_t memory_type(const App* app, uint32_t type_bits, VkMemoryPropertyFlags flags)
{
    VkPhysicalDeviceMemoryProperties properties;
    uint32_t i;
    vkGetPhysicalDeviceMemoryProperties(app->physical_device, &properties);
    for (i = 0; i < properties.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) && (properties.memoryTypes[i].propertyFlags & flags) == flags)
            return i;
    return UINT32_MAX;
}

/* ---- the engine's resources ---------------------------------------------------------------- */

/* A WIDTH x HEIGHT render target with its memory and a 2D view of mip 0 (`aspect`: for depth
 * formats the depth aspect only, as Opal both attaches and samples it). */
static inline int create_image(App* app, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect,
                               Image* out)
{
    VkImageCreateInfo info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    VkMemoryRequirements requirements;
    VkMemoryAllocateInfo allocate = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    VkImageViewCreateInfo view_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};

    out->format = format;
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent.width = WIDTH;
    info.extent.height = HEIGHT;
    info.extent.depth = 1;
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    if (!vk_ok(vkCreateImage(app->device, &info, NULL, &out->image), "vkCreateImage"))
        return 0;
    vkGetImageMemoryRequirements(app->device, out->image, &requirements);
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = memory_type(app, requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!vk_ok(vkAllocateMemory(app->device, &allocate, NULL, &out->memory), "vkAllocateMemory") ||
        !vk_ok(vkBindImageMemory(app->device, out->image, out->memory, 0), "vkBindImageMemory"))
        return 0;
    view_info.image = out->image;
    view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = format;
    view_info.subresourceRange.aspectMask = aspect;
    view_info.subresourceRange.levelCount = 1;
    view_info.subresourceRange.layerCount = 1;
    return vk_ok(vkCreateImageView(app->device, &view_info, NULL, &out->view), "vkCreateImageView");
}

/* A buffer in host-visible, coherent memory, mapped at *data. The examples' small meshes live in
 * such buffers, written once before the first submission (a queue submission makes earlier host
 * writes visible to the device); a real engine would upload them to device-local memory. */
static inline int create_host_buffer(App* app, VkDeviceSize size, VkBufferUsageFlags usage, VkBuffer* buffer,
                                     VkDeviceMemory* memory, void** data)
{
    VkBufferCreateInfo info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    VkMemoryRequirements requirements;
    VkMemoryAllocateInfo allocate = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.size = size;
    info.usage = usage;
    if (!vk_ok(vkCreateBuffer(app->device, &info, NULL, buffer), "vkCreateBuffer"))
        return 0;
    vkGetBufferMemoryRequirements(app->device, *buffer, &requirements);
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = memory_type(app, requirements.memoryTypeBits,
                                           VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    return vk_ok(vkAllocateMemory(app->device, &allocate, NULL, memory), "vkAllocateMemory") &&
           vk_ok(vkBindBufferMemory(app->device, *buffer, *memory, 0), "vkBindBufferMemory") &&
           vk_ok(vkMapMemory(app->device, *memory, 0, VK_WHOLE_SIZE, 0, data), "vkMapMemory");
}

/* The frame slots: per slot a command buffer, a fence (created signalled: no frame to wait for
 * yet), a colour target of `color_format` and a DEPTH_FORMAT depth target, and a read-back
 * buffer of readback_bytes. Usage as opal_vulkan.h's REQUIRED IMAGE USAGE asks: colour as an
 * attachment (and a copy source, for the read-back), depth as an attachment and SAMPLED (Opal's
 * modules read the host's depth). */
static inline int create_frames(App* app, VkFormat color_format, VkDeviceSize readback_bytes)
{
    VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    VkCommandBufferAllocateInfo allocate_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    int i;
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT; /* each frame re-records its own */
    pool_info.queueFamilyIndex = app->queue_family;
    if (!vk_ok(vkCreateCommandPool(app->device, &pool_info, NULL, &app->pool), "vkCreateCommandPool"))
        return 0;
    allocate_info.commandPool = app->pool;
    allocate_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocate_info.commandBufferCount = 1;
    fence_info.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    for (i = 0; i < FRAMES_IN_FLIGHT; ++i) {
        FrameSlot* slot = &app->frames[i];
        if (!vk_ok(vkAllocateCommandBuffers(app->device, &allocate_info, &slot->commands),
                   "vkAllocateCommandBuffers") ||
            !vk_ok(vkCreateFence(app->device, &fence_info, NULL, &slot->fence), "vkCreateFence") ||
            !create_image(app, color_format, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                          VK_IMAGE_ASPECT_COLOR_BIT, &slot->color) ||
            !create_image(app, DEPTH_FORMAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                          VK_IMAGE_ASPECT_DEPTH_BIT, &slot->depth) ||
            !create_host_buffer(app, readback_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, &slot->readback,
                                &slot->readback_memory, &slot->readback_data))
            return 0;
    }
    return 1;
}

/* ---- Opal on the engine's device ----------------------------------------------------------- */

/* Opal's context (warnings and errors logged to stderr) and a Vulkan backend on the engine's
 * device. Opal loads Vulkan through get_instance_proc_addr, so it uses exactly the loader (and
 * layers) the engine uses. frames_in_flight is the engine's promise (see FRAMES IN FLIGHT
 * above): Opal destroys nothing a frame still in flight may use. */
static inline int create_opal_vulkan(App* app)
{
    opal_vulkan_backend_desc backend_desc;
    int ok = create_opal_context(&app->context); /* example_common.h */
    ok = ok && opal_ok(opal_vulkan_backend_desc_defaults(&backend_desc), "opal_vulkan_backend_desc_defaults");
    if (!ok)
        return 0;
    backend_desc.instance = app->instance;
    backend_desc.physical_device = app->physical_device;
    backend_desc.device = app->device;
    backend_desc.queue_family_index = app->queue_family;
    backend_desc.queue = app->queue; /* used only by Opal's blocking calls (uploads, read-back) */
    backend_desc.get_instance_proc_addr = vkGetInstanceProcAddr;
    backend_desc.frames_in_flight = FRAMES_IN_FLIGHT;
    return opal_ok(opal_backend_create_vulkan(app->context, &backend_desc, &app->backend),
                   "opal_backend_create_vulkan");
}

/* ---- the frame loop ------------------------------------------------------------------------ */

/* The slot of frame `frame_index` (1, 2, 3, ...). */
static inline FrameSlot* slot_of(App* app, uint64_t frame_index)
{
    return &app->frames[(frame_index - 1) % FRAMES_IN_FLIGHT];
}

/* Starts the next frame, F = ++app->frame_index: waits until the GPU has finished frame
 * F - FRAMES_IN_FLIGHT (the slot's last), then begins the slot's command buffer. Until this frame
 * is submitted, the slot's read-back buffer still holds the pictures of frame slot->frame_index
 * (0: none), for the caller to read now. NULL on failure. */
static inline FrameSlot* begin_frame(App* app)
{
    VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    FrameSlot* slot = slot_of(app, ++app->frame_index);
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    if (!vk_ok(vkWaitForFences(app->device, 1, &slot->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences") ||
        !vk_ok(vkBeginCommandBuffer(slot->commands, &begin), "vkBeginCommandBuffer"))
        return NULL;
    return slot;
}

/* Ends and submits the slot's frame; its fence signals when the GPU is done with it. A last
 * barrier makes the frame's copies into the read-back buffer visible to the CPU by then. */
static inline int submit_frame(App* app, FrameSlot* slot)
{
    VkMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(slot->commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0,
                         NULL, 0, NULL);
    if (!vk_ok(vkEndCommandBuffer(slot->commands), "vkEndCommandBuffer") ||
        !vk_ok(vkResetFences(app->device, 1, &slot->fence), "vkResetFences"))
        return 0;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &slot->commands;
    if (!vk_ok(vkQueueSubmit(app->queue, 1, &submit, slot->fence), "vkQueueSubmit"))
        return 0;
    slot->frame_index = app->frame_index;
    return 1;
}

/* Waits until every submitted frame has completed (the read-back buffers then hold them all). */
static inline int finish_frames(App* app)
{
    VkFence fences[FRAMES_IN_FLIGHT];
    int i;
    for (i = 0; i < FRAMES_IN_FLIGHT; ++i)
        fences[i] = app->frames[i].fence;
    return vk_ok(vkWaitForFences(app->device, FRAMES_IN_FLIGHT, fences, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

/* One layout transition (or, with old == new, a plain dependency) of a whole single-mip image. */
static inline void image_barrier(VkCommandBuffer commands, VkImage image, VkImageAspectFlags aspect,
                                 VkImageLayout old_layout, VkImageLayout new_layout, VkPipelineStageFlags src_stages,
                                 VkAccessFlags src_access, VkPipelineStageFlags dst_stages, VkAccessFlags dst_access)
{
    VkImageMemoryBarrier barrier = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = dst_access;
    barrier.oldLayout = old_layout;
    barrier.newLayout = new_layout;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange.aspectMask = aspect;
    barrier.subresourceRange.levelCount = 1;
    barrier.subresourceRange.layerCount = 1;
    vkCmdPipelineBarrier(commands, src_stages, dst_stages, 0, 0, NULL, 0, NULL, 1, &barrier);
}

/* Begins the engine's own pass over the slot's targets, cleared to `clear_color` and depth 1:
 * the colour target ends up in COLOR_ATTACHMENT_OPTIMAL and the depth target in
 * DEPTH_ATTACHMENT_OPTIMAL. Their old contents are discarded (from layout UNDEFINED); the
 * transitions still wait for the stages that last used the images (the read-back copy, the
 * attachments, Opal's depth reads). Here those commands have completed, as begin_frame waited
 * for the slot's fence, but a barrier that does not rely on it stays right when the frame
 * pacing changes. The caller draws, then vkCmdEndRendering. */
static inline void begin_engine_pass(FrameSlot* slot, const float clear_color[4])
{
    VkRenderingAttachmentInfo color = {.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    VkRenderingAttachmentInfo depth = {.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    VkRenderingInfo rendering = {.sType = VK_STRUCTURE_TYPE_RENDERING_INFO};
    image_barrier(slot->commands, slot->color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    image_barrier(slot->commands, slot->depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                  VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                      VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                  0, VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                  VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    color.imageView = slot->color.view;
    color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    memcpy(color.clearValue.color.float32, clear_color, 4 * sizeof(float));
    depth.imageView = slot->depth.view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depth.clearValue.depthStencil.depth = 1.0f;
    rendering.renderArea.extent.width = WIDTH;
    rendering.renderArea.extent.height = HEIGHT;
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &color;
    rendering.pDepthAttachment = &depth;
    vkCmdBeginRendering(slot->commands, &rendering);
}

/* Copies the slot's colour target (in TRANSFER_SRC_OPTIMAL, with its writes made available to
 * the copy) into its read-back buffer at `offset` bytes. */
static inline void copy_to_readback(FrameSlot* slot, VkDeviceSize offset)
{
    VkBufferImageCopy region;
    memset(&region, 0, sizeof(region));
    region.bufferOffset = offset;
    region.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
    region.imageSubresource.layerCount = 1;
    region.imageExtent.width = WIDTH;
    region.imageExtent.height = HEIGHT;
    region.imageExtent.depth = 1;
    vkCmdCopyImageToBuffer(slot->commands, slot->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, slot->readback, 1,
                           &region);
}

/* Describes the slot's targets to Opal for the frame being recorded: the command buffer, both
 * images with their views, formats and size, and the host's frame counter, chained into an
 * opal_frame_desc with the camera at `eye` looking at `target` (camera.h's lens, Vulkan's [0, 1]
 * clip depth). The LAYOUTS are left UNDEFINED: the caller states them before each Opal call
 * (layout_before: what its earlier commands left; layout_after: what it wants next). `targets`
 * must outlive the Opal calls that take `frame`. */
static inline int describe_frame(const App* app, const FrameSlot* slot, const float eye[3], const float target[3],
                                 opal_vulkan_frame_targets* targets, opal_frame_desc* frame)
{
    memset(targets, 0, sizeof(*targets));
    targets->header.type = OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS;
    targets->header.size = sizeof(*targets);
    targets->command_buffer = slot->commands; /* recording, outside any render pass */
    targets->color.image = slot->color.image;
    targets->color.view = slot->color.view;
    targets->color.format = slot->color.format;
    targets->color.width = WIDTH;
    targets->color.height = HEIGHT;
    targets->depth.image = slot->depth.image;
    targets->depth.view = slot->depth.view;
    targets->depth.format = slot->depth.format;
    targets->depth.width = WIDTH;
    targets->depth.height = HEIGHT;
    targets->frame_index = app->frame_index; /* the same for every Opal call of this frame */
    return describe_camera(eye, target, OPAL_CLIP_DEPTH_ZERO_TO_ONE, targets, frame);
}

/* Writes WIDTH x HEIGHT RGBA8 pixels as a PNG. Texel row 0 is the bottom of the picture (NDC
 * y = -1), PNG's first row is the top: stb flips while writing. */
static inline int write_png(const unsigned char* pixels, const char* path)
{
    stbi_flip_vertically_on_write(1);
    if (!stbi_write_png(path, WIDTH, HEIGHT, 4, pixels, WIDTH * 4)) {
        fprintf(stderr, EXAMPLE_NAME ": could not write %s\n", path);
        return 0;
    }
    printf("wrote %s (%dx%d)\n", path, WIDTH, HEIGHT);
    return 1;
}

/* Opal first, once the GPU has finished every frame (opal_backend_destroy requires it), then
 * the engine's objects. The examples destroy their Opal objects (renderers, lightings) before
 * calling this, after finish_frames(). */
static inline int cleanup(App* app)
{
    int ok = 1, i;
    if (app->device)
        vkDeviceWaitIdle(app->device);
    if (app->backend && !opal_ok(opal_backend_destroy(app->backend), "opal_backend_destroy"))
        ok = 0;
    if (app->context && !opal_ok(opal_context_destroy(app->context), "opal_context_destroy"))
        ok = 0;
    if (!app->device) {
        if (app->instance)
            vkDestroyInstance(app->instance, NULL);
        return ok;
    }
    for (i = 0; i < FRAMES_IN_FLIGHT; ++i) {
        FrameSlot* slot = &app->frames[i];
        Image* images[2];
        int k;
        images[0] = &slot->color, images[1] = &slot->depth;
        for (k = 0; k < 2; ++k) {
            vkDestroyImageView(app->device, images[k]->view, NULL);
            vkDestroyImage(app->device, images[k]->image, NULL);
            vkFreeMemory(app->device, images[k]->memory, NULL);
        }
        vkDestroyBuffer(app->device, slot->readback, NULL);
        vkFreeMemory(app->device, slot->readback_memory, NULL); /* unmaps it */
        vkDestroyFence(app->device, slot->fence, NULL);
    }
    vkDestroyCommandPool(app->device, app->pool, NULL); /* frees the command buffers */
    vkDestroyDevice(app->device, NULL);
    vkDestroyInstance(app->instance, NULL);
    return ok;
}

#endif /* OPAL_EXAMPLES_VULKAN_ENGINE_H */
