// What the C ABI's opaque handles point to, and the registry that tells live handles from
// stale or foreign pointers before anything is dereferenced.
#pragma once

#include "core/context.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

#include <new>
#include <utility>

namespace opal::diagnostics { class TestScenes; }

struct opal_context_t {
    explicit opal_context_t(const opal_context_desc& desc) : core(desc) {}
    opal::core::Context core;
};

// An open opal_frame_begin scope: the device frame stays open (host targets wrapped, GL state
// saved, Vulkan images in Opal's tracked layouts) until opal_frame_end.
struct opal_frame_scope {
    bool open = false;
    // A recording error inside the scope (the command list refuses later commands): the calls
    // after it fail, and opal_frame_end abandons the frame and reports it.
    opal::core::Result failure = OPAL_OK;
    opal::rhi::Frame frame;
    // The target struct chained at opal_frame_begin; calls inside chain it unchanged or nothing.
    unsigned char targets[256] = {};
    uint32_t targets_size = 0;
};

struct opal_backend_t {
    opal_context_t* context = nullptr;
    opal::core::Owned<opal::rhi::Device> device;
    opal::core::Owned<opal::diagnostics::TestScenes> test_scenes;  // created on first use
    bool in_frame = false;
    opal_frame_scope scope;
    ~opal_backend_t();
};

namespace opal::capi {

// A kind of opaque handle. Each module defines one constant per handle type it hands out, next
// to its C API (there is no central list): the registry tells kinds apart by the constant's
// address and names them by `type_name`.
struct HandleKind {
    const char* type_name;  // the C type, e.g. "opal_prt_lighting"
    const char* made_by;    // the functions that create it, for messages
};

extern const HandleKind kContextHandle;
extern const HandleKind kBackendHandle;

// Every live handle is registered with its kind and its owner: the context (backends, assets,
// particle systems) or the backend (objects holding GPU resources) it was created from, or
// NULL for contexts. Owners refuse to be destroyed while they own live handles, and say which.
void register_handle(const void* handle, const HandleKind& kind, const void* owner);
void unregister_handle(const void* handle);
// True when `handle` is a live handle of `kind` (never dereferences it).
bool is_live(const void* handle, const HandleKind& kind);
// The number of live handles `owner` owns; `description` (when not NULL) receives them by
// kind in order of first registration, e.g. "2 opal_prt_lighting, 1 opal_particle_renderer".
uint32_t count_owned(const void* owner, char* description, size_t description_size);

// Validates a handle argument of any kind: NULL → NULL_ARGUMENT, unknown, destroyed or of
// another kind → INVALID_HANDLE, naming `argument`, the kind and what makes it.
core::Result check_handle(const void* handle, const HandleKind& kind, const char* argument);

// Allocates a T from `allocator` and constructs it from `args`, not yet registered (for calls
// that make several handles all or nothing). Out of memory, from the allocator or from a
// throwing constructor, is OUT_OF_MEMORY naming the kind; nothing stays allocated.
template <typename T, typename... Args>
core::Result new_handle_object(core::Allocator& allocator, const core::Context* context, const HandleKind& kind,
                               core::Owned<T>* out, Args&&... args) {
    void* memory = allocator.allocate_bytes(sizeof(T), alignof(T));
    if (!memory)
        return core::fail(context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "the allocate callback returned NULL for the %s (%zu bytes)", kind.type_name, sizeof(T));
    T* object = nullptr;
    try {
        object = new (memory) T(std::forward<Args>(args)...);
    } catch (const std::bad_alloc&) {
        allocator.free_bytes(memory, sizeof(T));
        return core::fail(context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for the %s", kind.type_name);
    }
    *out = core::Owned<T>(object, core::OwnedDeleter{&allocator, sizeof(T)});
    return OPAL_OK;
}

// Registers an object made by new_handle_object as a live handle of `kind` owned by `owner`;
// the registry owns it from here until the kind's destroy function.
template <typename T>
T* publish_handle(core::Owned<T> object, const HandleKind& kind, const void* owner) {
    T* handle = object.release();
    register_handle(handle, kind, owner);
    return handle;
}

// The one way the C ABI hands out a handle: new_handle_object, then `init(T&)` finishes the
// object (returns OPAL_OK or the failure to report), then publish_handle and *out. On any
// failure, a thrown exception included, nothing stays allocated or registered and *out is
// untouched.
template <typename T, typename Init, typename... Args>
core::Result create_handle(core::Allocator& allocator, const core::Context* context, const HandleKind& kind,
                           const void* owner, T** out, Init&& init, Args&&... args) {
    core::Owned<T> object;
    OPAL_TRY(new_handle_object(allocator, context, kind, &object, std::forward<Args>(args)...));
    OPAL_TRY(init(*object));
    *out = publish_handle(std::move(object), kind, owner);
    return OPAL_OK;
}

// check_handle for the core's kinds.
core::Result check_context(opal_context context, const char* argument);
core::Result check_backend(opal_backend backend, const char* argument);

// The RHI device behind a backend handle (for the conformance runner and module code).
rhi::Device* device_of(opal_backend backend);
core::Context* context_of(opal_backend backend);

}  // namespace opal::capi
