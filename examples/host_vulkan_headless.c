/* host_vulkan_headless.c — the Vulkan integration tutorial: a minimal "engine" that owns its
 * Vulkan 1.3 device and render targets and lets Opal draw into one frame.
 *
 * What an engine has to do, in order (each step is a function below):
 *   1. create a Vulkan 1.3 device with what opal_vulkan.h requires: the dynamicRendering
 *      feature, VK_KHR_push_descriptor, and a queue that does graphics and compute
 *      (maintenance4 too: Opal's compute shaders are SPIR-V 1.6);
 *   2. create its render targets: a colour image and a depth image (the depth image also
 *      SAMPLED, since Opal's modules read the host's depth);
 *   3. create an Opal context and a Vulkan backend on that device;
 *   4. each frame: begin its command buffer, describe the targets in an
 *      opal_vulkan_frame_targets (images, views, formats, the layouts they are in and the layouts
 *      Opal must leave them in), chain it into an opal_frame_desc with the camera, and call Opal's
 *      render functions (here the built-in test scene); then record its own work, submit, wait;
 *   5. destroy the backend after the GPU is done, then the context, then its own objects.
 *
 * This program renders OPAL_TEST_SCENE_LIT_MESH at 320x240 on the first Vulkan 1.3 device
 * (lavapipe works), reads the colour target back and writes a PNG to argv[1] (default
 * host_vulkan_headless.png). It exits non-zero on any failure and prints Opal's message.
 *
 * Build: cc -std=c99 host_vulkan_headless.c -lopal -lvulkan -lm (see examples/CMakeLists.txt). */
#include <opal/opal.h>
#include <opal/opal_vulkan.h>
#include <vulkan/vulkan.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#define WIDTH 320
#define HEIGHT 240

/* Everything the "engine" owns. Zero-initialised so cleanup() can run after any failure. */
typedef struct App {
    VkInstance instance;
    VkPhysicalDevice physical_device;
    VkDevice device;
    uint32_t queue_family;
    VkQueue queue;
    VkCommandPool pool;
    VkCommandBuffer commands;
    VkFence fence;
    VkImage color_image, depth_image;
    VkDeviceMemory color_memory, depth_memory;
    VkImageView color_view, depth_view;
    VkBuffer readback;
    VkDeviceMemory readback_memory;
    opal_context context;
    opal_backend backend;
} App;

static int vk_ok(VkResult result, const char* call)
{
    if (result == VK_SUCCESS)
        return 1;
    fprintf(stderr, "host_vulkan_headless: %s failed with VkResult %d\n", call, (int)result);
    return 0;
}

static int opal_ok(opal_result result, const char* call)
{
    if (result == OPAL_OK)
        return 1;
    fprintf(stderr, "host_vulkan_headless: %s failed: %s: %s\n", call, opal_result_string(result),
            opal_get_last_error_message());
    return 0;
}

/* Step 1: instance, device and queue. */
static int has_device_extension(VkPhysicalDevice device, const char* name)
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

static int create_device(App* app)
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

    application.pApplicationName = "host_vulkan_headless";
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
        fprintf(stderr, "host_vulkan_headless: no Vulkan 1.3 device with VK_KHR_push_descriptor\n");
        return 0;
    }

    queue_info.queueFamilyIndex = app->queue_family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    features13.dynamicRendering = VK_TRUE; /* Opal renders with vkCmdBeginRendering */
    features13.maintenance4 = VK_TRUE;     /* supported by every 1.3 device */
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

static uint32_t memory_type(const App* app, uint32_t type_bits, VkMemoryPropertyFlags flags)
{
    VkPhysicalDeviceMemoryProperties properties;
    uint32_t i;
    vkGetPhysicalDeviceMemoryProperties(app->physical_device, &properties);
    for (i = 0; i < properties.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) && (properties.memoryTypes[i].propertyFlags & flags) == flags)
            return i;
    return UINT32_MAX;
}

