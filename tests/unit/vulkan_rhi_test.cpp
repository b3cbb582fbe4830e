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

// The image barriers the backend records, seen through a vkCmdPipelineBarrier of the test's that
// then calls the real one; and a device whose format properties lack some features.
struct BarrierSpy {
    static inline PFN_vkGetInstanceProcAddr real_instance = nullptr;
    static inline PFN_vkGetDeviceProcAddr real_device = nullptr;
    static inline PFN_vkCmdPipelineBarrier real_barrier = nullptr;
    static inline PFN_vkGetPhysicalDeviceFormatProperties real_format_properties = nullptr;
    static inline std::vector<VkImageMemoryBarrier> images;
    static inline VkFormat hidden_format = VK_FORMAT_UNDEFINED;  // reported without BLIT_DST
    static inline VkFormatFeatureFlags hidden_features = 0;

    static void VKAPI_PTR barrier(VkCommandBuffer commands, VkPipelineStageFlags src, VkPipelineStageFlags dst,
                                  VkDependencyFlags flags, uint32_t memory_count, const VkMemoryBarrier* memory,
                                  uint32_t buffer_count, const VkBufferMemoryBarrier* buffers, uint32_t image_count,
                                  const VkImageMemoryBarrier* image_barriers) {
        images.insert(images.end(), image_barriers, image_barriers + image_count);
        real_barrier(commands, src, dst, flags, memory_count, memory, buffer_count, buffers, image_count, image_barriers);
    }
    static void VKAPI_PTR format_properties(VkPhysicalDevice device, VkFormat format, VkFormatProperties* out) {
        real_format_properties(device, format, out);
        if (format == hidden_format) out->optimalTilingFeatures &= ~hidden_features;
    }
    static PFN_vkVoidFunction VKAPI_PTR device_proc(VkDevice device, const char* name) {
        if (std::strcmp(name, "vkCmdPipelineBarrier") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&barrier);
        return real_device(device, name);
    }
    static PFN_vkVoidFunction VKAPI_PTR instance_proc(VkInstance instance, const char* name) {
        if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&device_proc);
        if (std::strcmp(name, "vkGetPhysicalDeviceFormatProperties") == 0)
            return reinterpret_cast<PFN_vkVoidFunction>(&format_properties);
        return real_instance(instance, name);
    }
    // The backend desc of a device loaded through the spy.
    static opal_vulkan_backend_desc desc(const opal_vulkan_backend_desc& real) {
        real_instance = real.get_instance_proc_addr;
        real_device = reinterpret_cast<PFN_vkGetDeviceProcAddr>(real_instance(real.instance, "vkGetDeviceProcAddr"));
        real_barrier = reinterpret_cast<PFN_vkCmdPipelineBarrier>(real_device(real.device, "vkCmdPipelineBarrier"));
        real_format_properties = reinterpret_cast<PFN_vkGetPhysicalDeviceFormatProperties>(
            real_instance(real.instance, "vkGetPhysicalDeviceFormatProperties"));
        images.clear();
        opal_vulkan_backend_desc spied = real;
        spied.get_instance_proc_addr = &instance_proc;
        return spied;
    }
    // The barriers recorded on `image` since the last call, in order.
    static std::vector<VkImageMemoryBarrier> take(VkImage image) {
        std::vector<VkImageMemoryBarrier> found, others;
        for (const VkImageMemoryBarrier& b : images) (b.image == image ? found : others).push_back(b);
        images = others;
        return found;
    }
};

void expect_barrier(const VkImageMemoryBarrier& barrier, uint32_t mip, uint32_t mips, uint32_t layer,
                    VkImageLayout from, VkImageLayout to) {
    EXPECT_EQ(barrier.subresourceRange.baseMipLevel, mip);
    EXPECT_EQ(barrier.subresourceRange.levelCount, mips);
    EXPECT_EQ(barrier.subresourceRange.baseArrayLayer, layer);
    EXPECT_EQ(barrier.subresourceRange.layerCount, 1u);
    EXPECT_EQ(barrier.oldLayout, from);
    EXPECT_EQ(barrier.newLayout, to);
}

