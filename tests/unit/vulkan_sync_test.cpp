// The Vulkan backend's barrier derivation (backends/vulkan/vulkan_sync.h) without a device: a
// BarrierBatch records into a fake vkCmdPipelineBarrier, and each case checks the exact barrier
// from a resource's last use to its next. The CTS and the RHI tests check the same rules on a
// device, under synchronisation validation.
#include "backends/vulkan/vulkan_sync.h"

#include <gtest/gtest.h>

#include <vector>

namespace opal::test {
namespace {

using namespace backends::vulkan;

struct Recorded {
    VkPipelineStageFlags src = 0;
    VkPipelineStageFlags dst = 0;
    uint32_t memory_count = 0;
    VkMemoryBarrier memory = {};
    std::vector<VkImageMemoryBarrier> images;
};
std::vector<Recorded> recorded;

void VKAPI_PTR fake_barrier(VkCommandBuffer, VkPipelineStageFlags src, VkPipelineStageFlags dst, VkDependencyFlags,
                            uint32_t memory_count, const VkMemoryBarrier* memory, uint32_t, const VkBufferMemoryBarrier*,
                            uint32_t image_count, const VkImageMemoryBarrier* images) {
    Recorded r;
    r.src = src;
    r.dst = dst;
    r.memory_count = memory_count;
    if (memory_count) r.memory = memory[0];
    r.images.assign(images, images + image_count);
    recorded.push_back(r);
}

constexpr VkPipelineStageFlags kShaders =
    VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags kTests = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
constexpr VkAccessFlags kColorReadWrite = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
const Access kTransferWrite = {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT};

class VulkanSync : public ::testing::Test {
protected:
    VulkanSync() {
        functions.vkCmdPipelineBarrier = &fake_barrier;
        batch.reset(reinterpret_cast<VkCommandBuffer>(uintptr_t(1)));
        recorded.clear();
    }
    // Queues `next` for the test image and records the batch.
    void use(const Access& next) {
        batch.image(image, VK_IMAGE_ASPECT_COLOR_BIT, layout, state, next);
        batch.record();
    }
    static void expect_no_catch_all(const Recorded& r) {
        for (VkPipelineStageFlags stages : {r.src, r.dst})
            EXPECT_EQ(stages & (VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT), 0u);
        const VkAccessFlags memory = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
        EXPECT_EQ((r.memory.srcAccessMask | r.memory.dstAccessMask) & memory, 0u);
        for (const VkImageMemoryBarrier& b : r.images) EXPECT_EQ((b.srcAccessMask | b.dstAccessMask) & memory, 0u);
    }

    Functions functions;
    BarrierBatch batch{functions};
    VkImage image = reinterpret_cast<VkImage>(uintptr_t(0x10));
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    SyncState state;
};

TEST_F(VulkanSync, ARenderTargetSampledAfterItsPassWaitsForItsColourWrites) {
    const Access target = texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget);
    use(target);
    ASSERT_EQ(recorded.size(), 1u);
    EXPECT_EQ(recorded[0].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT));  // a new image waits for nothing
    EXPECT_EQ(recorded[0].dst, VkPipelineStageFlags(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT));
    ASSERT_EQ(recorded[0].images.size(), 1u);
    EXPECT_EQ(recorded[0].images[0].oldLayout, VK_IMAGE_LAYOUT_UNDEFINED);
    EXPECT_EQ(recorded[0].images[0].newLayout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(recorded[0].images[0].srcAccessMask, 0u);
    EXPECT_EQ(recorded[0].images[0].dstAccessMask, kColorReadWrite);
    record_use(state, target);  // the pass

    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::Sampled));
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[1].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT));
    EXPECT_EQ(recorded[1].dst, kShaders);
    EXPECT_EQ(recorded[1].images[0].oldLayout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(recorded[1].images[0].newLayout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    EXPECT_EQ(recorded[1].images[0].srcAccessMask, VkAccessFlags(VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT));
    EXPECT_EQ(recorded[1].images[0].dstAccessMask, VkAccessFlags(VK_ACCESS_SHADER_READ_BIT));
    for (const Recorded& r : recorded) expect_no_catch_all(r);
}

TEST_F(VulkanSync, ReadsTheLastBarrierCoversNeedNoneAndAWriteAfterReadsWaitsForThem) {
    const Access sampled = texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::Sampled);
    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::Storage));
    record_use(state, {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL});
    use(sampled);
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[1].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT));
    EXPECT_EQ(recorded[1].images[0].srcAccessMask, VkAccessFlags(VK_ACCESS_SHADER_WRITE_BIT));
    record_use(state, {VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, layout});
    use(sampled);  // a second transition to Sampled, and a compute read: covered
    use({VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    EXPECT_EQ(recorded.size(), 2u);

    // The next pass writes it: an execution dependency on the reads, no memory to make available.
    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget));
    ASSERT_EQ(recorded.size(), 3u);
    EXPECT_EQ(recorded[2].src, kShaders);
    EXPECT_EQ(recorded[2].images[0].srcAccessMask, 0u);
    EXPECT_EQ(recorded[2].dst, VkPipelineStageFlags(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT));
}