/* Step 2: a render target with its memory and a 2D view of mip 0. */
static int create_target(App* app, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect,
                         VkImage* image, VkDeviceMemory* memory, VkImageView* view)
{
    VkImageCreateInfo info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    VkMemoryRequirements requirements;
    VkMemoryAllocateInfo allocate = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    VkImageViewCreateInfo view_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};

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
    if (!vk_ok(vkCreateImage(app->device, &info, NULL, image), "vkCreateImage"))
        return 0;
    vkGetImageMemoryRequirements(app->device, *image, &requirements);
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = memory_type(app, requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!vk_ok(vkAllocateMemory(app->device, &allocate, NULL, memory), "vkAllocateMemory") ||
        !vk_ok(vkBindImageMemory(app->device, *image, *memory, 0), "vkBindImageMemory"))
        return 0;
    view_info.image = *image;
    view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = format;
    view_info.subresourceRange.aspectMask = aspect; /* depth formats: the depth aspect only */
    view_info.subresourceRange.levelCount = 1;
    view_info.subresourceRange.layerCount = 1;
    return vk_ok(vkCreateImageView(app->device, &view_info, NULL, view), "vkCreateImageView");
}

static int create_frame_resources(App* app)
{
    VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    VkCommandBufferAllocateInfo allocate_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkBufferCreateInfo buffer_info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    VkMemoryRequirements requirements;
    VkMemoryAllocateInfo allocate = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};

    pool_info.queueFamilyIndex = app->queue_family;
    allocate_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocate_info.commandBufferCount = 1;
    if (!vk_ok(vkCreateCommandPool(app->device, &pool_info, NULL, &app->pool), "vkCreateCommandPool"))
        return 0;
    allocate_info.commandPool = app->pool;
    if (!vk_ok(vkAllocateCommandBuffers(app->device, &allocate_info, &app->commands), "vkAllocateCommandBuffers") ||
        !vk_ok(vkCreateFence(app->device, &fence_info, NULL, &app->fence), "vkCreateFence"))
        return 0;
    if (!create_target(app, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                       VK_IMAGE_ASPECT_COLOR_BIT, &app->color_image, &app->color_memory, &app->color_view) ||
        !create_target(app, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                       VK_IMAGE_ASPECT_DEPTH_BIT, &app->depth_image, &app->depth_memory, &app->depth_view))
        return 0;

    /* A host-visible buffer the colour target is copied into for the PNG. */
    buffer_info.size = WIDTH * HEIGHT * 4;
    buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    if (!vk_ok(vkCreateBuffer(app->device, &buffer_info, NULL, &app->readback), "vkCreateBuffer"))
        return 0;
    vkGetBufferMemoryRequirements(app->device, app->readback, &requirements);
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = memory_type(app, requirements.memoryTypeBits,
                                           VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    return vk_ok(vkAllocateMemory(app->device, &allocate, NULL, &app->readback_memory), "vkAllocateMemory") &&
           vk_ok(vkBindBufferMemory(app->device, app->readback, app->readback_memory, 0), "vkBindBufferMemory");
}

/* Step 3: Opal on the engine's device. Opal loads Vulkan through get_instance_proc_addr, so it
 * uses exactly the loader (and layers) the engine uses. */
static int create_opal(App* app)
{
    opal_context_desc context_desc;
    opal_vulkan_backend_desc backend_desc;
    if (!opal_ok(opal_context_desc_defaults(&context_desc), "opal_context_desc_defaults") ||
        !opal_ok(opal_context_create(&context_desc, &app->context), "opal_context_create") ||
        !opal_ok(opal_vulkan_backend_desc_defaults(&backend_desc), "opal_vulkan_backend_desc_defaults"))
        return 0;
    backend_desc.instance = app->instance;
    backend_desc.physical_device = app->physical_device;
    backend_desc.device = app->device;
    backend_desc.queue_family_index = app->queue_family;
    backend_desc.queue = app->queue; /* used only by Opal's blocking calls (uploads, read-back) */
    backend_desc.get_instance_proc_addr = vkGetInstanceProcAddr;
    return opal_ok(opal_backend_create_vulkan(app->context, &backend_desc, &app->backend), "opal_backend_create_vulkan");
}

/* Right-handed look-at and a perspective projection for Vulkan's [0, 1] depth range, column-
 * major (element [column * 4 + row]) as opal_frame_desc expects. No Y flip: Opal keeps the
 * picture the same on GL and Vulkan, with texel row 0 at the bottom (NDC y = -1). */
