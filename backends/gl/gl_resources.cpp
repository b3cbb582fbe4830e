// Buffers, textures and samplers: creation with DSA, blocking transfers and accounting.
#include "backends/gl/gl_device.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace opal::backends::gl {
namespace {

uint32_t level_extent(uint32_t extent, uint32_t level) { return std::max(1u, extent >> level); }

uint32_t max_mip_levels(uint32_t largest) {
    uint32_t levels = 1;
    while (largest > 1) {
        largest >>= 1;
        ++levels;
    }
    return levels;
}

uint32_t layer_count(const rhi::TextureDesc& desc) { return desc.type == rhi::TextureType::Cube ? 6u : 1u; }

// Texels of one layer of mip `level` (all slices of a 3D level).
uint64_t level_texels(const rhi::TextureDesc& desc, uint32_t level) {
    uint64_t texels = uint64_t(level_extent(desc.width, level)) * level_extent(desc.height, level);
    if (desc.type == rhi::TextureType::Texture3D) texels *= level_extent(desc.depth, level);
    return texels;
}

// Bytes one mip level takes as read_texture returns it (one face of a cube level).
uint64_t readback_level_bytes(const rhi::TextureDesc& desc, uint32_t level) {
    return level_texels(desc, level) * rhi::readback_texel_bytes(desc.format);
}

uint64_t storage_bytes(const rhi::TextureDesc& desc) {
    uint64_t total = 0;
    for (uint32_t level = 0; level < desc.mip_levels; ++level)
        total += level_texels(desc, level) * layer_count(desc) * rhi::storage_texel_bytes(desc.format);
    return total;
}

GLenum texture_target(rhi::TextureType type) {
    switch (type) {
        case rhi::TextureType::Texture3D: return GL_TEXTURE_3D;
        case rhi::TextureType::Cube: return GL_TEXTURE_CUBE_MAP;
        case rhi::TextureType::Texture2D: break;
    }
    return GL_TEXTURE_2D;
}

GLint wrap_mode(rhi::AddressMode mode) {
    switch (mode) {
        case rhi::AddressMode::Repeat: return GL_REPEAT;
        case rhi::AddressMode::MirroredRepeat: return GL_MIRRORED_REPEAT;
        case rhi::AddressMode::ClampToEdge: break;
    }
    return GL_CLAMP_TO_EDGE;
}

GLint min_filter(rhi::Filter min, rhi::Filter mip) {
    if (min == rhi::Filter::Nearest) return mip == rhi::Filter::Nearest ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_LINEAR;
    return mip == rhi::Filter::Nearest ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR_MIPMAP_LINEAR;
}

// Colour formats a sampler3D (or sampler2D) reads as float: normalised, float and shared-
// exponent ones, each with the rhi::Format it matches (Undefined where none does). Integer,
// depth and stencil formats are not here (sampling them as float is undefined).
struct SampledFormat {
    GLenum internal_format;
    const char* name;
    rhi::Format format;
};
constexpr SampledFormat kSampledFormats[] = {
    {GL_R8, "GL_R8", rhi::Format::Undefined},
    {GL_R8_SNORM, "GL_R8_SNORM", rhi::Format::Undefined},
    {GL_R16, "GL_R16", rhi::Format::Undefined},
    {GL_R16_SNORM, "GL_R16_SNORM", rhi::Format::Undefined},
    {GL_RG8, "GL_RG8", rhi::Format::Undefined},
    {GL_RG8_SNORM, "GL_RG8_SNORM", rhi::Format::Undefined},
    {GL_RG16, "GL_RG16", rhi::Format::Undefined},
    {GL_RG16_SNORM, "GL_RG16_SNORM", rhi::Format::Undefined},
    {GL_RGB8, "GL_RGB8", rhi::Format::Undefined},
    {GL_RGB8_SNORM, "GL_RGB8_SNORM", rhi::Format::Undefined},
    {GL_RGB16, "GL_RGB16", rhi::Format::Undefined},
    {GL_RGB16_SNORM, "GL_RGB16_SNORM", rhi::Format::Undefined},
    {GL_SRGB8, "GL_SRGB8", rhi::Format::Undefined},
    {GL_RGBA8, "GL_RGBA8", rhi::Format::RGBA8Unorm},
    {GL_RGBA8_SNORM, "GL_RGBA8_SNORM", rhi::Format::Undefined},
    {GL_SRGB8_ALPHA8, "GL_SRGB8_ALPHA8", rhi::Format::RGBA8Srgb},
    {GL_RGBA16, "GL_RGBA16", rhi::Format::Undefined},
    {GL_RGBA16_SNORM, "GL_RGBA16_SNORM", rhi::Format::Undefined},
    {GL_RGB10_A2, "GL_RGB10_A2", rhi::Format::Undefined},
    {GL_R11F_G11F_B10F, "GL_R11F_G11F_B10F", rhi::Format::Undefined},
    {GL_RGB9_E5, "GL_RGB9_E5", rhi::Format::Undefined},
    {GL_R16F, "GL_R16F", rhi::Format::Undefined},
    {GL_RG16F, "GL_RG16F", rhi::Format::Undefined},
    {GL_RGB16F, "GL_RGB16F", rhi::Format::Undefined},
    {GL_RGBA16F, "GL_RGBA16F", rhi::Format::RGBA16Float},
    {GL_R32F, "GL_R32F", rhi::Format::R32Float},
    {GL_RG32F, "GL_RG32F", rhi::Format::Undefined},
    {GL_RGB32F, "GL_RGB32F", rhi::Format::Undefined},
    {GL_RGBA32F, "GL_RGBA32F", rhi::Format::RGBA32Float},
};

const SampledFormat* sampled_format(GLenum internal_format) {
    for (const SampledFormat& entry : kSampledFormats)
        if (entry.internal_format == internal_format) return &entry;
    return nullptr;
}

const char* internal_format_label(GLenum internal_format) {
    if (const SampledFormat* entry = sampled_format(internal_format)) return entry->name;
    switch (internal_format) {
        case GL_R8UI: return "GL_R8UI";
        case GL_R8I: return "GL_R8I";
        case GL_R16UI: return "GL_R16UI";
        case GL_R16I: return "GL_R16I";
        case GL_R32UI: return "GL_R32UI";
        case GL_R32I: return "GL_R32I";
        case GL_RGBA8UI: return "GL_RGBA8UI";
        case GL_RGBA16UI: return "GL_RGBA16UI";
        case GL_RGBA32UI: return "GL_RGBA32UI";
        case GL_RGBA32I: return "GL_RGBA32I";
        default: return gl_internal_format_name(internal_format);
    }
}

const char* texture_target_name(GLint target) {
    switch (target) {
        case GL_TEXTURE_1D: return "GL_TEXTURE_1D";
        case GL_TEXTURE_1D_ARRAY: return "GL_TEXTURE_1D_ARRAY";
        case GL_TEXTURE_2D: return "GL_TEXTURE_2D";
        case GL_TEXTURE_2D_ARRAY: return "GL_TEXTURE_2D_ARRAY";
        case GL_TEXTURE_2D_MULTISAMPLE: return "GL_TEXTURE_2D_MULTISAMPLE";
        case GL_TEXTURE_2D_MULTISAMPLE_ARRAY: return "GL_TEXTURE_2D_MULTISAMPLE_ARRAY";
        case GL_TEXTURE_3D: return "GL_TEXTURE_3D";
        case GL_TEXTURE_CUBE_MAP: return "GL_TEXTURE_CUBE_MAP";
        case GL_TEXTURE_CUBE_MAP_ARRAY: return "GL_TEXTURE_CUBE_MAP_ARRAY";
        case GL_TEXTURE_RECTANGLE: return "GL_TEXTURE_RECTANGLE";
        case GL_TEXTURE_BUFFER: return "GL_TEXTURE_BUFFER";
        default: return "an unknown target";
    }
}

}  // namespace

