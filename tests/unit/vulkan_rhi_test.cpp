// RHI tests of what only the Vulkan backend does, on the headless Vulkan host (lavapipe where no
// GPU exists) with VK_LAYER_KHRONOS_validation: null handles, hidden functions and old devices,
// the host's allocation callbacks, the fields of opal_vulkan_frame_targets and abandoned frames.
// The tests every backend shares are in rhi_test.cpp, instantiated here as Vulkan/RhiTest. Every
// test asserts exact known answers and that the validation layer said nothing.
#include "rhi_test_fixture.h"

#include "backends/vulkan/vulkan_device.h"
#include "backends/vulkan/vulkan_functions.h"

#include <cstdlib>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

namespace opal::test {
namespace {

INSTANTIATE_TEST_SUITE_P(Vulkan, RhiTest, ::testing::Values(rhi::BackendKind::Vulkan));

class VulkanRhiTest : public RhiFixture {
protected:
    VulkanRhiTest() : RhiFixture(rhi::BackendKind::Vulkan) {}
};

TEST_F(VulkanRhiTest, RejectsNullHandlesMissingFunctionsAndOldDevices) {
    Owned<rhi::Device> other;
    opal_vulkan_backend_desc broken = vulkan_desc();
    broken.queue = VK_NULL_HANDLE;
    EXPECT_EQ(backends::create_vulkan_device(context(), broken, &other), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_NULL_ARGUMENT));
    EXPECT_NE(std::string(core::last_error_message()).find("desc->queue"), std::string::npos);

    // A loader that hides one device function, as a device without VK_KHR_push_descriptor does.
    static PFN_vkGetInstanceProcAddr real_instance = vulkan_desc().get_instance_proc_addr;
    static PFN_vkGetDeviceProcAddr real_device = nullptr;
    real_device = reinterpret_cast<PFN_vkGetDeviceProcAddr>(real_instance(vulkan_desc().instance, "vkGetDeviceProcAddr"));
    broken = vulkan_desc();
    broken.get_instance_proc_addr = [](VkInstance instance, const char* name) -> PFN_vkVoidFunction {
        if (std::strcmp(name, "vkGetDeviceProcAddr") == 0)
            return reinterpret_cast<PFN_vkVoidFunction>(+[](VkDevice device, const char* function) -> PFN_vkVoidFunction {
                return std::strcmp(function, "vkCmdPushDescriptorSetKHR") == 0 ? nullptr : real_device(device, function);
            });
        return real_instance(instance, name);
    };
    EXPECT_EQ(backends::create_vulkan_device(context(), broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_MISSING_FUNCTION));
    EXPECT_NE(std::string(core::last_error_message()).find("vkCmdPushDescriptorSetKHR"), std::string::npos);
    EXPECT_EQ(other, nullptr);

