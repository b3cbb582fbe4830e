#include "rhi/host_resources.h"

#include "core/context.h"
#include "core/structs.h"

#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <cstdio>

namespace opal::rhi {

namespace {

struct RoleStructs {
    uint32_t gl_type;
    const char* gl_name;
    uint32_t vulkan_type;
    const char* vulkan_name;
};

RoleStructs role_structs(BackendStruct role) {
    switch (role) {
    case BackendStruct::FrameTargets:
        return {OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, "opal_gl_frame_targets", OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS,
                "opal_vulkan_frame_targets"};
    case BackendStruct::HostBuffer:
        return {OPAL_STRUCTURE_TYPE_GL_BUFFER, "opal_gl_buffer", OPAL_STRUCTURE_TYPE_VULKAN_BUFFER, "opal_vulkan_buffer"};
    case BackendStruct::HostTexture:
        break;
    }
    return {OPAL_STRUCTURE_TYPE_GL_TEXTURE, "opal_gl_texture", OPAL_STRUCTURE_TYPE_VULKAN_TEXTURE, "opal_vulkan_texture"};
}

// find_backend_struct, returning the GL and the Vulkan struct found (at most one is set).
Result find_either(const core::Context& context, BackendKind kind, const void* next, const char* chain,
                   BackendStruct role, bool required_on_null, const void** gl, const void** vulkan) {
    const RoleStructs names = role_structs(role);
    const uint32_t allowed[2] = {names.gl_type, names.vulkan_type};
    const void* found[2] = {};
    OPAL_TRY(core::walk_chain(&context, next, chain, allowed, 2, found));
    if (found[0] && found[1])
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                          "%s chains both an %s and an %s; chain the backend's one only", chain, names.gl_name,
                          names.vulkan_name);
    if ((kind == BackendKind::GL && found[1]) || (kind == BackendKind::Vulkan && found[0]))
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND,
                          "%s chains an %s, but this is a %s backend (chain an %s)", chain,
                          found[0] ? names.gl_name : names.vulkan_name, kind == BackendKind::GL ? "GL" : "Vulkan",
                          kind == BackendKind::GL ? names.gl_name : names.vulkan_name);
    if (!found[0] && !found[1] && (kind != BackendKind::Null || required_on_null))
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s must chain the backend's %s", chain,
                          kind == BackendKind::Vulkan ? names.vulkan_name : names.gl_name);
    *gl = found[0];
    *vulkan = found[1];
    return OPAL_OK;
}

// Reads the backend struct chained to a host resource; its own `next` must be NULL.
template <typename T>
Result read_chained(const core::Context& context, const void* pointer, uint32_t type, const char* name,
                    T* out) {
    char argument[96], chain[96];
    std::snprintf(argument, sizeof(argument), "the chained %s", name);
    std::snprintf(chain, sizeof(chain), "%s.header.next", name);
    OPAL_TRY(core::read_struct(&context, pointer, type, sizeof(T), argument, out));
    return core::walk_chain(&context, out->header.next, chain, nullptr, 0, nullptr);
}

// The GL part of a host resource (opal_gl_buffer, opal_gl_texture): a non-zero name, reserved 0.
template <typename T>
Result read_gl_name(const core::Context& context, const void* pointer, uint32_t type, const char* name,
                    const char* what, const char* argument, uint64_t* handle) {
    T g;
    OPAL_TRY(read_chained(context, pointer, type, name, &g));
    if (g.name == 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: %s.name is 0; name the host's %s", argument, name, what);
    if (g.reserved != 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                          "%s: %s.reserved must be 0", argument, name);
    *handle = g.name;
    return OPAL_OK;
}

}  // namespace

