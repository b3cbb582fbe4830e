#include "vulkan_memory.h"

#include "core/context.h"

#include <cstdio>
#include <new>

namespace opal::backends::vulkan {

namespace {

constexpr VkMemoryPropertyFlags kMappable = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

VkDeviceSize align_up(VkDeviceSize value, VkDeviceSize alignment) {
    return alignment > 1 ? (value + alignment - 1) / alignment * alignment : value;
}

}  // namespace

MemoryAllocator::MemoryAllocator(core::Context& context) : context_(context), blocks_(&context.allocator()) {}

MemoryAllocator::~MemoryAllocator() { destroy(); }

void MemoryAllocator::initialize(const Functions& vk, VkDevice device, const VkAllocationCallbacks* callbacks,
                                 const VkPhysicalDeviceMemoryProperties& properties) {
    vk_ = &vk;
    device_ = device;
    callbacks_ = callbacks;
    properties_ = properties;
}

void MemoryAllocator::destroy() {
    for (Block& block : blocks_)
        if (block.memory) vk_->vkFreeMemory(device_, block.memory, callbacks_);  // also unmaps
    blocks_.clear();
}

size_t MemoryAllocator::block_count() const {
    size_t count = 0;
    for (const Block& block : blocks_) count += block.memory != VK_NULL_HANDLE;
    return count;
}

uint32_t MemoryAllocator::choose_type(const MemoryRequest& request) const {
    // Memory types are listed by the driver in its preference order, so the first that fits wins.
    for (int pass = 0; pass < 2; ++pass) {
        const VkMemoryPropertyFlags wanted = pass == 0 ? (request.required | request.preferred) : request.required;
        for (uint32_t i = 0; i < properties_.memoryTypeCount; ++i) {
            if (!(request.requirements.memoryTypeBits & (1u << i))) continue;
            if ((properties_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
        }
    }
    return UINT32_MAX;
}

VkResult MemoryAllocator::allocate_memory(const MemoryRequest& request, uint32_t type, VkDeviceSize size,
                                          bool dedicated, VkDeviceMemory* memory, void** mapped) const {
    VkMemoryDedicatedAllocateInfo dedicated_info = {VK_STRUCTURE_TYPE_MEMORY_DEDICATED_ALLOCATE_INFO};
    dedicated_info.image = request.dedicated_image;
    dedicated_info.buffer = request.dedicated_buffer;
    VkMemoryAllocateInfo info = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    if (dedicated && (request.dedicated_image || request.dedicated_buffer)) info.pNext = &dedicated_info;
    info.allocationSize = size;
    info.memoryTypeIndex = type;
    *mapped = nullptr;
    VkResult result = vk_->vkAllocateMemory(device_, &info, callbacks_, memory);
    if (result != VK_SUCCESS) return result;
    if ((properties_.memoryTypes[type].propertyFlags & kMappable) == kMappable) {
        result = vk_->vkMapMemory(device_, *memory, 0, VK_WHOLE_SIZE, 0, mapped);
        if (result != VK_SUCCESS) {
            vk_->vkFreeMemory(device_, *memory, callbacks_);
            *memory = VK_NULL_HANDLE;
            return result;
        }
    }
    return VK_SUCCESS;
}

bool MemoryAllocator::take(Block& block, VkDeviceSize size, VkDeviceSize alignment, VkDeviceSize* offset) {
    for (size_t i = 0; i < block.free.size(); ++i) {
        const Range range = block.free[i];
        const VkDeviceSize start = align_up(range.offset, alignment);
        if (start + size > range.offset + range.size) continue;
        const Range head = {range.offset, start - range.offset};
        const Range tail = {start + size, range.offset + range.size - (start + size)};
        if (head.size && tail.size) {
            try {
                block.free.insert(block.free.begin() + long(i) + 1, tail);
            } catch (const std::bad_alloc&) {
                return false;  // out of host memory: try elsewhere
            }
            block.free[i] = head;
        } else if (head.size) {
            block.free[i] = head;
        } else if (tail.size) {
            block.free[i] = tail;
        } else {
            block.free.erase(block.free.begin() + long(i));
        }
        block.used += size;
        *offset = start;
        return true;
    }
    return false;
}

bool MemoryAllocator::new_block(const MemoryRequest& request, uint32_t type, uint32_t* index) {
    uint32_t slot = 0;
    while (slot < blocks_.size() && blocks_[slot].memory) ++slot;
    try {
        if (slot == blocks_.size()) blocks_.emplace_back(&context_.allocator());
        blocks_[slot].free.reserve(8);
    } catch (const std::bad_alloc&) {
        return false;
    }
    Block& block = blocks_[slot];
    if (allocate_memory(request, type, kBlockSize, false, &block.memory, &block.mapped) != VK_SUCCESS) return false;
    block.type = type;
    block.image = request.image;
    block.used = 0;
    block.free.clear();
    block.free.push_back({0, kBlockSize});  // reserved above: does not throw
    *index = slot;
    return true;
}

core::Result MemoryAllocator::allocate(const MemoryRequest& request, MemoryAllocation* out) {
    *out = MemoryAllocation{};
    const VkMemoryRequirements& requirements = request.requirements;
    const uint32_t type = choose_type(request);
    if (type == UINT32_MAX)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "no Vulkan memory type fits %s (type bits 0x%x, required property flags 0x%x)", request.what,
                          requirements.memoryTypeBits, request.required);
    out->properties = properties_.memoryTypes[type].propertyFlags;

    if (!request.dedicated && requirements.size <= kDedicatedAbove) {
        auto place = [&](uint32_t index) {
            Block& block = blocks_[index];
            VkDeviceSize offset = 0;
            if (!block.memory || block.type != type || block.image != request.image ||
                !take(block, requirements.size, requirements.alignment, &offset))
                return false;
            out->memory = block.memory;
            out->offset = offset;
            out->size = requirements.size;
            out->mapped = block.mapped ? static_cast<unsigned char*>(block.mapped) + offset : nullptr;
            out->block = index;
            return true;
        };
        for (uint32_t i = 0; i < blocks_.size(); ++i)
            if (place(i)) return OPAL_OK;
        uint32_t index = 0;
        if (new_block(request, type, &index) && place(index)) return OPAL_OK;
        // No new block (device memory is short): the resource alone may still fit.
    }

    void* mapped = nullptr;
    const VkResult result = allocate_memory(request, type, requirements.size, true, &out->memory, &mapped);
    if (result != VK_SUCCESS) {
        char call[160];
        std::snprintf(call, sizeof(call), "vkAllocateMemory of %llu bytes for %s",
                      static_cast<unsigned long long>(requirements.size), request.what);
        return vk_fail(context_, result, call);
    }
    out->size = requirements.size;
    out->mapped = mapped;
    out->block = MemoryAllocation::kDedicated;
    return OPAL_OK;
}

void MemoryAllocator::free(const MemoryAllocation& allocation) {
    if (!allocation.memory) return;
    if (allocation.block == MemoryAllocation::kDedicated) {
        vk_->vkFreeMemory(device_, allocation.memory, callbacks_);
        return;
    }
    Block& block = blocks_[allocation.block];
    const Range range = {allocation.offset, allocation.size};
    size_t next = 0;
    while (next < block.free.size() && block.free[next].offset < range.offset) ++next;
    const bool joins_previous = next > 0 && block.free[next - 1].offset + block.free[next - 1].size == range.offset;
    const bool joins_next = next < block.free.size() && range.offset + range.size == block.free[next].offset;
    if (joins_previous && joins_next) {
        block.free[next - 1].size += range.size + block.free[next].size;
        block.free.erase(block.free.begin() + long(next));
    } else if (joins_previous) {
        block.free[next - 1].size += range.size;
    } else if (joins_next) {
        block.free[next].offset = range.offset;
        block.free[next].size += range.size;
    } else {
        try {
            block.free.insert(block.free.begin() + long(next), range);
        } catch (const std::bad_alloc&) {
            // The range stays unusable until the block is freed: memory is lost, nothing breaks.
            core::log(&context_, OPAL_LOG_SEVERITY_WARNING, OPAL_MESSAGE_OUT_OF_MEMORY,
                      "out of host memory for the Vulkan block allocator's free list: %llu bytes of device memory "
                      "stay unused until the backend is destroyed",
                      static_cast<unsigned long long>(range.size));
        }
    }
    block.used -= range.size;
    if (block.used != 0) return;
    // An empty block goes back to the driver unless it is the last of its kind.
    for (uint32_t i = 0; i < blocks_.size(); ++i) {
        const Block& other = blocks_[i];
        if (i != allocation.block && other.memory && other.type == block.type && other.image == block.image) {
            vk_->vkFreeMemory(device_, block.memory, callbacks_);
            block.memory = VK_NULL_HANDLE;
            block.mapped = nullptr;
            block.free.clear();
            return;
        }
    }
}

}  // namespace opal::backends::vulkan