TEST_F(VulkanSync, PassesIntoOneTargetWaitForEachOther) {
    const Access target = texture_access(rhi::Format::Depth32Float, rhi::TextureState::DepthTarget);
    use(target);
    record_use(state, target);
    use(target);  // the same layout, but the second pass's tests read and write what the first wrote
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[1].src, kTests);
    EXPECT_EQ(recorded[1].dst, kTests);
    EXPECT_EQ(recorded[1].images[0].oldLayout, recorded[1].images[0].newLayout);
    EXPECT_EQ(recorded[1].images[0].srcAccessMask, VkAccessFlags(VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT));
}

TEST_F(VulkanSync, BufferWritesReachEveryReadOfTheirUsage) {
    SyncState buffer;
    const Access reads = buffer_reads(rhi::kBufferUniform | rhi::kBufferVertex);
    EXPECT_EQ(reads.stages, kShaders | VK_PIPELINE_STAGE_VERTEX_INPUT_BIT);
    EXPECT_EQ(reads.access, VkAccessFlags(VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT));
    // A new buffer: the first update waits for nothing; its barrier is queued, not recorded.
    EXPECT_FALSE(needs_barrier(buffer, kTransferWrite, false));
    batch.buffer_written(buffer, kTransferWrite, reads);
    EXPECT_TRUE(recorded.empty());
    batch.record();
    ASSERT_EQ(recorded.size(), 1u);
    EXPECT_EQ(recorded[0].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_TRANSFER_BIT));
    EXPECT_EQ(recorded[0].dst, reads.stages);
    EXPECT_EQ(recorded[0].memory.srcAccessMask, VkAccessFlags(VK_ACCESS_TRANSFER_WRITE_BIT));
    EXPECT_EQ(recorded[0].memory.dstAccessMask, reads.access);
    // Reads in a render pass are covered; the next update waits for them.
    const Access uniform_read = {VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, VK_ACCESS_UNIFORM_READ_BIT};
    EXPECT_FALSE(needs_barrier(buffer, uniform_read, false));
    record_use(buffer, uniform_read);
    EXPECT_TRUE(needs_barrier(buffer, kTransferWrite, false));
    batch.buffer(buffer, kTransferWrite);
    batch.record();
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[1].src, reads.stages);
    EXPECT_EQ(recorded[1].memory.srcAccessMask, 0u);  // write-after-read: execution only
    EXPECT_EQ(recorded[1].dst, VkPipelineStageFlags(VK_PIPELINE_STAGE_TRANSFER_BIT));
    expect_no_catch_all(recorded[0]);
    expect_no_catch_all(recorded[1]);

    // A storage buffer: a compute write right after an update's barrier needs none; a second
    // compute write waits for the first.
    SyncState storage;
    const Access compute_write = {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT};
    batch.buffer_written(storage, kTransferWrite, buffer_reads(rhi::kBufferStorage));
    EXPECT_FALSE(needs_barrier(storage, compute_write, false));
    batch.buffer_written(storage, compute_write, buffer_reads(rhi::kBufferStorage));
    EXPECT_TRUE(needs_barrier(storage, kTransferWrite, false));
}

