// Host-heap allocation through the context's callbacks.
//
// Every Opal object is created with make_owned<T>(allocator, ...) and every long-lived array is a
// core::Vector<T> (std::pmr::vector over the same allocator), so a host that installs callbacks
// sees all of Opal's own heap use. Graphics-driver allocations are outside this.
#pragma once

#include <opal/opal.h>

#include <cstddef>
#include <memory>
#include <memory_resource>
#include <new>
#include <utility>
#include <vector>

namespace opal::core {

class Allocator final : public std::pmr::memory_resource {
public:
    Allocator(opal_allocate_callback allocate, opal_free_callback free, void* user_data);

    void* allocate_bytes(std::size_t size, std::size_t alignment) noexcept;
    void free_bytes(void* memory, std::size_t size) noexcept;

private:
    void* do_allocate(std::size_t size, std::size_t alignment) override;
    void do_deallocate(void* memory, std::size_t size, std::size_t alignment) override;
    bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override;

    opal_allocate_callback allocate_;
    opal_free_callback free_;
    void* user_data_;
};

// The process-wide malloc-backed allocator (used before a context exists).
Allocator& default_allocator();

template <typename T>
using Vector = std::pmr::vector<T>;

// Deleter that returns an object's memory to the Allocator it came from.
struct OwnedDeleter {
    Allocator* allocator = nullptr;
    std::size_t size = 0;
    template <typename T>
    void operator()(T* object) const noexcept {
        if (!object) return;
        void* memory = dynamic_cast_to_base(object);
        object->~T();
        allocator->free_bytes(memory, size);
    }

private:
    template <typename T>
    static void* dynamic_cast_to_base(T* object) noexcept {
        if constexpr (std::is_polymorphic_v<T>) {
            return dynamic_cast<void*>(object);
        } else {
            return static_cast<void*>(object);
        }
    }
};

template <typename T>
using Owned = std::unique_ptr<T, OwnedDeleter>;

// Allocates and constructs a T from `allocator`; returns an empty Owned when allocation fails.
// Polymorphic objects may be converted to Owned<Base>: the deleter frees the most-derived
// object's memory and size.
template <typename T, typename... Args>
Owned<T> make_owned(Allocator& allocator, Args&&... args) noexcept {
    void* memory = allocator.allocate_bytes(sizeof(T), alignof(T));
    if (!memory) return Owned<T>(nullptr, OwnedDeleter{&allocator, 0});
    T* object = new (memory) T(std::forward<Args>(args)...);
    return Owned<T>(object, OwnedDeleter{&allocator, sizeof(T)});
}

template <typename Base, typename Derived>
Owned<Base> owned_cast(Owned<Derived>&& derived) noexcept {
    OwnedDeleter deleter = derived.get_deleter();
    return Owned<Base>(derived.release(), deleter);
}

}  // namespace opal::core