// ---- object lifetimes -------------------------------------------------------------------------

GlBuffer::GlBuffer(GlDevice& device, const rhi::BufferDesc& desc, GLuint name, bool host)
    : rhi::Buffer(desc, host), device_(device), name_(name) {
    desc_.debug_name = nullptr;  // the caller's string is not kept
    if (!host_buffer_) device_.account_buffer(desc_.size, true);
}

GlBuffer::~GlBuffer() {
    if (host_buffer_) return;  // the host's
    device_.gl().DeleteBuffers(1, &name_);
    device_.account_buffer(desc_.size, false);
}

GlTexture::GlTexture(GlDevice& device, const rhi::TextureDesc& desc, const GlFormat& format, GLuint name,
                     bool host_target, uint64_t bytes, bool host_texture)
    : rhi::Texture(desc, host_target, host_texture), device_(device), format_(format), name_(name), bytes_(bytes) {
    desc_.debug_name = nullptr;
    if (!host_target_) device_.account_texture(bytes_, true);
}

GlTexture::~GlTexture() {
    // Framebuffers keep deleted textures alive and GL reuses names, so cached framebuffers that
    // name this texture must go with it.
    device_.forget_texture(name_);
    if (view_) device_.gl().DeleteTextures(1, &view_);
    if (host_target_) return;
    device_.gl().DeleteTextures(1, &name_);
    device_.account_texture(bytes_, false);
}