TEST_F(VulkanSync, HostLayoutsStandForTheHostsUse) {
    struct Case {
        VkImageLayout layout;
        VkPipelineStageFlags stages;
        VkAccessFlags access;
    };
    const Case cases[] = {
        {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, kColorReadWrite},
        {VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, kTests,
         VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT},
        {VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL, kTests | kShaders,
         VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_SHADER_READ_BIT},
        {VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, kShaders, VK_ACCESS_SHADER_READ_BIT},
        {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT},
        {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT},
        {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0},
    };
    for (const Case& c : cases) {
        const Access access = host_image_access(c.layout, false);
        EXPECT_EQ(access.stages, c.stages) << c.layout;
        EXPECT_EQ(access.access, c.access) << c.layout;
        EXPECT_EQ(access.layout, c.layout);
    }
    // GENERAL and UNDEFINED: every stage a host renders, samples or copies in, named one by one.
    for (VkImageLayout unknown : {VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_UNDEFINED}) {
        const Access access = host_image_access(unknown, false);
        EXPECT_EQ(access.stages, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | kTests | kShaders |
                                     VK_PIPELINE_STAGE_TRANSFER_BIT);
        EXPECT_EQ(access.access & (VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT), 0u);
    }
    // ATTACHMENT_OPTIMAL depends on the image's aspect.
    EXPECT_EQ(host_image_access(VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL, true).stages, kTests);
}

TEST_F(VulkanSync, HostImagesEnterWithTheScopeOfLayoutBefore) {
    // Sampled by the host: Opal sampling it too needs no barrier; writing it waits for those reads.
    layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    state = host_entry_state(layout, false);
    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::Sampled));
    EXPECT_TRUE(recorded.empty());
    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget));
    ASSERT_EQ(recorded.size(), 1u);
    EXPECT_EQ(recorded[0].src, kShaders);
    EXPECT_EQ(recorded[0].images[0].srcAccessMask, 0u);

    // Rendered by the host: Opal's first pass waits for the host's colour writes.
    recorded.clear();
    layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    state = host_entry_state(layout, false);
    use(texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget));
    ASSERT_EQ(recorded.size(), 1u);
    EXPECT_EQ(recorded[0].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT));
    EXPECT_EQ(recorded[0].images[0].srcAccessMask, VkAccessFlags(VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT));
    EXPECT_EQ(recorded[0].images[0].dstAccessMask, kColorReadWrite);
    record_use(state, texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget));

    // Handed back for the host's copy.
    use(host_image_access(VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, false));
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[1].src, VkPipelineStageFlags(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT));
    EXPECT_EQ(recorded[1].dst, VkPipelineStageFlags(VK_PIPELINE_STAGE_TRANSFER_BIT));
    EXPECT_EQ(recorded[1].images[0].dstAccessMask, VkAccessFlags(VK_ACCESS_TRANSFER_READ_BIT));
}

TEST_F(VulkanSync, TwoLayoutChangesOfOneImageAreRecordedInOrder) {
    batch.image(image, VK_IMAGE_ASPECT_COLOR_BIT, layout, state,
                texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::ColorTarget));
    batch.image(image, VK_IMAGE_ASPECT_COLOR_BIT, layout, state,
                texture_access(rhi::Format::RGBA8Unorm, rhi::TextureState::Storage));
    batch.record();
    ASSERT_EQ(recorded.size(), 2u);
    EXPECT_EQ(recorded[0].images[0].newLayout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(recorded[1].images[0].oldLayout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(recorded[1].images[0].newLayout, VK_IMAGE_LAYOUT_GENERAL);
}

}  // namespace
}  // namespace opal::test
