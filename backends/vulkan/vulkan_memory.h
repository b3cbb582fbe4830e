// Device memory for Opal's buffers and images.
//
// Small resources share blocks: kBlockSize VkDeviceMemory allocations per memory type, split
// into sub-ranges by a first-fit free list that honours each resource's alignment. Buffers and
// optimal-tiling images never share a block, so bufferImageGranularity needs no padding.
// A resource gets its own VkDeviceMemory (with VkMemoryDedicatedAllocateInfo) when it is larger
// than a quarter block, when the driver requires that (VkMemoryDedicatedRequirements), when the
// driver prefers it for a resource of at least kPreferredDedicatedFrom (below that a sub-range
// serves better: the preference is a hint, and a whole allocation for a small resource is what
// best-practices validation warns about), or when no new block can be allocated. Host-visible,
// coherent blocks are mapped once, when allocated, and stay mapped; a sub-range's `mapped`
// points into that mapping.
//
// free() is immediate: callers whose resource a recorded command buffer may still use go
// through VulkanDevice::release, which defers it like the resource itself. An empty block is
// returned to the driver unless it is the last of its memory type and kind.
#pragma once

#include "vulkan_functions.h"

#include "core/allocator.h"

namespace opal::core { class Context; }

namespace opal::backends::vulkan {

struct MemoryAllocation {
    static constexpr uint32_t kDedicated = UINT32_MAX;

    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;  // where the resource is bound in `memory`
    VkDeviceSize size = 0;    // bytes reserved from offset (the resource's requirement)
    void* mapped = nullptr;   // host address of `offset` for host-visible, coherent memory
    VkMemoryPropertyFlags properties = 0;
    uint32_t block = kDedicated;  // the allocator's block, or kDedicated
};

struct MemoryRequest {
    VkMemoryRequirements requirements = {};
    VkMemoryPropertyFlags required = 0;   // every flag must be present
    VkMemoryPropertyFlags preferred = 0;  // used when some type offers them too
    bool image = false;                   // optimal-tiling image (else a buffer)
    bool dedicated = false;               // its own allocation (the driver requires or prefers one)
    VkBuffer dedicated_buffer = VK_NULL_HANDLE;  // the resource (for VkMemoryDedicatedAllocateInfo)
    VkImage dedicated_image = VK_NULL_HANDLE;
    const char* what = "a resource";  // for messages
};

class MemoryAllocator {
public:
    static constexpr VkDeviceSize kBlockSize = VkDeviceSize(16) << 20;
    static constexpr VkDeviceSize kDedicatedAbove = kBlockSize / 4;
    static constexpr VkDeviceSize kPreferredDedicatedFrom = VkDeviceSize(1) << 20;

    explicit MemoryAllocator(core::Context& context);
    ~MemoryAllocator();
    MemoryAllocator(const MemoryAllocator&) = delete;
    MemoryAllocator& operator=(const MemoryAllocator&) = delete;

    void initialize(const Functions& vk, VkDevice device, const VkAllocationCallbacks* callbacks,
                    const VkPhysicalDeviceMemoryProperties& properties);
    core::Result allocate(const MemoryRequest& request, MemoryAllocation* out);
    // Returns the range to its block, or frees a dedicated allocation (which also unmaps it).
    void free(const MemoryAllocation& allocation);
    // Frees every block (the device is being destroyed, and everything in them with it).
    void destroy();

    // Blocks currently allocated (for tests).
    size_t block_count() const;

private:
    struct Range {
        VkDeviceSize offset;
        VkDeviceSize size;
    };
    struct Block {
        VkDeviceMemory memory = VK_NULL_HANDLE;  // null: a free slot in blocks_
        uint32_t type = 0;
        bool image = false;
        void* mapped = nullptr;
        VkDeviceSize used = 0;
        core::Vector<Range> free;  // sorted by offset, never adjacent
        explicit Block(core::Allocator* allocator) : free(allocator) {}
    };

    uint32_t choose_type(const MemoryRequest& request) const;
    VkResult allocate_memory(const MemoryRequest& request, uint32_t type, VkDeviceSize size, bool dedicated,
                             VkDeviceMemory* memory, void** mapped) const;
    // Takes `size` bytes at `alignment` from `block`; false when no free range fits.
    bool take(Block& block, VkDeviceSize size, VkDeviceSize alignment, VkDeviceSize* offset);
    bool new_block(const MemoryRequest& request, uint32_t type, uint32_t* index);

    core::Context& context_;
    const Functions* vk_ = nullptr;
    VkDevice device_ = VK_NULL_HANDLE;
    const VkAllocationCallbacks* callbacks_ = nullptr;
    VkPhysicalDeviceMemoryProperties properties_ = {};
    core::Vector<Block> blocks_;
};

}  // namespace opal::backends::vulkan