static void look_at(const float eye[3], const float target[3], const float up[3], float m[16])
{
    float f[3], s[3], u[3], length;
    int i;
    for (i = 0; i < 3; ++i)
        f[i] = target[i] - eye[i];
    length = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (i = 0; i < 3; ++i)
        f[i] /= length;
    s[0] = f[1] * up[2] - f[2] * up[1];
    s[1] = f[2] * up[0] - f[0] * up[2];
    s[2] = f[0] * up[1] - f[1] * up[0];
    length = sqrtf(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (i = 0; i < 3; ++i)
        s[i] /= length;
    u[0] = s[1] * f[2] - s[2] * f[1];
    u[1] = s[2] * f[0] - s[0] * f[2];
    u[2] = s[0] * f[1] - s[1] * f[0];
    memset(m, 0, 16 * sizeof(float));
    for (i = 0; i < 3; ++i) {
        m[i * 4 + 0] = s[i];
        m[i * 4 + 1] = u[i];
        m[i * 4 + 2] = -f[i];
    }
    m[12] = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    m[13] = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    m[14] = f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2];
    m[15] = 1.0f;
}

static void perspective_zero_to_one(float fov_y, float aspect, float near_plane, float far_plane, float m[16])
{
    const float focal = 1.0f / tanf(fov_y * 0.5f);
    memset(m, 0, 16 * sizeof(float));
    m[0] = focal / aspect;
    m[5] = focal;
    m[10] = far_plane / (near_plane - far_plane);
    m[11] = -1.0f;
    m[14] = near_plane * far_plane / (near_plane - far_plane);
}