GLuint GlTexture::sampling_name() {
    if (host_texture_) return name_;
    if (!host_target_ || view_) return view_ ? view_ : name_;
    const GlFunctions& gl = device_.gl();
    GLint immutable = GL_FALSE;
    gl.GetTextureParameteriv(name_, GL_TEXTURE_IMMUTABLE_FORMAT, &immutable);
    if (immutable != GL_TRUE) return name_;
    gl.GenTextures(1, &view_);  // glTextureView needs a name that was never bound
    gl.TextureView(view_, GL_TEXTURE_2D, name_, format_.internal_format, 0, 1, 0, 1);
    return view_;
}

GLenum GlTexture::target() const { return texture_target(desc_.type); }

GlSampler::GlSampler(GlDevice& device, const rhi::SamplerDesc& desc, GLuint name)
    : rhi::Sampler(desc), device_(device), name_(name) {}

GlSampler::~GlSampler() { device_.gl().DeleteSamplers(1, &name_); }

// ---- creation ---------------------------------------------------------------------------------

Result GlDevice::create_buffer(const rhi::BufferDesc& desc, const void* initial_data, Owned<rhi::Buffer>* out) {
    if (!out)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "create_buffer: out must not be NULL");
    *out = nullptr;
    if (desc.size == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "create_buffer: buffer '%s' has size 0", desc.debug_name ? desc.debug_name : "unnamed");
    if (desc.size > uint64_t(PTRDIFF_MAX))
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "create_buffer: %llu bytes exceed what GL can address", (unsigned long long)desc.size);
    drain_host_errors();
    GLuint name = 0;
    gl_.CreateBuffers(1, &name);
    // DYNAMIC_STORAGE allows glNamedBufferSubData (write_buffer, update_buffer) on immutable storage.
    gl_.NamedBufferStorage(name, static_cast<GLsizeiptr>(desc.size), initial_data, GL_DYNAMIC_STORAGE_BIT);
    label(GL_BUFFER, name, desc.debug_name);
    if (Result result = check_errors("glNamedBufferStorage (create_buffer)"); result != OPAL_OK) {
        gl_.DeleteBuffers(1, &name);
        return result;
    }
    auto buffer = core::make_owned<GlBuffer>(context_.allocator(), *this, desc, name);
    if (!buffer) {
        gl_.DeleteBuffers(1, &name);
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for a buffer object");
    }
    *out = core::owned_cast<rhi::Buffer>(std::move(buffer));
    return OPAL_OK;
}

bool GlDevice::buffer_object_size(GLuint name, uint64_t* size) {
    *size = 0;
    if (name == 0 || !gl_.IsBuffer(name)) return false;
    // glIsBuffer is false for a name glGenBuffers made but nothing bound yet (no object behind
    // it), so the query below cannot raise an error (and the host's error flags stay its own).
    GLint64 bytes = -1;
    gl_.GetNamedBufferParameteri64v(name, GL_BUFFER_SIZE, &bytes);
    if (bytes < 0) return false;
    *size = uint64_t(bytes);
    return true;
}

