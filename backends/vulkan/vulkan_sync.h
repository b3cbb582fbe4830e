// Barriers derived from each resource's last use.
//
// Every buffer Opal owns, and every subresource (one mip of one layer) of each image, carries a
// SyncState: what the next barrier on it must wait for (the stages and writes of its uses since
// the last barrier) and which uses that barrier already covers. A new use emits exactly the
// barrier from that state to it, or none when it is covered (a read in a scope the last write was
// made visible to, or a first write right after a barrier into its scope). The rules:
// - Images are synchronised lazily, at their next use outside a render pass: transition(),
//   begin_render_pass (attachments), dispatch (bindings), copy_texture, generate_mips, the
//   blocking copies and the end of a frame, each for the subresources it uses. A texture a
//   render pass samples must be covered before the pass (transition() to Sampled); draws check
//   that and refuse what is not.
// - Buffers are read inside render passes, where no barrier may be recorded, so every write
//   (update_buffer, a dispatch's storage buffers, a blocking copy) is followed by a barrier
//   from the write to every read the buffer's usage allows (vertex, index, uniform, storage).
//   Writes queue that barrier in the command list's BarrierBatch, which is recorded before the
//   next command that could read (or writes it again), so consecutive uploads share one.
// - Host images enter a frame with a state derived from layout_before and leave with a
//   barrier to the use layout_after implies (host_image_access; opal_vulkan.h, PER FRAME).
// Synchronization 1 (vkCmdPipelineBarrier) is used: it needs no device feature beyond 1.3's
// defaults, where vkCmdPipelineBarrier2 needs synchronization2 enabled by the host.
#pragma once

#include "vulkan_functions.h"

#include "rhi/rhi.h"

namespace opal::backends::vulkan {

// One use of a resource: the pipeline stages it happens in, its memory accesses and, for
// images, the layout it needs.
struct Access {
    VkPipelineStageFlags stages = 0;
    VkAccessFlags access = 0;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

// The access bits that write memory (a barrier after them must make them available).
constexpr VkAccessFlags kWriteAccess = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                                       VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT |
                                       VK_ACCESS_HOST_WRITE_BIT;

struct SyncState {
    // What the next barrier waits for: the stages used since the last barrier, plus that
    // barrier's destination stages (later barriers chain through them), and the writes since.
    // 0 stages: never used, nothing to wait for.
    VkPipelineStageFlags src_stages = 0;
    VkAccessFlags src_access = 0;
    // The last barrier's destination (for a host image on entry, the host's read scope): reads in
    // it see every earlier write. Cleared by a write.
    VkPipelineStageFlags covered_stages = 0;
    VkAccessFlags covered_access = 0;
    // A use was recorded since the last barrier (a write then needs one: WAR or WAW).
    bool used = false;
};

// True when two states would give every later use the same barrier.
bool same_state(const SyncState& a, const SyncState& b);

// Mips [mip, mip + mips) of array layers [layer, layer + layers) of an image; the default is
// every mip and layer.
struct ImageRange {
    uint32_t mip = 0;
    uint32_t mips = VK_REMAINING_MIP_LEVELS;
    uint32_t layer = 0;
    uint32_t layers = VK_REMAINING_ARRAY_LAYERS;
};

// Opal's own use of a texture in `state` (TextureState::Undefined gives no access).
Access texture_access(rhi::Format format, rhi::TextureState state);
// The use texture_access gives for the state whose layout is `layout` (what a texture in that
// layout is ready for).
Access texture_access_in(rhi::Format format, VkImageLayout layout);
// The host's use of an image in `layout` before a frame (its source scope) or after it (the
// destination scope): the table in opal_vulkan.h, PER FRAME.
Access host_image_access(VkImageLayout layout, bool depth);
// A host image's state on entry to a frame: the host's earlier use is unknown, layout_before
// stands for it (host_image_access), and Opal's first barrier waits for it. A read-only layout
// also promises that the host's writes are visible to the reads it stands for.
SyncState host_entry_state(VkImageLayout layout_before, bool depth);
// Every read a buffer's usage (rhi::BufferUsage bits) allows; the destination of the barrier
// after each write. No stages when the buffer is only copied.
Access buffer_reads(uint32_t usage);

// True when `next` must wait for what `state` records; a layout change always does.
bool needs_barrier(const SyncState& state, const Access& next, bool layout_change);
// Records that `use` happened (after any barrier it needed).
void record_use(SyncState& state, const Access& use);

// Barriers collected for one vkCmdPipelineBarrier: a global memory barrier for buffers and one
// image barrier per image, with the stage masks of all of them. Everything in a batch is needed
// before the same next command, so merging their scopes delays nothing that command does not
// already wait for.
class BarrierBatch {
public:
    explicit BarrierBatch(const Functions& vk) : vk_(vk) {}

    // Where record() goes; drops anything collected for an earlier command buffer.
    void reset(VkCommandBuffer command_buffer);
    // Adds the barrier a buffer needs before `next`, if any, and updates its state to it.
    void buffer(SyncState& state, const Access& next);
    // Records `write` on a buffer and queues the barrier from it to every read in `reads`.
    void buffer_written(SyncState& state, const Access& write, const Access& reads);
    // Adds the barrier (and layout change) of `range` of an image before `next`, if any, and
    // updates the state and layout, which all of that range shares. `next.layout` UNDEFINED is
    // not a use (see VulkanCommandList::transition). A range that overlaps one already in the
    // batch is recorded after it (the batch is recorded first).
    void image(VkImage image, VkImageAspectFlags aspects, VkImageLayout& layout, SyncState& state, const Access& next,
               const ImageRange& range = {});
    bool empty() const { return !memory_used_ && image_count_ == 0; }
    // Records what was collected (nothing when empty) and starts a new batch.
    void record();

private:
    static constexpr uint32_t kMaxImages = 16;
    void add_stages(const SyncState& state, VkPipelineStageFlags dst_stages);

    const Functions& vk_;
    VkCommandBuffer command_buffer_ = VK_NULL_HANDLE;
    VkPipelineStageFlags src_stages_ = 0;
    VkPipelineStageFlags dst_stages_ = 0;
    bool memory_used_ = false;
    VkMemoryBarrier memory_ = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    VkImageMemoryBarrier images_[kMaxImages] = {};
    uint32_t image_count_ = 0;
};

}  // namespace opal::backends::vulkan