    // A device that reports Vulkan 1.2.
    static PFN_vkGetPhysicalDeviceProperties real_properties = nullptr;
    real_properties = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(
        real_instance(vulkan_desc().instance, "vkGetPhysicalDeviceProperties"));
    broken.get_instance_proc_addr = [](VkInstance instance, const char* name) -> PFN_vkVoidFunction {
        if (std::strcmp(name, "vkGetPhysicalDeviceProperties") == 0)
            return reinterpret_cast<PFN_vkVoidFunction>(+[](VkPhysicalDevice device, VkPhysicalDeviceProperties* out) {
                real_properties(device, out);
                out->apiVersion = VK_API_VERSION_1_2;
            });
        return real_instance(instance, name);
    };
    EXPECT_EQ(backends::create_vulkan_device(context(), broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FEATURE));
    EXPECT_NE(std::string(core::last_error_message()).find("1.2.0"), std::string::npos) << core::last_error_message();
}

// Counts the host allocator's calls; Opal must route every Vulkan object through it.
struct CountingAllocator {
    std::unordered_map<void*, size_t> sizes;  // live blocks, for reallocation
    int total = 0;
    static void* VKAPI_PTR allocate(void* user, size_t size, size_t alignment, VkSystemAllocationScope) {
        auto* self = static_cast<CountingAllocator*>(user);
        void* memory = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
        if (memory) {
            self->sizes[memory] = size;
            ++self->total;
        }
        return memory;
    }
    static void* VKAPI_PTR reallocate(void* user, void* original, size_t size, size_t alignment,
                                      VkSystemAllocationScope scope) {
        auto* self = static_cast<CountingAllocator*>(user);
        if (!original) return allocate(user, size, alignment, scope);
        if (size == 0) {
            release(user, original);
            return nullptr;
        }
        void* moved = allocate(user, size, alignment, scope);
        if (!moved) return nullptr;
        const size_t old_size = self->sizes[original];
        std::memcpy(moved, original, old_size < size ? old_size : size);
        release(user, original);
        return moved;
    }
    static void VKAPI_PTR release(void* user, void* memory) {
        if (!memory) return;
        static_cast<CountingAllocator*>(user)->sizes.erase(memory);
        std::free(memory);
    }
};

TEST_F(VulkanRhiTest, UsesTheHostsAllocationCallbacks) {
    CountingAllocator counter;
    const VkAllocationCallbacks callbacks = {&counter, &CountingAllocator::allocate, &CountingAllocator::reallocate,
                                             &CountingAllocator::release, nullptr, nullptr};
    opal_vulkan_backend_desc desc = vulkan_desc();
    desc.allocation_callbacks = &callbacks;
    {
        Owned<rhi::Device> device;
        ASSERT_EQ(backends::create_vulkan_device(context(), desc, &device), OPAL_OK) << core::last_error_message();
        const int after_device = counter.total;
        EXPECT_GT(after_device, 0);  // the command pool and fence
        Owned<rhi::Buffer> buffer;
        ASSERT_EQ(device->create_buffer({64, rhi::kBufferUniform, nullptr}, nullptr, &buffer), OPAL_OK);
        EXPECT_GT(counter.total, after_device);
        rhi::TextureDesc texture_desc;
        Owned<rhi::Texture> texture;
        const uint32_t texel = 0x11223344u;
        rhi::TextureData data{&texel, 4};
        ASSERT_EQ(device->create_texture(texture_desc, &data, &texture), OPAL_OK);
    }
    EXPECT_TRUE(counter.sizes.empty()) << counter.sizes.size()
                                       << " blocks from the host's allocator were not freed with it";
}

TEST_F(VulkanRhiTest, BeginFrameValidatesTheVulkanTargetsAndAbandonedFramesStayValid) {
    ASSERT_TRUE(host().create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F));
    const auto* host_targets = static_cast<const opal_vulkan_frame_targets*>(host().begin_frame());
    ASSERT_NE(host_targets, nullptr);
    // The chain itself is checked in RhiTest.BeginFrameChecksTheChainAndReportsRecordingErrorsAtEndFrame.
    opal_vulkan_frame_targets t = *host_targets;
    t.command_buffer = VK_NULL_HANDLE;
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no command buffer");
    t = *host_targets;
    t.depth.view = VK_NULL_HANDLE;
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no depth view");
    t = *host_targets;
    t.color.width = 0;
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "zero width");
    t = *host_targets;
    t.depth.height = 5;
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH, "mismatched sizes");
    t = *host_targets;
    t.color.format = VK_FORMAT_R5G6B5_UNORM_PACK16;
    expect_begin_frame_fails(&t, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "colour format");
    t = *host_targets;
    t.depth.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    expect_begin_frame_fails(&t, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "depth format");
    t = *host_targets;
    t.color.layout_after = VK_IMAGE_LAYOUT_UNDEFINED;
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "layout_after UNDEFINED");
    t = *host_targets;
    t.depth.layout_before = VkImageLayout(12345);
    expect_begin_frame_fails(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "unknown layout");

    // A frame in which a recording error happens leaves the host's command buffer valid (pass
    // closed) with the images back in layout_before, as after any failing call; so does a frame
    // the caller abandons (the C ABI abandons frames whose later checks failed).
    fail_a_frame(host_targets, false);  // the pass left open
    if (HasFatalFailure()) return;
    const opal_frame_desc valid = {{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_frame_desc), host_targets}};
    rhi::Frame frame;
    ASSERT_EQ(device().begin_frame(valid, &frame), OPAL_OK);
    device().abandon_frame();
    EXPECT_EQ(device().end_frame(), OPAL_OK);
    // The host's next frame (same command buffer) starts from layout_before again and succeeds:
    // a wrong layout anywhere would be a validation error.
    ASSERT_EQ(device().begin_frame(valid, &frame), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {0.25f, 0.5f, 0.75f, 1}};  // this frame's wrapper
    frame.commands->begin_render_pass(pass);
    frame.commands->end_render_pass();
    EXPECT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(host().end_frame()) << host().error();
    std::vector<float> rgba;
    ASSERT_TRUE(host().read_color(&rgba));
    EXPECT_EQ(rgba[0], 64.0f / 255.0f);  // 0.25 -> 64
    EXPECT_EQ(rgba[2], 191.0f / 255.0f);
}