Result GlDevice::import_buffer(const rhi::HostBufferDesc& desc, Owned<rhi::Buffer>* out) {
    *out = nullptr;
    const char* what = desc.debug_name ? desc.debug_name : "host buffer";
    if (desc.handle == 0 || desc.handle > UINT32_MAX)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s: %llu is not a GL buffer name (1..2^32-1)", what, (unsigned long long)desc.handle);
    const GLuint name = static_cast<GLuint>(desc.handle);
    drain_host_errors();
    uint64_t actual = 0;
    if (!buffer_object_size(name, &actual))
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s: GL name %u is not a buffer object on the current context (deleted, never bound, or "
                          "of another share group)", what, name);
    if (desc.size > actual)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_BUFFER_TOO_SMALL,
                          "%s: %llu bytes were promised but GL buffer %u holds %llu", what,
                          (unsigned long long)desc.size, name, (unsigned long long)actual);
    if (actual == 0)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "%s: GL buffer %u has no storage", what, name);
    rhi::BufferDesc wrapped;
    wrapped.size = desc.size ? desc.size : actual;
    wrapped.usage = desc.usage;
    auto buffer = core::make_owned<GlBuffer>(context_.allocator(), *this, wrapped, name, true);
    if (!buffer)
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for a host buffer wrapper");
    *out = core::owned_cast<rhi::Buffer>(std::move(buffer));
    return OPAL_OK;
}

bool GlDevice::inspect_host_texture(GLuint name, GLenum target, HostTextureLevel* level, uint32_t* id, char* why,
                                    size_t why_size) {
    *level = HostTextureLevel{};
    *id = OPAL_MESSAGE_INVALID_HANDLE;
    // glIsTexture is false for name 0, for deleted names and for names glGenTextures made but
    // nothing bound yet: after it, the queries below cannot raise errors on the host's context.
    if (name == 0 || gl_.IsTexture(name) != GL_TRUE) {
        std::snprintf(why, why_size, "is not a texture on the current context (deleted, never bound, or of another "
                      "share group)");
        return false;
    }
    GLint actual_target = 0;
    gl_.GetTextureParameteriv(name, GL_TEXTURE_TARGET, &actual_target);
    if (static_cast<GLenum>(actual_target) != target) {
        *id = OPAL_MESSAGE_HOST_TEXTURE_TYPE;
        std::snprintf(why, why_size, "is a %s texture; a %s texture is needed", texture_target_name(actual_target),
                      texture_target_name(GLint(target)));
        return false;
    }
    GLint internal_format = 0;
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_WIDTH, &level->width);
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_HEIGHT, &level->height);
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_DEPTH, &level->depth);
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_INTERNAL_FORMAT, &internal_format);
    level->internal_format = static_cast<GLenum>(internal_format);
    if (level->width <= 0 || level->height <= 0 || level->depth <= 0) {
        *id = OPAL_MESSAGE_ZERO_SIZE;
        std::snprintf(why, why_size, "has no level 0 image (its size is %dx%dx%d)", level->width, level->height,
                      level->depth);
        return false;
    }
    if (!sampled_format(level->internal_format)) {
        *id = OPAL_MESSAGE_UNSUPPORTED_FORMAT;
        std::snprintf(why, why_size, "has internal format %s (0x%04X), which Opal cannot sample as float (a "
                      "normalised or float colour format is needed; integer, depth and stencil formats are refused)",
                      internal_format_label(level->internal_format), static_cast<unsigned>(internal_format));
        return false;
    }
    *id = OPAL_MESSAGE_HOST_TEXTURE_BASE_LEVEL;
    GLint base_level = 0, immutable = GL_FALSE, max_level = 0;
    gl_.GetTextureParameteriv(name, GL_TEXTURE_BASE_LEVEL, &base_level);
    if (base_level != 0) {
        std::snprintf(why, why_size, "has GL_TEXTURE_BASE_LEVEL %d; Opal samples from level 0, so it must be 0",
                      base_level);
        return false;
    }
    // Opal's samplers filter between mips, so the texture must be mipmap complete: immutable
    // storage always is (its levels are clamped to those it has); a mutable texture needs
    // GL_TEXTURE_MAX_LEVEL 0 or every level down to its last, of the same internal format.
    gl_.GetTextureParameteriv(name, GL_TEXTURE_IMMUTABLE_FORMAT, &immutable);
    if (immutable == GL_TRUE) return true;
    gl_.GetTextureParameteriv(name, GL_TEXTURE_MAX_LEVEL, &max_level);
    const bool is_3d = target == GL_TEXTURE_3D;
    const uint32_t largest = std::max({uint32_t(level->width), uint32_t(level->height), is_3d ? uint32_t(level->depth) : 1u});
    const GLint last = std::min<GLint>(max_level, GLint(max_mip_levels(largest)) - 1);
    for (GLint l = 1; l <= last; ++l) {
        GLint w = 0, h = 0, d = 0, f = 0;
        gl_.GetTextureLevelParameteriv(name, l, GL_TEXTURE_WIDTH, &w);
        gl_.GetTextureLevelParameteriv(name, l, GL_TEXTURE_HEIGHT, &h);
        gl_.GetTextureLevelParameteriv(name, l, GL_TEXTURE_DEPTH, &d);
        gl_.GetTextureLevelParameteriv(name, l, GL_TEXTURE_INTERNAL_FORMAT, &f);
        const GLint ew = GLint(level_extent(uint32_t(level->width), uint32_t(l)));
        const GLint eh = GLint(level_extent(uint32_t(level->height), uint32_t(l)));
        const GLint ed = is_3d ? GLint(level_extent(uint32_t(level->depth), uint32_t(l))) : 1;
        if (w != ew || h != eh || d != ed || static_cast<GLenum>(f) != level->internal_format) {
            *id = OPAL_MESSAGE_HOST_TEXTURE_INCOMPLETE;
            std::snprintf(why, why_size, "is a mutable texture that is not mipmap complete: level %d is %dx%dx%d (%s), "
                          "%dx%dx%d (%s) is needed (set GL_TEXTURE_MAX_LEVEL to 0, define every level, or use "
                          "glTextureStorage3D)",
                          l, w, h, d, internal_format_label(static_cast<GLenum>(f)), ew, eh, ed,
                          internal_format_label(level->internal_format));
            return false;
        }
    }
    return true;
}

