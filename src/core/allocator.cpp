#include "allocator.h"

#include <cstdlib>

namespace opal::core {
namespace {

void* malloc_allocate(size_t size, size_t alignment, void*) {
    if (alignment < alignof(std::max_align_t)) alignment = alignof(std::max_align_t);
    size_t rounded = (size + alignment - 1) / alignment * alignment;
    return std::aligned_alloc(alignment, rounded == 0 ? alignment : rounded);
}

void malloc_free(void* memory, size_t, void*) { std::free(memory); }

}  // namespace

Allocator::Allocator(opal_allocate_callback allocate_callback, opal_free_callback free_callback, void* user_data)
    : allocate_(allocate_callback ? allocate_callback : malloc_allocate),
      free_(allocate_callback ? free_callback : malloc_free),
      user_data_(allocate_callback ? user_data : nullptr) {}

void* Allocator::allocate_bytes(std::size_t size, std::size_t alignment) noexcept {
    return allocate_(size, alignment, user_data_);
}

void Allocator::free_bytes(void* memory, std::size_t size) noexcept {
    if (memory) free_(memory, size, user_data_);
}

void* Allocator::do_allocate(std::size_t size, std::size_t alignment) {
    void* memory = allocate_bytes(size, alignment);
    if (!memory) throw std::bad_alloc();
    return memory;
}

void Allocator::do_deallocate(void* memory, std::size_t size, std::size_t) { free_bytes(memory, size); }

bool Allocator::do_is_equal(const std::pmr::memory_resource& other) const noexcept { return this == &other; }

Allocator& default_allocator() {
    static Allocator allocator(nullptr, nullptr, nullptr);
    return allocator;
}

}  // namespace opal::core
