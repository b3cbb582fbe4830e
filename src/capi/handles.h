// What the C ABI's opaque handles point to, and the registry that tells live handles from
// stale or foreign pointers before anything is dereferenced.
#pragma once

#include "core/context.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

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

enum class HandleKind : uint32_t { Context, Backend, PrtLighting, PrtAsset, ParticleRenderer, ParticleSystem, Count };

// The C type name of a kind's handles ("opal_prt_lighting").
const char* handle_kind_name(HandleKind kind);

// Every live handle is registered with its kind and its owner: the context (backends, assets,
// particle systems) or the backend (objects holding GPU resources) it was created from, or
// NULL for contexts. Owners refuse to be destroyed while they own live handles, and say which.
void register_handle(const void* handle, HandleKind kind, const void* owner);
void unregister_handle(const void* handle);
// True when `handle` is a live handle of `kind` (never dereferences it).
bool is_live(const void* handle, HandleKind kind);
// The number of live handles `owner` owns; `description` (when not NULL) receives them by
// kind, e.g. "2 opal_prt_lighting, 1 opal_particle_renderer".
uint32_t count_owned(const void* owner, char* description, size_t description_size);

// Validates a handle argument: NULL → NULL_ARGUMENT, unknown or destroyed → INVALID_HANDLE.
core::Result check_context(opal_context context, const char* argument);
core::Result check_backend(opal_backend backend, const char* argument);

// The RHI device behind a backend handle (for the conformance runner and module code).
rhi::Device* device_of(opal_backend backend);
core::Context* context_of(opal_backend backend);

}  // namespace opal::capi