Result GlDevice::import_texture(const rhi::HostTextureDesc& desc, Owned<rhi::Texture>* out) {
    *out = nullptr;
    const core::Context* ctx = &context_;
    const char* what = desc.debug_name ? desc.debug_name : "host texture";
    if (desc.handle == 0 || desc.handle > UINT32_MAX)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s: %llu is not a GL texture name (1..2^32-1)", what, (unsigned long long)desc.handle);
    if (desc.view != 0 || desc.vk_format != 0 || desc.vk_layout != 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: a GL texture takes no Vulkan view, format or layout (they must be 0)", what);
    if (desc.type != rhi::TextureType::Texture2D && desc.type != rhi::TextureType::Texture3D)
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "%s: only 2D and 3D host textures can be imported", what);
    const GLuint name = static_cast<GLuint>(desc.handle);
    drain_host_errors();
    HostTextureLevel level;
    uint32_t id = OPAL_MESSAGE_NONE;
    char why[320];
    if (!inspect_host_texture(name, texture_target(desc.type), &level, &id, why, sizeof(why))) {
        OPAL_TRY(check_errors("import_texture"));
        const bool format = id == OPAL_MESSAGE_UNSUPPORTED_FORMAT;
        return core::fail(ctx, format ? OPAL_ERROR_UNSUPPORTED : OPAL_ERROR_INVALID_ARGUMENT, id, "%s: GL texture %u %s",
                          what, name, why);
    }
    OPAL_TRY(check_errors("glGetTextureLevelParameteriv (import_texture)"));
    const uint32_t given[3] = {desc.width, desc.height, desc.depth};
    const GLint found[3] = {level.width, level.height, level.depth};
    for (int k = 0; k < 3; ++k)
        if (given[k] != 0 && given[k] != uint32_t(found[k]))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_SIZE,
                              "%s: %ux%ux%u was given (desc->width, height, depth) but GL texture %u is %dx%dx%d at "
                              "level 0 (0 = as queried)", what,
                              desc.width, desc.height, desc.depth, name, level.width, level.height, level.depth);
    rhi::TextureDesc wrapped;
    wrapped.type = desc.type;
    wrapped.format = sampled_format(level.internal_format)->format;
    wrapped.width = uint32_t(level.width);
    wrapped.height = uint32_t(level.height);
    wrapped.depth = uint32_t(level.depth);
    wrapped.usage = rhi::kTextureSampled;
    GlFormat format;
    format.internal_format = level.internal_format;
    auto texture = core::make_owned<GlTexture>(context_.allocator(), *this, wrapped, format, name, true, 0u, true);
    if (!texture)
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for a host texture wrapper");
    *out = core::owned_cast<rhi::Texture>(std::move(texture));
    return OPAL_OK;
}