Result read_host_buffer(const core::Context& context, BackendKind kind, const opal_host_buffer* buffer,
                        const char* argument, uint32_t usage, HostBufferDesc* out) {
    *out = HostBufferDesc{};
    opal_host_buffer b;
    OPAL_TRY(core::read_struct(&context, buffer, OPAL_STRUCTURE_TYPE_HOST_BUFFER, sizeof(opal_host_buffer), argument, &b));
    const void* gl = nullptr;
    const void* vulkan = nullptr;
    char chain[160];
    std::snprintf(chain, sizeof(chain), "%s->header.next", argument);
    OPAL_TRY(find_either(context, kind, b.header.next, chain, BackendStruct::HostBuffer, true, &gl, &vulkan));
    out->size = b.size;
    out->usage = usage;
    out->debug_name = argument;
    if (gl)
        return read_gl_name<opal_gl_buffer>(context, gl, OPAL_STRUCTURE_TYPE_GL_BUFFER, "opal_gl_buffer", "buffer",
                                            argument, &out->handle);
    opal_vulkan_buffer v;
    OPAL_TRY(read_chained(context, vulkan, OPAL_STRUCTURE_TYPE_VULKAN_BUFFER, "opal_vulkan_buffer", &v));
    if (!v.buffer)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: opal_vulkan_buffer.buffer must not be VK_NULL_HANDLE", argument);
    if (v.reserved != 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                          "%s: opal_vulkan_buffer.reserved must be 0", argument);
    if (kind == BackendKind::Vulkan && b.size == 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s->size is 0; a Vulkan buffer's size cannot be queried, so it must be given", argument);
    const struct {
        uint32_t rhi;
        VkBufferUsageFlags vk;
        const char* name;
    } needs[] = {{kBufferVertex, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, "VK_BUFFER_USAGE_VERTEX_BUFFER_BIT"},
                 {kBufferIndex, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, "VK_BUFFER_USAGE_INDEX_BUFFER_BIT"},
                 {kBufferStorage, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "VK_BUFFER_USAGE_STORAGE_BUFFER_BIT"}};
    for (const auto& need : needs)
        if ((usage & need.rhi) && !(v.usage & need.vk))
            return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_BUFFER_USAGE,
                              "%s: opal_vulkan_buffer.usage is 0x%x, without %s, which this use needs", argument,
                              unsigned(v.usage), need.name);
    out->handle = reinterpret_cast<uint64_t>(v.buffer);
    return OPAL_OK;
}

Result read_host_texture(const core::Context& context, BackendKind kind, const opal_host_texture* texture,
                         const char* argument, TextureType type, HostTextureDesc* out) {
    *out = HostTextureDesc{};
    opal_host_texture t;
    OPAL_TRY(core::read_struct(&context, texture, OPAL_STRUCTURE_TYPE_HOST_TEXTURE, sizeof(opal_host_texture), argument,
                               &t));
    char field[160];
    std::snprintf(field, sizeof(field), "%s->type", argument);
    OPAL_TRY(core::check_enum(&context, t.type, 2, field));
    const TextureType given = t.type == OPAL_HOST_TEXTURE_TYPE_3D ? TextureType::Texture3D : TextureType::Texture2D;
    if (given != type)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_TYPE,
                          "%s->type is %s, but this use samples a %s texture", argument,
                          given == TextureType::Texture3D ? "OPAL_HOST_TEXTURE_TYPE_3D" : "OPAL_HOST_TEXTURE_TYPE_2D",
                          type == TextureType::Texture3D ? "3D" : "2D");
    if (type == TextureType::Texture2D && t.depth > 1)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_DEPTH,
                          "%s->depth is %u; a 2D texture has depth 1 (or 0)", argument, t.depth);
    const void* gl = nullptr;
    const void* vulkan = nullptr;
    char chain[160];
    std::snprintf(chain, sizeof(chain), "%s->header.next", argument);
    OPAL_TRY(find_either(context, kind, t.header.next, chain, BackendStruct::HostTexture, true, &gl, &vulkan));
    out->type = type;
    out->width = t.width;
    out->height = t.height;
    out->depth = type == TextureType::Texture2D && kind != BackendKind::GL ? 1 : t.depth;
    out->debug_name = argument;
    if (kind != BackendKind::GL && (t.width == 0 || t.height == 0 || (type == TextureType::Texture3D && t.depth == 0)))
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s is %ux%ux%u texels; the size must be given on a %s backend", argument, t.width, t.height,
                          t.depth, kind == BackendKind::Vulkan ? "Vulkan" : "null");
    if (gl)
        return read_gl_name<opal_gl_texture>(context, gl, OPAL_STRUCTURE_TYPE_GL_TEXTURE, "opal_gl_texture", "texture",
                                             argument, &out->handle);
    opal_vulkan_texture v;
    OPAL_TRY(read_chained(context, vulkan, OPAL_STRUCTURE_TYPE_VULKAN_TEXTURE, "opal_vulkan_texture", &v));
    out->handle = reinterpret_cast<uint64_t>(v.image);
    out->view = reinterpret_cast<uint64_t>(v.view);
    out->vk_format = int32_t(v.format);
    out->vk_layout = int32_t(v.layout);
    if (kind == BackendKind::Null && !v.image)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "%s: opal_vulkan_texture.image must not be VK_NULL_HANDLE", argument);
    return OPAL_OK;
}

Result find_backend_struct(const core::Context& context, BackendKind kind, const void* next, const char* chain,
                           BackendStruct role, bool required_on_null, const void** out) {
    const void* gl = nullptr;
    const void* vulkan = nullptr;
    *out = nullptr;
    OPAL_TRY(find_either(context, kind, next, chain, role, required_on_null, &gl, &vulkan));
    *out = gl ? gl : vulkan;
    return OPAL_OK;
}

}  // namespace opal::rhi
