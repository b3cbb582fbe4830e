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

    // A backend of its own on the host's device with `frames_in_flight`, and 4x4 host targets;
    // nullptr (with the failure reported) when either cannot be made.
    backends::vulkan::VulkanDevice* paced_device(uint32_t frames_in_flight, Owned<rhi::Device>* owned) {
        opal_vulkan_backend_desc desc = vulkan_desc();
        desc.frames_in_flight = frames_in_flight;
        const bool created = backends::create_vulkan_device(context(), desc, owned) == OPAL_OK;
        EXPECT_TRUE(created) << core::last_error_message();
        const bool targets = host().create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F);
        EXPECT_TRUE(targets) << host().error();
        return created && targets ? static_cast<backends::vulkan::VulkanDevice*>(owned->get()) : nullptr;
    }

    // Records one empty host frame with index `index` on `device` (the host waits for it:
    // lavapipe's speed must not decide anything, only the indices).
    core::Result frame_at(rhi::Device& device, uint64_t index) {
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
    }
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
    Owned<rhi::Device> owned;
    backends::vulkan::VulkanDevice* paced = paced_device(3, &owned);
    ASSERT_NE(paced, nullptr);
    auto& device = *paced;

    // Before any host frame nothing can reference an object: it goes at once.
    rhi::TextureDesc texture_desc;
    texture_desc.usage = rhi::kTextureSampled | rhi::kTextureColorTarget;
    Owned<rhi::Texture> texture;
    ASSERT_EQ(device.create_texture(texture_desc, nullptr, &texture), OPAL_OK);
    texture.reset();
    EXPECT_EQ(device.pending_releases(), 0u);

    ASSERT_EQ(frame_at(device, 10), OPAL_OK);
    ASSERT_EQ(device.create_texture(texture_desc, nullptr, &texture), OPAL_OK);
    Owned<rhi::Buffer> buffer;
    ASSERT_EQ(device.create_buffer({256, rhi::kBufferUniform, nullptr}, nullptr, &buffer), OPAL_OK);
    texture.reset();  // image, memory and two views
    buffer.reset();   // buffer and memory
    const size_t released = device.pending_releases();
    EXPECT_EQ(released, 6u);
    ASSERT_EQ(frame_at(device, 11), OPAL_OK);
    ASSERT_EQ(frame_at(device, 12), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), released) << "frame 10 may still execute while frame 12 is recorded";
    ASSERT_EQ(frame_at(device, 13), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), 0u) << "frame 13 is recorded only after frame 10 completed";

    // Pacing errors, each naming the frame index.
    EXPECT_EQ(frame_at(device, 0), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_FRAME_INDEX));
    EXPECT_EQ(frame_at(device, 12), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_FRAME_INDEX));
    EXPECT_EQ(frame_at(device, 13), OPAL_OK) << "the same index again: another call into the same frame";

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

