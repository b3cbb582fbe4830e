// Frames in the host's targets and the framebuffers Opal attaches them to.
#include "backends/gl/gl_device.h"

#include "core/structs.h"
#include "rhi/host_resources.h"

#include <cstring>
#include <new>

namespace opal::backends::gl {
namespace {

const char* kTargetsArgument = "frame->header.next (opal_gl_frame_targets)";

// The first field of every version of opal_gl_frame_targets is its header; the first release
// has all of today's fields.
constexpr size_t kTargetsMinSize = sizeof(opal_gl_frame_targets);

const char* target_name(GLint target) {
    switch (target) {
        case GL_TEXTURE_1D: return "GL_TEXTURE_1D";
        case GL_TEXTURE_2D: return "GL_TEXTURE_2D";
        case GL_TEXTURE_3D: return "GL_TEXTURE_3D";
        case GL_TEXTURE_CUBE_MAP: return "GL_TEXTURE_CUBE_MAP";
        case GL_TEXTURE_2D_ARRAY: return "GL_TEXTURE_2D_ARRAY";
        case GL_TEXTURE_2D_MULTISAMPLE: return "GL_TEXTURE_2D_MULTISAMPLE";
        case GL_TEXTURE_RECTANGLE: return "GL_TEXTURE_RECTANGLE";
        case GL_TEXTURE_BUFFER: return "GL_TEXTURE_BUFFER";
        default: return "another target";
    }
}

const char* framebuffer_status_name(GLenum status) {
    switch (status) {
        case GL_FRAMEBUFFER_UNDEFINED: return "GL_FRAMEBUFFER_UNDEFINED";
        case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
        case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
        case GL_FRAMEBUFFER_UNSUPPORTED: return "GL_FRAMEBUFFER_UNSUPPORTED";
        case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE: return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
        case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS: return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
        default: return "an unknown status";
    }
}

}  // namespace

Result GlDevice::wrap_host_target(GLuint name, bool depth, uint32_t width, uint32_t height, const char* argument,
                                  Owned<rhi::Texture>* out) {
    const core::Context* ctx = &context_;
    // glIsTexture is false for names that were never created or bound, and for name 0.
    if (name == 0 || gl_.IsTexture(name) != GL_TRUE)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                          "%s->%s (%u) is not a GL texture name on the current context", kTargetsArgument, argument, name);
    GLint target = 0, texture_width = 0, texture_height = 0, internal_format = 0;
    gl_.GetTextureParameteriv(name, GL_TEXTURE_TARGET, &target);
    if (target != GL_TEXTURE_2D) {
        check_errors("glGetTextureParameteriv(GL_TEXTURE_TARGET)");
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_NOT_2D,
                          "%s->%s (%u) is a %s texture; host targets must be GL_TEXTURE_2D", kTargetsArgument, argument,
                          name, target_name(target));
    }
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_WIDTH, &texture_width);
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_HEIGHT, &texture_height);
    gl_.GetTextureLevelParameteriv(name, 0, GL_TEXTURE_INTERNAL_FORMAT, &internal_format);
    OPAL_TRY(check_errors("glGetTextureLevelParameteriv (host target)"));
    if (static_cast<uint32_t>(texture_width) != width || static_cast<uint32_t>(texture_height) != height)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH,
                          "%s: width x height is %ux%u but %s (%u) is %dx%d at mip 0", kTargetsArgument, width, height,
                          argument, name, texture_width, texture_height);
    rhi::Format format = rhi::Format::Undefined;
    const bool supported = depth ? host_depth_format(static_cast<GLenum>(internal_format), &format)
                                 : host_color_format(static_cast<GLenum>(internal_format), &format);
    if (!supported)
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "%s->%s (%u) has internal format %s (0x%04X), which is not a supported %s format (opal_gl.h "
                          "lists %s)",
                          kTargetsArgument, argument, name, gl_internal_format_name(static_cast<GLenum>(internal_format)),
                          static_cast<unsigned>(internal_format), depth ? "depth" : "colour",
                          depth ? "GL_DEPTH_COMPONENT16/24/32F, GL_DEPTH24_STENCIL8, GL_DEPTH32F_STENCIL8"
                                : "GL_RGBA8, GL_SRGB8_ALPHA8, GL_RGBA16F, GL_RGBA32F");
    GlFormat gl_fmt;
    gl_format(format, &gl_fmt);
    gl_fmt.internal_format = static_cast<GLenum>(internal_format);  // the texture's own, e.g. GL_DEPTH_COMPONENT24
    rhi::TextureDesc desc;
    desc.type = rhi::TextureType::Texture2D;
    desc.format = format;
    desc.width = width;
    desc.height = height;
    desc.usage = rhi::kTextureSampled | (depth ? rhi::kTextureDepthTarget : rhi::kTextureColorTarget);
    auto texture = core::make_owned<GlTexture>(context_.allocator(), *this, desc, gl_fmt, name, true, 0u);
    if (!texture)
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for a host target wrapper");
    *out = core::owned_cast<rhi::Texture>(std::move(texture));
    return OPAL_OK;
}