// Exactly one barrier was recorded on `image` since the last take, as expect_barrier says.
void expect_one_barrier(VkImage image, uint32_t mip, uint32_t layer, VkImageLayout from, VkImageLayout to) {
    const std::vector<VkImageMemoryBarrier> barriers = BarrierSpy::take(image);
    ASSERT_EQ(barriers.size(), 1u);
    expect_barrier(barriers[0], mip, 1, layer, from, to);
}

// Layouts and last uses are tracked per mip and layer: a render pass moves exactly the attached
// subresource (a cube face; a 3D mip, whose barriers cover all its slices), a transition moves
// what differs from its target, in one barrier per run of mips in the same state, and
// generate_mips moves each mip as its blit reads or writes it.
TEST_F(VulkanRhiTest, TracksLayoutsPerMipAndLayerAndBarriersExactlyWhatEachUseTouches) {
    using backends::vulkan::VulkanTexture;
    Owned<rhi::Device> owned;
    ASSERT_EQ(backends::create_vulkan_device(context(), BarrierSpy::desc(vulkan_desc()), &owned), OPAL_OK)
        << core::last_error_message();
    rhi::Device& spied = *owned;
    constexpr VkImageLayout kSampled = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    constexpr VkImageLayout kColor = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    constexpr VkImageLayout kSource = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    constexpr VkImageLayout kDestination = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    // Each with initial data: every subresource starts in kSampled.
    auto make = [&](rhi::TextureType type, uint32_t size, uint32_t depth, uint32_t mips, uint32_t usage) {
        rhi::TextureDesc desc;
        desc.type = type;
        desc.width = desc.height = size;
        desc.depth = depth;
        desc.mip_levels = mips;
        desc.usage = usage;
        const std::vector<unsigned char> data(size_t(size) * size * depth * (type == rhi::TextureType::Cube ? 6 : 1) * 4);
        const rhi::TextureData initial = {data.data(), data.size()};
        Owned<rhi::Texture> texture;
        EXPECT_EQ(spied.create_texture(desc, &initial, &texture), OPAL_OK) << core::last_error_message();
        return texture;
    };
    const uint32_t target = rhi::kTextureColorTarget | rhi::kTextureSampled;
    Owned<rhi::Texture> flat = make(rhi::TextureType::Texture2D, 8, 1, 3, target);
    Owned<rhi::Texture> cube = make(rhi::TextureType::Cube, 4, 1, 1, target);
    Owned<rhi::Texture> volume = make(rhi::TextureType::Texture3D, 4, 4, 2, target);
    Owned<rhi::Texture> mipped = make(rhi::TextureType::Texture2D, 8, 1, 4, rhi::kTextureGenerateMips | rhi::kTextureSampled);
    ASSERT_TRUE(flat && cube && volume && mipped);
    auto& flat_image = static_cast<VulkanTexture&>(*flat);
    auto& cube_image = static_cast<VulkanTexture&>(*cube);
    auto& volume_image = static_cast<VulkanTexture&>(*volume);
    auto& mipped_image = static_cast<VulkanTexture&>(*mipped);
    BarrierSpy::images.clear();

    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(spied.begin_standalone(&commands), OPAL_OK);
    auto pass_into = [&](rhi::Texture& texture, uint32_t mip, uint32_t layer) {
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {&texture, rhi::LoadOp::Clear, {}, mip, layer};
        commands->begin_render_pass(pass);
        commands->end_render_pass();
    };
    pass_into(*flat, 1, 0);
    expect_one_barrier(flat_image.image, 1, 0, kSampled, kColor);
    EXPECT_EQ(flat_image.at(0, 0).layout, kSampled);
    EXPECT_EQ(flat_image.at(1, 0).layout, kColor);
    EXPECT_EQ(flat_image.at(2, 0).layout, kSampled);
    pass_into(*cube, 0, 3);
    expect_one_barrier(cube_image.image, 0, 3, kSampled, kColor);
    pass_into(*volume, 1, 1);  // slice 1 of mip 1
    expect_one_barrier(volume_image.image, 1, 0, kSampled, kColor);
    EXPECT_EQ(volume_image.at(0, 0).layout, kSampled);

    // Only the rendered subresources change back (recorded with generate_mips' first barriers).
    for (rhi::Texture* texture : {flat.get(), cube.get(), volume.get()}) commands->transition(*texture, rhi::TextureState::Sampled);
    // generate_mips: mip m - 1 to TransferSource and mip m to TransferDestination before blit m;
    // then mips 0..2, all in the state of a blit's source, go back in one barrier, mip 3 in another.
    commands->generate_mips(*mipped);
    commands->transition(*mipped, rhi::TextureState::Sampled);
    ASSERT_EQ(spied.submit_and_wait(), OPAL_OK) << core::last_error_message();
    expect_one_barrier(flat_image.image, 1, 0, kColor, kSampled);
    expect_one_barrier(cube_image.image, 0, 3, kColor, kSampled);
    expect_one_barrier(volume_image.image, 1, 0, kColor, kSampled);
    std::vector<VkImageMemoryBarrier> barriers = BarrierSpy::take(mipped_image.image);
    ASSERT_EQ(barriers.size(), 8u);
    expect_barrier(barriers[0], 0, 1, 0, kSampled, kSource);
    expect_barrier(barriers[1], 1, 1, 0, kSampled, kDestination);
    for (uint32_t mip = 2; mip < 4; ++mip) {
        expect_barrier(barriers[2 * mip - 2], mip - 1, 1, 0, kDestination, kSource);
        expect_barrier(barriers[2 * mip - 1], mip, 1, 0, kSampled, kDestination);
    }
    expect_barrier(barriers[6], 0, 3, 0, kSource, kSampled);
    expect_barrier(barriers[7], 3, 1, 0, kDestination, kSampled);
    for (VulkanTexture* texture : {&flat_image, &cube_image, &volume_image, &mipped_image}) {
        VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
        EXPECT_TRUE(texture->one_layout(&layout));
        EXPECT_EQ(layout, kSampled);
    }
    // A texture whose whole state is one keeps the barrier of every mip and layer.
    ASSERT_EQ(spied.begin_standalone(&commands), OPAL_OK);
    commands->transition(*mipped, rhi::TextureState::TransferDestination);
    ASSERT_EQ(spied.submit_and_wait(), OPAL_OK) << core::last_error_message();
    barriers = BarrierSpy::take(mipped_image.image);
    ASSERT_EQ(barriers.size(), 1u);
    EXPECT_EQ(barriers[0].subresourceRange.levelCount, VK_REMAINING_MIP_LEVELS);
    EXPECT_EQ(barriers[0].subresourceRange.layerCount, VK_REMAINING_ARRAY_LAYERS);
}