Result GlDevice::create_texture(const rhi::TextureDesc& desc, const rhi::TextureData* initial_data,
                                Owned<rhi::Texture>* out) {
    const core::Context* ctx = &context_;
    if (!out)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "create_texture: out must not be NULL");
    *out = nullptr;
    const char* what = desc.debug_name ? desc.debug_name : "unnamed";
    GlFormat format;
    if (static_cast<uint32_t>(desc.type) > static_cast<uint32_t>(rhi::TextureType::Cube))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "create_texture '%s': type %u is not a TextureType", what, static_cast<uint32_t>(desc.type));
    if (!gl_format(desc.format, &format))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': format %u is not a texture format", what, static_cast<uint32_t>(desc.format));
    const bool is_3d = desc.type == rhi::TextureType::Texture3D, is_cube = desc.type == rhi::TextureType::Cube;
    const bool depth = rhi::is_depth_format(desc.format);
    if (desc.width == 0 || desc.height == 0 || desc.depth == 0 || desc.mip_levels == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "create_texture '%s': %ux%ux%u with %u mip levels; every extent and the level count must be > 0",
                          what, desc.width, desc.height, desc.depth, desc.mip_levels);
    if (!is_3d && desc.depth != 1)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "create_texture '%s': depth is %u; only 3D textures have depth > 1", what, desc.depth);
    if (is_cube && desc.width != desc.height)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "create_texture '%s': cube faces must be square, got %ux%u", what, desc.width, desc.height);
    const uint32_t largest = std::max({desc.width, desc.height, is_3d ? desc.depth : 1u});
    if (desc.mip_levels > max_mip_levels(largest))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "create_texture '%s': %u mip levels, but a %u-texel side has at most %u", what,
                          desc.mip_levels, largest, max_mip_levels(largest));
    const GLint limit = is_3d ? limits_.max_3d_texture_size : is_cube ? limits_.max_cube_size : limits_.max_texture_size;
    if (largest > static_cast<uint32_t>(limit))
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "create_texture '%s': side %u exceeds this GL implementation's limit of %d", what, largest, limit);
    if (depth && is_3d)
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': GL has no 3D depth textures (%s)", what, rhi::format_name(desc.format));
    if (depth && (desc.usage & rhi::kTextureColorTarget))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': %s cannot be a colour target", what, rhi::format_name(desc.format));
    if (depth && (desc.usage & rhi::kTextureGenerateMips))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': %s cannot have generated mips (colour formats only)", what,
                          rhi::format_name(desc.format));
    if (!depth && (desc.usage & rhi::kTextureDepthTarget))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': %s cannot be a depth target", what, rhi::format_name(desc.format));
    if ((desc.usage & rhi::kTextureStorage) && format.image_format == 0)
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "create_texture '%s': %s cannot be a storage image on GL", what, rhi::format_name(desc.format));
    const bool has_data = initial_data && initial_data->data;
    if (has_data) {
        if (depth)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "create_texture '%s': depth textures take no initial data", what);
        const uint64_t expected = readback_level_bytes(desc, 0) * layer_count(desc);
        if (initial_data->size != expected)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "create_texture '%s': initial data is %zu bytes; mip 0 of every layer is %llu bytes", what,
                              initial_data->size, (unsigned long long)expected);
    }

    drain_host_errors();
    const GLenum target = texture_target(desc.type);
    GLuint name = 0;
    gl_.CreateTextures(target, 1, &name);
    const GLsizei levels = static_cast<GLsizei>(desc.mip_levels);
    const GLsizei width = static_cast<GLsizei>(desc.width), height = static_cast<GLsizei>(desc.height);
    if (is_3d)
        gl_.TextureStorage3D(name, levels, format.internal_format, width, height, static_cast<GLsizei>(desc.depth));
    else
        gl_.TextureStorage2D(name, levels, format.internal_format, width, height);  // cube: all six faces
    label(GL_TEXTURE, name, desc.debug_name);
    if (has_data) {
        prepare_pixel_transfer();
        if (target == GL_TEXTURE_2D)
            gl_.TextureSubImage2D(name, 0, 0, 0, width, height, format.transfer_format, format.transfer_type,
                                  initial_data->data);
        else  // 3D slices, or the six cube faces as layers +X, -X, +Y, -Y, +Z, -Z (zoffset = face)
            gl_.TextureSubImage3D(name, 0, 0, 0, 0, width, height, is_3d ? static_cast<GLsizei>(desc.depth) : 6,
                                  format.transfer_format, format.transfer_type, initial_data->data);
    }
    if (Result result = check_errors(has_data ? "glTextureSubImage (create_texture upload)" : "glTextureStorage (create_texture)");
        result != OPAL_OK) {
        gl_.DeleteTextures(1, &name);
        return result;
    }
    auto texture = core::make_owned<GlTexture>(context_.allocator(), *this, desc, format, name, false, storage_bytes(desc));
    if (!texture) {
        gl_.DeleteTextures(1, &name);
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory for a texture object");
    }
    *out = core::owned_cast<rhi::Texture>(std::move(texture));
    return OPAL_OK;
}

