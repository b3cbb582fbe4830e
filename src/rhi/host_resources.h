// The C ABI's host resources (opal.h, host resources): an opal_host_buffer or opal_host_texture
// with its backend's struct chained, read into the RHI's HostBufferDesc / HostTextureDesc for
// Device::import_buffer / import_texture, which check the rest. One reader for every module that
// takes host resources, so each validates them alike and names the same fields.
#pragma once

#include "rhi/rhi.h"

namespace opal::rhi {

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