// generate_mips needs mip 0 written; kTextureGenerateMips needs a format the device blits with
// linear filtering (here RGBA16F without BLIT_DST), checked when the texture is created.
TEST_F(VulkanRhiTest, GenerateMipsNeedsContentsAndALinearBlitFormat) {
    BarrierSpy::hidden_format = VK_FORMAT_R16G16B16A16_SFLOAT;
    BarrierSpy::hidden_features = VK_FORMAT_FEATURE_BLIT_DST_BIT;
    Owned<rhi::Device> owned;
    const core::Result created = backends::create_vulkan_device(context(), BarrierSpy::desc(vulkan_desc()), &owned);
    BarrierSpy::hidden_format = VK_FORMAT_UNDEFINED;
    ASSERT_EQ(created, OPAL_OK) << core::last_error_message();
    rhi::TextureDesc desc;
    desc.format = rhi::Format::RGBA16Float;
    desc.width = desc.height = 4;
    desc.mip_levels = 3;
    desc.usage = rhi::kTextureSampled | rhi::kTextureGenerateMips;
    Owned<rhi::Texture> texture;
    EXPECT_EQ(owned->create_texture(desc, nullptr, &texture), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FORMAT));
    EXPECT_EQ(texture, nullptr);
    desc.format = rhi::Format::RGBA8Unorm;
    ASSERT_EQ(owned->create_texture(desc, nullptr, &texture), OPAL_OK) << core::last_error_message();
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(owned->begin_standalone(&commands), OPAL_OK);
    commands->generate_mips(*texture);
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::string(core::last_error_message()).find("no contents yet"), std::string::npos)
        << core::last_error_message();
    EXPECT_EQ(owned->submit_and_wait(), OPAL_ERROR_INVALID_STATE);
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