/* Step 4: one frame. */
static int render_frame(App* app)
{
    const float eye[3] = {2.6f, 2.0f, 3.4f}, target[3] = {0.0f, 0.3f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    opal_vulkan_frame_targets targets;
    opal_frame_desc frame;
    opal_test_scene_desc scene;
    VkBufferImageCopy region;
    VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};

    if (!vk_ok(vkBeginCommandBuffer(app->commands, &begin), "vkBeginCommandBuffer"))
        return 0;

    /* The targets as Opal sees them this frame. Fresh images are UNDEFINED (the scene clears
     * them); afterwards the engine wants to copy the colour target, so Opal leaves it in
     * TRANSFER_SRC_OPTIMAL, and the depth target ready for more depth-tested drawing. */
    memset(&targets, 0, sizeof(targets));
    targets.header.type = OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS;
    targets.header.size = sizeof(targets);
    targets.command_buffer = app->commands; /* recording, outside any render pass */
    targets.color.image = app->color_image;
    targets.color.view = app->color_view;
    targets.color.format = VK_FORMAT_R8G8B8A8_UNORM;
    targets.color.layout_before = VK_IMAGE_LAYOUT_UNDEFINED;
    targets.color.layout_after = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    targets.color.width = WIDTH;
    targets.color.height = HEIGHT;
    targets.depth = targets.color;
    targets.depth.image = app->depth_image;
    targets.depth.view = app->depth_view;
    targets.depth.format = VK_FORMAT_D32_SFLOAT;
    targets.depth.layout_after = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;

    if (!opal_ok(opal_frame_desc_defaults(&frame), "opal_frame_desc_defaults"))
        return 0;
    frame.header.next = &targets;
    look_at(eye, target, up, frame.view);
    perspective_zero_to_one(0.8f, (float)WIDTH / (float)HEIGHT, 0.1f, 50.0f, frame.projection);
    frame.near_plane = 0.1f;
    frame.far_plane = 50.0f;
    frame.clip_depth = OPAL_CLIP_DEPTH_ZERO_TO_ONE;

    if (!opal_ok(opal_test_scene_desc_defaults(&scene), "opal_test_scene_desc_defaults"))
        return 0;
    scene.scene = OPAL_TEST_SCENE_LIT_MESH;
    scene.clear = 1;
    scene.clear_color[0] = 0.1f;
    scene.clear_color[1] = 0.12f;
    scene.clear_color[2] = 0.16f;
    scene.clear_color[3] = 1.0f;
    if (!opal_ok(opal_test_scene_render(app->backend, &frame, &scene), "opal_test_scene_render"))
        return 0;

    /* The engine's own work after Opal's, in the same command buffer: copy the colour target
     * (already in TRANSFER_SRC_OPTIMAL, with Opal's barrier to all later commands). */
    memset(&region, 0, sizeof(region));
    region.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
    region.imageSubresource.layerCount = 1;
    region.imageExtent.width = WIDTH;
    region.imageExtent.height = HEIGHT;
    region.imageExtent.depth = 1;
    vkCmdCopyImageToBuffer(app->commands, app->color_image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, app->readback, 1,
                           &region);
    {
        /* Make the copy visible to the CPU once the fence signals. */
        VkMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(app->commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0,
                             NULL, 0, NULL);
    }
    if (!vk_ok(vkEndCommandBuffer(app->commands), "vkEndCommandBuffer"))
        return 0;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &app->commands;
    return vk_ok(vkQueueSubmit(app->queue, 1, &submit, app->fence), "vkQueueSubmit") &&
           vk_ok(vkWaitForFences(app->device, 1, &app->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

static int write_png(App* app, const char* path)
{
    void* mapped = NULL;
    const unsigned char* pixels;
    const unsigned char* centre;
    int written;
    if (!vk_ok(vkMapMemory(app->device, app->readback_memory, 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory"))
        return 0;
    pixels = (const unsigned char*)mapped;
    /* The sphere fills the middle of the picture: a background-coloured centre means nothing
     * was drawn (26/255 is the clear colour's red). */
    centre = pixels + ((HEIGHT / 2) * WIDTH + WIDTH / 2) * 4;
    if (centre[0] == 26 && centre[1] == 31 && centre[2] == 41) {
        fprintf(stderr, "host_vulkan_headless: the centre pixel is the clear colour; the scene did not render\n");
        vkUnmapMemory(app->device, app->readback_memory);
        return 0;
    }
    /* Row 0 is the bottom of the picture (NDC y = -1); PNG stores the top row first. */
    stbi_flip_vertically_on_write(1);
    written = stbi_write_png(path, WIDTH, HEIGHT, 4, pixels, WIDTH * 4);
    vkUnmapMemory(app->device, app->readback_memory);
    if (!written) {
        fprintf(stderr, "host_vulkan_headless: writing %s failed\n", path);
        return 0;
    }
    printf("wrote %s (%dx%d)\n", path, WIDTH, HEIGHT);
    return 1;
}

/* Step 5: Opal first (after the GPU finished its commands), then the engine's objects. */
static int cleanup(App* app)
{
    int ok = 1;
    if (app->device)
        vkDeviceWaitIdle(app->device);
    if (app->backend && !opal_ok(opal_backend_destroy(app->backend), "opal_backend_destroy"))
        ok = 0;
    if (app->context && !opal_ok(opal_context_destroy(app->context), "opal_context_destroy"))
        ok = 0;
    if (app->device) {
        vkDestroyBuffer(app->device, app->readback, NULL);
        vkFreeMemory(app->device, app->readback_memory, NULL);
        vkDestroyImageView(app->device, app->color_view, NULL);
        vkDestroyImageView(app->device, app->depth_view, NULL);
        vkDestroyImage(app->device, app->color_image, NULL);
        vkDestroyImage(app->device, app->depth_image, NULL);
        vkFreeMemory(app->device, app->color_memory, NULL);
        vkFreeMemory(app->device, app->depth_memory, NULL);
        vkDestroyFence(app->device, app->fence, NULL);
        vkDestroyCommandPool(app->device, app->pool, NULL);
        vkDestroyDevice(app->device, NULL);
    }
    if (app->instance)
        vkDestroyInstance(app->instance, NULL);
    return ok;
}

int main(int argc, char** argv)
{
    const char* path = argc > 1 ? argv[1] : "host_vulkan_headless.png";
    App app;
    int ok;
    memset(&app, 0, sizeof(app));
    ok = create_device(&app) && create_frame_resources(&app) && create_opal(&app) && render_frame(&app) &&
         write_png(&app, path);
    if (!cleanup(&app))
        ok = 0;
    return ok ? 0 : 1;
}