Result GlDevice::begin_frame(const opal_frame_desc& frame, rhi::Frame* out) {
    const core::Context* ctx = &context_;
    if (!out)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "begin_frame: out must not be NULL");
    *out = rhi::Frame{};
    if (in_frame_)
        return core::fail(ctx, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "begin_frame called while a frame is open; call end_frame first");
    const void* chained = nullptr;
    OPAL_TRY(rhi::find_backend_struct(*ctx, rhi::BackendKind::GL, frame.header.next, "frame->header.next",
                                      rhi::BackendStruct::FrameTargets, true, &chained));
    opal_gl_frame_targets targets;
    OPAL_TRY(core::read_struct(ctx, chained, OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, kTargetsMinSize, kTargetsArgument,
                               &targets));
    if (targets.width == 0 || targets.height == 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "%s: width x height is %ux%u; both must be > 0",
                          kTargetsArgument, targets.width, targets.height);
    drain_host_errors();
    Owned<rhi::Texture> color, depth;
    OPAL_TRY(wrap_host_target(targets.color_texture, false, targets.width, targets.height, "color_texture", &color));
    OPAL_TRY(wrap_host_target(targets.depth_texture, true, targets.width, targets.height, "depth_texture", &depth));
    frame_color_ = std::move(color);
    frame_depth_ = std::move(depth);
    frame_commands_.reset();
    in_frame_ = true;
    out->commands = &frame_commands_;
    out->targets.color = frame_color_.get();
    out->targets.depth = frame_depth_.get();
    out->targets.width = targets.width;
    out->targets.height = targets.height;
    return OPAL_OK;
}

Result GlDevice::end_frame() {
    if (!in_frame_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "end_frame called without begin_frame");
    in_frame_ = false;
    // The host may delete or recreate its textures before the next frame: unwrapping drops the
    // framebuffers that reference them.
    frame_color_.reset();
    frame_depth_.reset();
    const Result cleanup = check_errors("glDeleteFramebuffers (end_frame)");
    const Result recorded = frame_commands_.status();
    frame_commands_.reset();
    return recorded != OPAL_OK ? recorded : cleanup;
}

Result GlDevice::framebuffer_for(const rhi::RenderPassDesc& desc, GLuint* out) {
    FramebufferEntry key{};
    key.color_count = desc.color_count;
    for (uint32_t i = 0; i < desc.color_count; ++i)
        key.colors[i] = {static_cast<GlTexture*>(desc.colors[i].texture)->name(), desc.colors[i].mip, desc.colors[i].layer};
    if (desc.depth.texture) key.depth = {static_cast<GlTexture*>(desc.depth.texture)->name(), desc.depth.mip, desc.depth.layer};
    for (const FramebufferEntry& entry : framebuffers_)
        if (entry.color_count == key.color_count && std::memcmp(&entry.depth, &key.depth, sizeof(key.depth)) == 0 &&
            std::memcmp(entry.colors, key.colors, sizeof(key.colors)) == 0) {
            *out = entry.framebuffer;
            return OPAL_OK;
        }
    GLuint framebuffer = 0;
    gl_.CreateFramebuffers(1, &framebuffer);
    // A 2D texture is attached at its mip; one face of a cube or one slice of a 3D texture as a
    // layer (GL 4.5 takes cube faces as layers 0..5 in +X, -X, +Y, -Y, +Z, -Z order).
    auto attach = [&](GLenum attachment, const rhi::Texture& texture, const FramebufferAttachment& selected) {
        if (texture.desc().type == rhi::TextureType::Texture2D)
            gl_.NamedFramebufferTexture(framebuffer, attachment, selected.texture, GLint(selected.mip));
        else
            gl_.NamedFramebufferTextureLayer(framebuffer, attachment, selected.texture, GLint(selected.mip),
                                             GLint(selected.layer));
    };
    GLenum draw_buffers[rhi::kMaxColorTargets];
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        attach(GL_COLOR_ATTACHMENT0 + i, *desc.colors[i].texture, key.colors[i]);
        draw_buffers[i] = GL_COLOR_ATTACHMENT0 + i;
    }
    // Depth only, also for depth-stencil textures: Opal never reads or writes stencil, and a
    // depth-only attachment guarantees the host's stencil bits survive.
    if (desc.depth.texture) attach(GL_DEPTH_ATTACHMENT, *desc.depth.texture, key.depth);
    if (desc.color_count > 0) {
        gl_.NamedFramebufferDrawBuffers(framebuffer, static_cast<GLsizei>(desc.color_count), draw_buffers);
        gl_.NamedFramebufferReadBuffer(framebuffer, GL_COLOR_ATTACHMENT0);
    } else {
        const GLenum none = GL_NONE;
        gl_.NamedFramebufferDrawBuffers(framebuffer, 1, &none);
        gl_.NamedFramebufferReadBuffer(framebuffer, GL_NONE);
    }
    const GLenum status = gl_.CheckNamedFramebufferStatus(framebuffer, GL_DRAW_FRAMEBUFFER);
    if (Result result = check_errors("glNamedFramebufferTexture (render pass framebuffer)"); result != OPAL_OK) {
        gl_.DeleteFramebuffers(1, &framebuffer);
        return result;
    }
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        gl_.DeleteFramebuffers(1, &framebuffer);
        return core::fail(&context_, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                          "glCheckNamedFramebufferStatus: the render pass attachments give %s",
                          framebuffer_status_name(status));
    }
    key.framebuffer = framebuffer;
    try {
        framebuffers_.push_back(key);
    } catch (const std::bad_alloc&) {
        gl_.DeleteFramebuffers(1, &framebuffer);
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for the framebuffer cache");
    }
    *out = framebuffer;
    return OPAL_OK;
}

void GlDevice::forget_texture(GLuint texture) {
    for (size_t i = 0; i < framebuffers_.size();) {
        FramebufferEntry& entry = framebuffers_[i];
        bool uses = entry.depth.texture == texture;
        for (uint32_t c = 0; c < entry.color_count; ++c) uses = uses || entry.colors[c].texture == texture;
        if (!uses) {
            ++i;
            continue;
        }
        gl_.DeleteFramebuffers(1, &entry.framebuffer);
        entry = framebuffers_.back();
        framebuffers_.pop_back();
    }
}

}  // namespace opal::backends::gl
