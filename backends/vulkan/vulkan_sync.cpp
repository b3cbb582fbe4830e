#include "vulkan_sync.h"

namespace opal::backends::vulkan {

namespace {

// Opal samples in vertex, fragment and compute shaders.
constexpr VkPipelineStageFlags kShaderStages =
    VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags kFragmentTests =
    VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;

constexpr Access kColorTarget = {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                                 VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                                 VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
constexpr Access kDepthTarget = {kFragmentTests,
                                 VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                                 VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
// Read-only depth is tested and may be sampled at the same time.
constexpr Access kDepthRead = {kFragmentTests | kShaderStages,
                               VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_SHADER_READ_BIT,
                               VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL};
constexpr Access kSampled = {kShaderStages, VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
constexpr Access kTransferRead = {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};
constexpr Access kTransferWrite = {VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL};

// [first, end) of a count that may be VK_REMAINING_MIP_LEVELS / VK_REMAINING_ARRAY_LAYERS.
uint64_t range_end(uint32_t first, uint32_t count) {
    return count == VK_REMAINING_MIP_LEVELS ? UINT64_MAX : uint64_t(first) + count;
}

bool overlaps(const VkImageSubresourceRange& a, const ImageRange& b) {
    return a.baseMipLevel < range_end(b.mip, b.mips) && b.mip < range_end(a.baseMipLevel, a.levelCount) &&
           a.baseArrayLayer < range_end(b.layer, b.layers) && b.layer < range_end(a.baseArrayLayer, a.layerCount);
}

Access with_layout(Access access, VkImageLayout layout) {
    access.layout = layout;
    return access;
}

}  // namespace

Access texture_access(rhi::Format format, rhi::TextureState state) {
    const bool depth = rhi::is_depth_format(format);
    switch (state) {
        case rhi::TextureState::Undefined: return {};
        case rhi::TextureState::Sampled: return depth ? kDepthRead : kSampled;
        case rhi::TextureState::ColorTarget: return kColorTarget;
        case rhi::TextureState::DepthTarget: return kDepthTarget;
        case rhi::TextureState::DepthReadOnly: return kDepthRead;
        // Opal writes storage images in compute shaders only.
        case rhi::TextureState::Storage:
            return {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT,
                    VK_IMAGE_LAYOUT_GENERAL};
        case rhi::TextureState::TransferSource: return kTransferRead;
        case rhi::TextureState::TransferDestination: return kTransferWrite;
    }
    return {};
}

Access texture_access_in(rhi::Format format, VkImageLayout layout) {
    for (rhi::TextureState state : {rhi::TextureState::Sampled, rhi::TextureState::ColorTarget,
                                    rhi::TextureState::DepthTarget, rhi::TextureState::Storage,
                                    rhi::TextureState::TransferSource, rhi::TextureState::TransferDestination}) {
        const Access access = texture_access(format, state);
        if (access.layout == layout) return access;
    }
    return {};
}

Access host_image_access(VkImageLayout layout, bool depth) {
    switch (layout) {
        case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL: return kColorTarget;
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_STENCIL_ATTACHMENT_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_STENCIL_READ_ONLY_OPTIMAL: return with_layout(kDepthTarget, layout);
        case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL: return with_layout(depth ? kDepthTarget : kColorTarget, layout);
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
        case VK_IMAGE_LAYOUT_STENCIL_READ_ONLY_OPTIMAL: return with_layout(kDepthRead, layout);
        case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL: return with_layout(depth ? kDepthRead : kSampled, layout);
        case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL: return kSampled;
        case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: return kTransferRead;
        case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return kTransferWrite;
        // An acquired swapchain image: no access; the stage chains with an acquire semaphore
        // waited at colour attachment output. On exit the host's semaphore signal orders the
        // presentation after everything Opal recorded.
        case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR:
        case VK_IMAGE_LAYOUT_SHARED_PRESENT_KHR:
            return {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, layout};
        // Written by the CPU (a linear image).
        case VK_IMAGE_LAYOUT_PREINITIALIZED: return {VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_WRITE_BIT, layout};
        default:
            // GENERAL and UNDEFINED say nothing about the use: every stage in which a host may
            // use an image Opal renders to, with every access of those stages.
            return {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | kFragmentTests | kShaderStages |
                        VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                        VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                        VK_ACCESS_TRANSFER_WRITE_BIT,
                    layout};
    }
}

SyncState host_entry_state(VkImageLayout layout_before, bool depth) {
    const Access host_use = host_image_access(layout_before, depth);
    SyncState state;
    state.src_stages = host_use.stages;
    state.src_access = host_use.access & kWriteAccess;
    state.used = true;
    if (!state.src_access) {
        state.covered_stages = host_use.stages;
        state.covered_access = host_use.access;
    }
    return state;
}

Access buffer_reads(uint32_t usage) {
    Access reads;
    if (usage & rhi::kBufferVertex) {
        reads.stages |= VK_PIPELINE_STAGE_VERTEX_INPUT_BIT;
        reads.access |= VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
    }
    if (usage & rhi::kBufferIndex) {
        reads.stages |= VK_PIPELINE_STAGE_VERTEX_INPUT_BIT;
        reads.access |= VK_ACCESS_INDEX_READ_BIT;
    }
    if (usage & rhi::kBufferUniform) {
        reads.stages |= kShaderStages;
        reads.access |= VK_ACCESS_UNIFORM_READ_BIT;
    }
    // Compute shaders may also write storage buffers, after reading what was written before.
    if (usage & rhi::kBufferStorage) {
        reads.stages |= kShaderStages;
        reads.access |= VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    }
    return reads;
}

bool same_state(const SyncState& a, const SyncState& b) {
    return a.src_stages == b.src_stages && a.src_access == b.src_access && a.covered_stages == b.covered_stages &&
           a.covered_access == b.covered_access && a.used == b.used;
}

bool needs_barrier(const SyncState& state, const Access& next, bool layout_change) {
    if (layout_change) return true;
    if (state.src_stages == 0) return false;
    const bool covered = (next.stages & ~state.covered_stages) == 0 && (next.access & ~state.covered_access) == 0;
    // A write waits for every earlier use (WAR, WAW) unless a barrier into its scope came last.
    if (next.access & kWriteAccess) return !covered || state.used;
    // A read waits for a write: one since the last barrier, or one before it whose visibility
    // that barrier did not extend to this read. Reads of what was never written need nothing.
    return !covered && (state.src_access != 0 || state.covered_stages != 0);
}

void record_use(SyncState& state, const Access& use) {
    state.src_stages |= use.stages;
    if (use.access & kWriteAccess) {
        state.src_access |= use.access & kWriteAccess;
        state.covered_stages = 0;
        state.covered_access = 0;
    }
    state.used = true;
}

// After a barrier everything earlier is ordered before its destination, and writes are
// visible to it: the next barrier chains through those stages.
static Access after_barrier(SyncState& state, const Access& next, bool layout_change) {
    Access destination = next;
    // A read keeps what earlier barriers covered, so one barrier covers both from now on.
    if (!(next.access & kWriteAccess) && !layout_change) {
        destination.stages |= state.covered_stages;
        destination.access |= state.covered_access;
    }
    return destination;
}

static void enter(SyncState& state, const Access& destination) {
    state.src_stages = destination.stages;
    state.src_access = 0;
    state.covered_stages = destination.stages;
    state.covered_access = destination.access;
    state.used = false;
}

void BarrierBatch::reset(VkCommandBuffer command_buffer) {
    command_buffer_ = command_buffer;
    src_stages_ = dst_stages_ = 0;
    memory_used_ = false;
    memory_.srcAccessMask = memory_.dstAccessMask = 0;
    image_count_ = 0;
}

void BarrierBatch::add_stages(const SyncState& state, VkPipelineStageFlags dst_stages) {
    // Synchronization 1 needs non-empty masks: TOP_OF_PIPE waits for nothing, BOTTOM_OF_PIPE
    // delays nothing.
    src_stages_ |= state.src_stages ? state.src_stages : VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    dst_stages_ |= dst_stages ? dst_stages : VkPipelineStageFlags(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
}

void BarrierBatch::buffer(SyncState& state, const Access& next) {
    if (!needs_barrier(state, next, false)) return;
    const Access destination = after_barrier(state, next, false);
    add_stages(state, destination.stages);
    memory_used_ = true;
    memory_.srcAccessMask |= state.src_access;
    memory_.dstAccessMask |= destination.access;
    enter(state, destination);
}

void BarrierBatch::buffer_written(SyncState& state, const Access& write, const Access& reads) {
    record_use(state, write);
    if (!reads.stages) return;  // only copied: the copy's own barrier derives from the state
    add_stages(state, reads.stages);
    memory_used_ = true;
    memory_.srcAccessMask |= state.src_access;
    memory_.dstAccessMask |= reads.access;
    enter(state, reads);
}

void BarrierBatch::image(VkImage image, VkImageAspectFlags aspects, VkImageLayout& layout, SyncState& state,
                         const Access& next, const ImageRange& range) {
    const bool layout_change = next.layout != layout;
    if (!needs_barrier(state, next, layout_change)) return;
    // One barrier per subresource per batch: two layout changes of one are recorded in order.
    bool again = image_count_ == kMaxImages;
    for (uint32_t i = 0; i < image_count_ && !again; ++i)
        again = images_[i].image == image && overlaps(images_[i].subresourceRange, range);
    if (again) record();
    const Access destination = after_barrier(state, next, layout_change);
    add_stages(state, destination.stages);
    VkImageMemoryBarrier& barrier = images_[image_count_++];
    barrier = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = state.src_access;
    barrier.dstAccessMask = destination.access;
    barrier.oldLayout = layout;
    barrier.newLayout = next.layout;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange = {aspects, range.mip, range.mips, range.layer, range.layers};
    layout = next.layout;
    enter(state, destination);
}

void BarrierBatch::record() {
    if (!empty() && command_buffer_)
        vk_.vkCmdPipelineBarrier(command_buffer_, src_stages_, dst_stages_, 0, memory_used_ ? 1 : 0, &memory_, 0,
                                 nullptr, image_count_, images_);
    reset(command_buffer_);
}

}  // namespace opal::backends::vulkan
