// The C ABI's host resources (opal.h, host resources): an opal_host_buffer or opal_host_texture
// with its backend's struct chained, read into the RHI's HostBufferDesc / HostTextureDesc for
// Device::import_buffer / import_texture, which check the rest. One reader for every module that
// takes host resources, so each validates them alike and names the same fields.
#pragma once

#include "rhi/rhi.h"

namespace opal::rhi {

// The backend-specific structs of the C ABI, one per backend for each role.
enum class BackendStruct : uint32_t {
    FrameTargets,  // opal_gl_frame_targets / opal_vulkan_frame_targets (opal_frame_desc.header.next)
    HostBuffer,    // opal_gl_buffer / opal_vulkan_buffer (opal_host_buffer.header.next)
    HostTexture,   // opal_gl_texture / opal_vulkan_texture (opal_host_texture.header.next)
};

// Finds the struct of `role` for a backend of `kind` in the chain `next` (named `chain` in
// messages): exactly one, this backend's; the other backend's struct is WRONG_BACKEND, both
// at once or anything else UNKNOWN_CHAINED_STRUCT, none NULL_ARGUMENT. The null backend takes
// either (and none unless `required_on_null`). `*out` receives the struct found or NULL. The
// one place that knows every backend's struct, so that backends know only their own.
Result find_backend_struct(const core::Context& context, BackendKind kind, const void* next, const char* chain,
                           BackendStruct role, bool required_on_null, const void** out);

// `argument` names the struct in messages ("desc->texture"). `usage`: the kBufferVertex /
// kBufferIndex / kBufferStorage bits the module binds the buffer with (a Vulkan buffer's
// declared usage must include them). The desc's debug_name points into `argument`'s storage,
// which must outlive the import.
Result read_host_buffer(const core::Context& context, BackendKind kind, const opal_host_buffer* buffer,
                        const char* argument, uint32_t usage, HostBufferDesc* out);
// `type`: what the module samples (a texture of another opal_host_texture.type is refused).
Result read_host_texture(const core::Context& context, BackendKind kind, const opal_host_texture* texture,
                         const char* argument, TextureType type, HostTextureDesc* out);

}  // namespace opal::rhi