// Small buffers and textures share memory blocks (vulkan_memory.h): each keeps its own bytes,
// memory_usage counts the resources as before, a resource above a quarter block gets its own
// allocation, and sub-ranges return to their blocks only through the release queue.
TEST_F(VulkanRhiTest, SubAllocatesSmallResourcesAndReturnsRangesThroughTheReleaseQueue) {
    Owned<rhi::Device> owned;
    backends::vulkan::VulkanDevice* paced = paced_device(2, &owned);
    ASSERT_NE(paced, nullptr);
    auto& device = *paced;
    const rhi::MemoryUsage before = device.memory_usage();

    constexpr uint32_t kBuffers = 32, kTextures = 16;
    auto pattern = [](uint32_t buffer, uint32_t word) { return buffer * 0x01000193u ^ word; };
    auto make_buffers = [&](std::vector<Owned<rhi::Buffer>>* out) {
        out->resize(kBuffers);
        for (uint32_t i = 0; i < kBuffers; ++i) {
            std::vector<uint32_t> words(1024 + 64 * i);
            for (uint32_t w = 0; w < words.size(); ++w) words[w] = pattern(i, w);
            const rhi::BufferDesc buffer_desc = {words.size() * 4, rhi::kBufferStorage | rhi::kBufferUniform, nullptr};
            ASSERT_EQ(device.create_buffer(buffer_desc, words.data(), &(*out)[i]), OPAL_OK) << core::last_error_message();
        }
    };
    std::vector<Owned<rhi::Buffer>> buffers;
    make_buffers(&buffers);
    if (HasFatalFailure()) return;
    std::vector<Owned<rhi::Texture>> textures(kTextures);
    rhi::TextureDesc texture_desc;
    texture_desc.width = texture_desc.height = 16;
    for (uint32_t i = 0; i < kTextures; ++i) {
        std::vector<uint32_t> texels(256, 0x01010101u * i);
        rhi::TextureData data{texels.data(), texels.size() * 4};
        ASSERT_EQ(device.create_texture(texture_desc, &data, &textures[i]), OPAL_OK) << core::last_error_message();
    }
    // A block for buffers and one for images, and at most one more for the staging buffers'
    // memory type, instead of one allocation per resource.
    const size_t blocks = device.memory_blocks();
    EXPECT_GE(blocks, 2u);
    EXPECT_LE(blocks, 3u);
    uint64_t buffer_bytes = 0;
    for (const auto& buffer : buffers) buffer_bytes += buffer->desc().size;
    EXPECT_EQ(device.memory_usage().buffer_bytes, before.buffer_bytes + buffer_bytes);
    EXPECT_EQ(device.memory_usage().buffer_count, before.buffer_count + kBuffers);
    EXPECT_EQ(device.memory_usage().texture_bytes, before.texture_bytes + kTextures * 16 * 16 * 4);
    // Every resource kept its own bytes (no two ranges overlap).
    for (uint32_t i = 0; i < kBuffers; ++i) {
        std::vector<uint32_t> words(buffers[i]->desc().size / 4);
        ASSERT_EQ(device.read_buffer(*buffers[i], 0, words.data(), words.size() * 4), OPAL_OK);
        for (uint32_t w = 0; w < words.size(); ++w) ASSERT_EQ(words[w], pattern(i, w)) << "buffer " << i;
    }
    for (uint32_t i = 0; i < kTextures; ++i) {
        std::vector<uint32_t> texels(256);
        ASSERT_EQ(device.read_texture(*textures[i], 0, 0, texels.data(), texels.size() * 4), OPAL_OK);
        ASSERT_EQ(texels[255], 0x01010101u * i) << "texture " << i;
    }
    // Above a quarter block: an allocation of its own, no new block.
    Owned<rhi::Buffer> large;
    ASSERT_EQ(device.create_buffer({8u << 20, rhi::kBufferStorage, nullptr}, nullptr, &large), OPAL_OK);
    EXPECT_EQ(device.memory_blocks(), blocks);

    ASSERT_EQ(frame_at(device, 1), OPAL_OK);
    buffers.clear();  // each: the buffer and its range
    large.reset();
    EXPECT_EQ(device.pending_releases(), 2u * kBuffers + 2u) << "frame 1 may still use them";
    EXPECT_EQ(device.memory_usage().buffer_bytes, before.buffer_bytes);  // live objects only
    ASSERT_EQ(frame_at(device, 2), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), 2u * kBuffers + 2u);
    ASSERT_EQ(frame_at(device, 3), OPAL_OK);
    EXPECT_EQ(device.pending_releases(), 0u);
    // The ranges are back in their blocks: the same buffers fit again without a new block.
    make_buffers(&buffers);
    if (HasFatalFailure()) return;
    EXPECT_EQ(device.memory_blocks(), blocks);
    for (uint32_t i = 0; i < kBuffers; i += 7) {
        std::vector<uint32_t> words(buffers[i]->desc().size / 4);
        ASSERT_EQ(device.read_buffer(*buffers[i], 0, words.data(), words.size() * 4), OPAL_OK);
        for (uint32_t w = 0; w < words.size(); ++w) ASSERT_EQ(words[w], pattern(i, w)) << "buffer " << i;
    }
}

// A host texture described beyond the device's image limits, or without its view's format, is
// refused before any Vulkan call (the handles below are never used).
TEST_F(VulkanRhiTest, HostTexturesBeyondTheLimitsOrWithoutAFormatAreRefused) {
    rhi::HostTextureDesc good;
    good.type = rhi::TextureType::Texture3D;
    good.handle = 0x1000;
    good.view = 0x2000;
    good.vk_format = VK_FORMAT_R8G8B8A8_UNORM;
    good.vk_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    good.width = good.height = good.depth = 4;
    rhi::HostTextureDesc desc = good;
    desc.width = 1u << 20;
    Owned<rhi::Texture> texture;
    EXPECT_EQ(device().import_texture(desc, &texture), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_HOST_TEXTURE_EXTENT)) << core::last_error_message();
    desc = good;
    desc.vk_format = VK_FORMAT_UNDEFINED;
    EXPECT_EQ(device().import_texture(desc, &texture), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_HOST_TEXTURE_FORMAT_UNDEFINED)) << core::last_error_message();
    EXPECT_EQ(texture, nullptr);
}

}  // namespace
}  // namespace opal::test