// FRAMES IN FLIGHT (opal_vulkan.h): with frames_in_flight = 3 an object released while frame F
// is the newest waits until frame F + 3 begins; frame indices are checked against the pacing.
TEST_F(VulkanRhiTest, ReleasesObjectsOnlyAfterTheirFramesCompleted) {
    opal_vulkan_backend_desc desc = vulkan_desc();
    desc.frames_in_flight = 3;
    Owned<rhi::Device> owned;
    ASSERT_EQ(backends::create_vulkan_device(context(), desc, &owned), OPAL_OK) << core::last_error_message();
    auto& device = static_cast<backends::vulkan::VulkanDevice&>(*owned);
    ASSERT_TRUE(host().create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F));

    // Before any host frame nothing can reference an object: it goes at once.
    rhi::TextureDesc texture_desc;
    texture_desc.usage = rhi::kTextureSampled | rhi::kTextureColorTarget;
    Owned<rhi::Texture> texture;
    ASSERT_EQ(device.create_texture(texture_desc, nullptr, &texture), OPAL_OK);
    texture.reset();
    EXPECT_EQ(device.pending_releases(), 0u);

    // Records one host frame with index `index` (the host waits for it: lavapipe's speed must
    // not decide anything here, only the indices).
    auto frame_at = [&](uint64_t index) {
        auto targets = *static_cast<const opal_vulkan_frame_targets*>(host().begin_frame());
        targets.frame_index = index;
        const opal_frame_desc frame = {{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_frame_desc), &targets}};
        rhi::Frame recorded;
        const core::Result result = device.begin_frame(frame, &recorded);
        if (result == OPAL_OK) {
            EXPECT_EQ(device.end_frame(), OPAL_OK);
        }
        EXPECT_TRUE(host().end_frame()) << host().error();
        return result;
    };
    ASSERT_EQ(frame_at(10), OPAL_OK);
    ASSERT_EQ(device.create_texture(texture_desc, nullptr, &texture), OPAL_OK);
    Owned<rhi::Buffer> buffer;
    ASSERT_EQ(device.create_buffer({256, rhi::kBufferUniform, nullptr}, nullptr, &buffer), OPAL_OK);
    texture.reset();  // image, memory and two views
    buffer.reset();   // buffer and memory
    const size_t released = device.pending_releases();
    EXPECT_EQ(released, 6u);
    ASSERT_EQ(frame_at(11), OPAL_OK);
    ASSERT_EQ(frame_at(12), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), released) << "frame 10 may still execute while frame 12 is recorded";
    ASSERT_EQ(frame_at(13), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), 0u) << "frame 13 is recorded only after frame 10 completed";

    // Pacing errors, each naming the frame index.
    EXPECT_EQ(frame_at(0), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_FRAME_INDEX));
    EXPECT_EQ(frame_at(12), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_FRAME_INDEX));
    EXPECT_EQ(frame_at(13), OPAL_OK) << "the same index again: another call into the same frame";

    // Without pacing, a frame index is refused, and released objects wait for the device's end.
    Owned<rhi::Device> unpaced_owned;
    opal_vulkan_backend_desc unpaced_desc = vulkan_desc();
    unpaced_desc.frames_in_flight = 0;
    ASSERT_EQ(backends::create_vulkan_device(context(), unpaced_desc, &unpaced_owned), OPAL_OK);
    auto& unpaced = static_cast<backends::vulkan::VulkanDevice&>(*unpaced_owned);
    auto targets = *static_cast<const opal_vulkan_frame_targets*>(host().begin_frame());
    targets.frame_index = 5;
    opal_frame_desc frame = {{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_frame_desc), &targets}};
    rhi::Frame recorded;
    EXPECT_EQ(unpaced.begin_frame(frame, &recorded), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_FRAME_INDEX));
    targets.frame_index = 0;
    ASSERT_EQ(unpaced.begin_frame(frame, &recorded), OPAL_OK);
    EXPECT_EQ(unpaced.end_frame(), OPAL_OK);
    ASSERT_TRUE(host().end_frame()) << host().error();
    ASSERT_EQ(unpaced.create_buffer({256, rhi::kBufferUniform, nullptr}, nullptr, &buffer), OPAL_OK);
    buffer.reset();
    EXPECT_EQ(unpaced.pending_releases(), 2u);
}

}  // namespace
}  // namespace opal::test
