// The Vulkan backend records into the host's command buffer and never submits or waits in
// frame calls: every queue submission and wait Opal makes goes through the loader it was given,
// so a loader that counts them proves it. Only the documented blocking call (the first
// opal_test_scene_render, which uploads the scene meshes) may submit; on drivers whose memory
// is all host-visible (lavapipe) even that one maps instead. The same loader counts
// vkCmdBeginRendering to prove Opal's calls really pass through it.
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <string>

namespace {

std::atomic<int> g_submits{0};
std::atomic<int> g_waits{0};
std::atomic<int> g_render_passes{0};
PFN_vkCmdBeginRendering g_cmd_begin_rendering = nullptr;
PFN_vkGetInstanceProcAddr g_instance_proc_addr = nullptr;
PFN_vkGetDeviceProcAddr g_device_proc_addr = nullptr;
PFN_vkQueueSubmit g_queue_submit = nullptr;
PFN_vkQueueSubmit2 g_queue_submit2 = nullptr;
PFN_vkQueueWaitIdle g_queue_wait_idle = nullptr;
PFN_vkDeviceWaitIdle g_device_wait_idle = nullptr;
PFN_vkWaitForFences g_wait_for_fences = nullptr;

VKAPI_ATTR VkResult VKAPI_CALL counting_queue_submit(VkQueue queue, uint32_t count, const VkSubmitInfo* submits,
                                                     VkFence fence) {
    ++g_submits;
    return g_queue_submit(queue, count, submits, fence);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_queue_submit2(VkQueue queue, uint32_t count, const VkSubmitInfo2* submits,
                                                      VkFence fence) {
    ++g_submits;
    return g_queue_submit2(queue, count, submits, fence);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_queue_wait_idle(VkQueue queue) {
    ++g_waits;
    return g_queue_wait_idle(queue);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_device_wait_idle(VkDevice device) {
    ++g_waits;
    return g_device_wait_idle(device);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_wait_for_fences(VkDevice device, uint32_t count, const VkFence* fences,
                                                        VkBool32 all, uint64_t timeout) {
    ++g_waits;
    return g_wait_for_fences(device, count, fences, all, timeout);
}

VKAPI_ATTR void VKAPI_CALL counting_cmd_begin_rendering(VkCommandBuffer commands, const VkRenderingInfo* info) {
    ++g_render_passes;
    g_cmd_begin_rendering(commands, info);
}

// Swaps in the counting entry point for `name`, remembering the real one; nullptr otherwise.
PFN_vkVoidFunction counted(const char* name, PFN_vkVoidFunction real) {
    struct Entry {
        const char* name;
        PFN_vkVoidFunction wrapper;
        void (*keep)(PFN_vkVoidFunction);
    };
    static const Entry entries[] = {
        {"vkQueueSubmit", reinterpret_cast<PFN_vkVoidFunction>(counting_queue_submit),
         [](PFN_vkVoidFunction f) { g_queue_submit = reinterpret_cast<PFN_vkQueueSubmit>(f); }},
        {"vkQueueSubmit2", reinterpret_cast<PFN_vkVoidFunction>(counting_queue_submit2),
         [](PFN_vkVoidFunction f) { g_queue_submit2 = reinterpret_cast<PFN_vkQueueSubmit2>(f); }},
        {"vkQueueSubmit2KHR", reinterpret_cast<PFN_vkVoidFunction>(counting_queue_submit2),
         [](PFN_vkVoidFunction f) { g_queue_submit2 = reinterpret_cast<PFN_vkQueueSubmit2>(f); }},
        {"vkQueueWaitIdle", reinterpret_cast<PFN_vkVoidFunction>(counting_queue_wait_idle),
         [](PFN_vkVoidFunction f) { g_queue_wait_idle = reinterpret_cast<PFN_vkQueueWaitIdle>(f); }},
        {"vkDeviceWaitIdle", reinterpret_cast<PFN_vkVoidFunction>(counting_device_wait_idle),
         [](PFN_vkVoidFunction f) { g_device_wait_idle = reinterpret_cast<PFN_vkDeviceWaitIdle>(f); }},
        {"vkWaitForFences", reinterpret_cast<PFN_vkVoidFunction>(counting_wait_for_fences),
         [](PFN_vkVoidFunction f) { g_wait_for_fences = reinterpret_cast<PFN_vkWaitForFences>(f); }},
        {"vkCmdBeginRendering", reinterpret_cast<PFN_vkVoidFunction>(counting_cmd_begin_rendering),
         [](PFN_vkVoidFunction f) { g_cmd_begin_rendering = reinterpret_cast<PFN_vkCmdBeginRendering>(f); }},
    };
    for (const Entry& entry : entries)
        if (std::strcmp(name, entry.name) == 0) {
            if (!real) return nullptr;
            entry.keep(real);
            return entry.wrapper;
        }
    return real;
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_device_proc_addr(VkDevice device, const char* name) {
    return counted(name, g_device_proc_addr(device, name));
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_instance_proc_addr(VkInstance instance, const char* name) {
    if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) {
        g_device_proc_addr = reinterpret_cast<PFN_vkGetDeviceProcAddr>(g_instance_proc_addr(instance, name));
        return reinterpret_cast<PFN_vkVoidFunction>(counting_device_proc_addr);
    }
    return counted(name, g_instance_proc_addr(instance, name));
}

TEST(VulkanRecordingOnly, FrameCallsNeverSubmitOrWait) {
    std::string error;
    std::unique_ptr<opal::hosts::Host> host = opal::hosts::create_vulkan_host(&error);
    ASSERT_TRUE(host) << error;
    opal_vulkan_backend_desc desc;
    ASSERT_TRUE(opal::hosts::vulkan_host_backend_desc(*host, &desc));
    g_instance_proc_addr = desc.get_instance_proc_addr;
    desc.get_instance_proc_addr = counting_instance_proc_addr;

    opal_context_desc context_desc;
    opal_context_desc_defaults(&context_desc);
    opal_context context = nullptr;
    ASSERT_EQ(opal_context_create(&context_desc, &context), OPAL_OK);
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_vulkan(context, &desc, &backend), OPAL_OK) << opal_get_last_error_message();
    ASSERT_TRUE(host->create_targets(64, 48, opal::hosts::ColorFormat::RGBA8, opal::hosts::DepthFormat::Depth32F));

    for (int frame_index = 0; frame_index < 4; ++frame_index) {
        const void* targets = host->begin_frame();
        ASSERT_NE(targets, nullptr) << host->error();
        opal_frame_desc frame;
        opal_frame_desc_defaults(&frame);
        frame.header.next = targets;
        g_submits = 0;
        g_waits = 0;
        g_render_passes = 0;
        for (uint32_t scene_kind : {uint32_t(OPAL_TEST_SCENE_LIT_MESH), uint32_t(OPAL_TEST_SCENE_HOST_DEPTH_TEST)}) {
            opal_test_scene_desc scene;
            opal_test_scene_desc_defaults(&scene);
            scene.scene = scene_kind;
            scene.clear = scene_kind == OPAL_TEST_SCENE_LIT_MESH;
            scene.quad_distance = 0.5f + float(frame_index);  // a new distance each frame
            ASSERT_EQ(opal_test_scene_render(backend, &frame, &scene), OPAL_OK) << opal_get_last_error_message();
            // The next call starts from the layout this one left the images in.
            auto* vulkan_targets = static_cast<opal_vulkan_frame_targets*>(const_cast<void*>(targets));
            vulkan_targets->color.layout_before = vulkan_targets->color.layout_after;
            vulkan_targets->depth.layout_before = vulkan_targets->depth.layout_after;
        }
        EXPECT_EQ(g_render_passes.load(), 2) << "frame " << frame_index << ": Opal bypassed the given loader";
        if (frame_index > 0) {  // frame 0 holds the documented blocking upload
            EXPECT_EQ(g_submits.load(), 0) << "frame " << frame_index;
            EXPECT_EQ(g_waits.load(), 0) << "frame " << frame_index;
        }
        ASSERT_TRUE(host->end_frame()) << host->error();
    }
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
    EXPECT_EQ(host->debug_message_count(), 0u) << host->debug_messages();
}

}  // namespace