Result GlDevice::create_sampler(const rhi::SamplerDesc& desc, Owned<rhi::Sampler>* out) {
    const core::Context* ctx = &context_;
    if (!out)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "create_sampler: out must not be NULL");
    *out = nullptr;
    const uint32_t filters[] = {uint32_t(desc.min_filter), uint32_t(desc.mag_filter), uint32_t(desc.mip_filter)};
    const uint32_t modes[] = {uint32_t(desc.address_u), uint32_t(desc.address_v), uint32_t(desc.address_w)};
    for (uint32_t value : filters)
        if (value > uint32_t(rhi::Filter::Linear))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                              "create_sampler: filter %u is not a Filter", value);
    for (uint32_t value : modes)
        if (value > uint32_t(rhi::AddressMode::MirroredRepeat))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                              "create_sampler: address mode %u is not an AddressMode", value);
    drain_host_errors();
    GLuint name = 0;
    gl_.CreateSamplers(1, &name);
    gl_.SamplerParameteri(name, GL_TEXTURE_MIN_FILTER, min_filter(desc.min_filter, desc.mip_filter));
    gl_.SamplerParameteri(name, GL_TEXTURE_MAG_FILTER, desc.mag_filter == rhi::Filter::Nearest ? GL_NEAREST : GL_LINEAR);
    gl_.SamplerParameteri(name, GL_TEXTURE_WRAP_S, wrap_mode(desc.address_u));
    gl_.SamplerParameteri(name, GL_TEXTURE_WRAP_T, wrap_mode(desc.address_v));
    gl_.SamplerParameteri(name, GL_TEXTURE_WRAP_R, wrap_mode(desc.address_w));
    // Sampler state overrides the texture's, so a host depth texture set up for shadow
    // comparisons still samples raw depth here.
    gl_.SamplerParameteri(name, GL_TEXTURE_COMPARE_MODE, GL_NONE);
    if (Result result = check_errors("glSamplerParameteri (create_sampler)"); result != OPAL_OK) {
        gl_.DeleteSamplers(1, &name);
        return result;
    }
    auto sampler = core::make_owned<GlSampler>(context_.allocator(), *this, desc, name);
    if (!sampler) {
        gl_.DeleteSamplers(1, &name);
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory for a sampler object");
    }
    *out = core::owned_cast<rhi::Sampler>(std::move(sampler));
    return OPAL_OK;
}

// ---- blocking transfers -----------------------------------------------------------------------

static Result check_range(const core::Context* ctx, const char* function, const rhi::Buffer& buffer, uint64_t offset,
                          uint64_t size, const void* data) {
    if (size > 0 && !data)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "%s: data must not be NULL", function);
    const uint64_t capacity = buffer.desc().size;
    if (offset > capacity || size > capacity - offset)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: bytes [%llu, %llu) lie outside the %llu-byte buffer", function, (unsigned long long)offset,
                          (unsigned long long)(offset + size), (unsigned long long)capacity);
    return OPAL_OK;
}

Result GlDevice::write_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint64_t size) {
    if (buffer.is_host_buffer())
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "write_buffer: the buffer belongs to the host; Opal never writes host buffers");
    OPAL_TRY(check_range(&context_, "write_buffer", buffer, offset, size, data));
    if (size == 0) return OPAL_OK;
    drain_host_errors();
    // GL orders this after every command already issued that uses the buffer.
    gl_.NamedBufferSubData(static_cast<GlBuffer&>(buffer).name(), static_cast<GLintptr>(offset),
                           static_cast<GLsizeiptr>(size), data);
    return check_errors("glNamedBufferSubData (write_buffer)");
}

Result GlDevice::read_buffer(rhi::Buffer& buffer, uint64_t offset, void* data, uint64_t size) {
    OPAL_TRY(check_range(&context_, "read_buffer", buffer, offset, size, data));
    if (size == 0) return OPAL_OK;
    drain_host_errors();
    uint64_t actual = 0;
    if (buffer.is_host_buffer() &&
        (!buffer_object_size(static_cast<GlBuffer&>(buffer).name(), &actual) || actual < offset + size))
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INVALID_HANDLE,
                          "read_buffer: the host's GL buffer is gone or smaller than %llu bytes now",
                          (unsigned long long)(offset + size));
    // Shader writes reach buffer reads only after a barrier; dispatches issue one, but a
    // fragment shader's storage writes may still be pending.
    gl_.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    gl_.GetNamedBufferSubData(static_cast<GlBuffer&>(buffer).name(), static_cast<GLintptr>(offset),
                              static_cast<GLsizeiptr>(size), data);
    return check_errors("glGetNamedBufferSubData (read_buffer)");
}

Result GlDevice::read_texture(rhi::Texture& texture, uint32_t mip_level, uint32_t layer, void* data, size_t size) {
    const core::Context* ctx = &context_;
    auto& gl_texture = static_cast<GlTexture&>(texture);
    const rhi::TextureDesc& desc = texture.desc();
    if (!data)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "read_texture: data must not be NULL");
    if (texture.is_host_texture())
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "read_texture: the texture is the host's (import_texture); the host reads it itself");
    if (mip_level >= desc.mip_levels)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: mip level %u of a texture with %u levels", mip_level, desc.mip_levels);
    if (layer >= layer_count(desc))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: layer %u of a texture with %u layers (a 3D level is read whole as layer 0)",
                          layer, layer_count(desc));
    const uint64_t expected = readback_level_bytes(desc, mip_level);
    if (size != expected)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "read_texture: size is %zu bytes; mip %u is exactly %llu bytes", size, mip_level,
                          (unsigned long long)expected);
    if (size > size_t(INT32_MAX))
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "read_texture: %zu bytes exceed what one GL readback can return", size);
    drain_host_errors();
    prepare_pixel_transfer();
    // Storage-image writes become visible to texture reads only after this barrier.
    gl_.MemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    const GlFormat& format = gl_texture.format();
    const GLsizei buffer_size = static_cast<GLsizei>(size);
    if (desc.type == rhi::TextureType::Cube) {
        const GLsizei extent = static_cast<GLsizei>(level_extent(desc.width, mip_level));
        gl_.GetTextureSubImage(gl_texture.name(), static_cast<GLint>(mip_level), 0, 0, static_cast<GLint>(layer), extent,
                               extent, 1, format.transfer_format, format.transfer_type, buffer_size, data);
        return check_errors("glGetTextureSubImage (read_texture)");
    }
    gl_.GetTextureImage(gl_texture.name(), static_cast<GLint>(mip_level), format.transfer_format, format.transfer_type,
                        buffer_size, data);
    return check_errors("glGetTextureImage (read_texture)");
}

}  // namespace opal::backends::gl
