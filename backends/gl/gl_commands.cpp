// GlCommandList: RHI commands executed immediately on the host's context.
//
// Opal never relies on state it did not set: a render pass sets every listed state that could
// change its result (scissor, stencil, discard, polygon mode, clip control, and logic op, dither,
// depth clamp and the rest of apply_fixed_state), because with skip_state_restore the host's
// state is whatever the host left.
#include "backends/gl/gl_device.h"

#include <cstdarg>
#include <cstdio>

namespace opal::backends::gl {
namespace {

constexpr GLuint kPushConstantBinding = 15;  // src/shaders/opal_bindings.glsl
constexpr uint32_t kMaxUpdateBytes = 65536;
constexpr uint32_t kMaxGroupCount = 65535;   // GL's guaranteed GL_MAX_COMPUTE_WORK_GROUP_COUNT

GLenum blend_factor(rhi::BlendFactor factor) {
    switch (factor) {
        case rhi::BlendFactor::Zero: return GL_ZERO;
        case rhi::BlendFactor::One: return GL_ONE;
        case rhi::BlendFactor::SrcColor: return GL_SRC_COLOR;
        case rhi::BlendFactor::OneMinusSrcColor: return GL_ONE_MINUS_SRC_COLOR;
        case rhi::BlendFactor::DstColor: return GL_DST_COLOR;
        case rhi::BlendFactor::OneMinusDstColor: return GL_ONE_MINUS_DST_COLOR;
        case rhi::BlendFactor::SrcAlpha: return GL_SRC_ALPHA;
        case rhi::BlendFactor::OneMinusSrcAlpha: return GL_ONE_MINUS_SRC_ALPHA;
        case rhi::BlendFactor::DstAlpha: return GL_DST_ALPHA;
        case rhi::BlendFactor::OneMinusDstAlpha: return GL_ONE_MINUS_DST_ALPHA;
    }
    return GL_ONE;
}

GLenum blend_equation(rhi::BlendOp op) {
    switch (op) {
        case rhi::BlendOp::Add: return GL_FUNC_ADD;
        case rhi::BlendOp::Subtract: return GL_FUNC_SUBTRACT;
        case rhi::BlendOp::ReverseSubtract: return GL_FUNC_REVERSE_SUBTRACT;
        case rhi::BlendOp::Min: return GL_MIN;
        case rhi::BlendOp::Max: return GL_MAX;
    }
    return GL_FUNC_ADD;
}

bool has_storage_bindings(const rhi::BindingLayout& layout) {
    for (uint32_t i = 0; i < layout.slot_count; ++i)
        if (layout.slots[i].type == rhi::BindingType::StorageBuffer || layout.slots[i].type == rhi::BindingType::StorageTexture)
            return true;
    return false;
}

}  // namespace

void GlCommandList::fail_command(Result result, uint32_t id, const char* format, ...) {
    char text[768];
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof(text), format, args);
    va_end(args);
    if (status_ == OPAL_OK)
        status_ = core::fail(&device_.context(), result, id, "%s", text);
    else
        core::log(&device_.context(), OPAL_LOG_SEVERITY_ERROR, id, "%s", text);
}

void GlCommandList::record_gl_errors(const char* call) {
    if (status_ == OPAL_OK)
        status_ = device_.check_errors(call);
    else
        device_.log_errors(call);
}

void GlCommandList::reset() {
    status_ = OPAL_OK;
    in_pass_ = pass_valid_ = mirror_winding_ = depth_read_only_ = storage_writes_pending_ = false;
    pass_color_count_ = 0;
    pipeline_ = nullptr;
    vertex_buffer_ = index_buffer_ = 0;
    vertex_offset_ = index_offset_ = index_buffer_size_ = vertex_buffer_size_ = 0;
    index_type_ = rhi::IndexType::Uint32;
    for (BoundResource& resource : bound_) resource = BoundResource{};
}

void GlCommandList::transition(rhi::Texture& texture, rhi::TextureState next) {
    if (texture.is_host_texture() && next != rhi::TextureState::Sampled) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                     "transition: a host texture (import_texture) is only ever sampled; state %u is refused",
                     static_cast<unsigned>(next));
        return;
    }
    flush_storage_writes("glMemoryBarrier (transition)");
}

void GlCommandList::flush_storage_writes(const char* call) {
    // Dispatches end with a full barrier. Storage writes from draws are the remaining hazard:
    // GL orders everything else (render-target writes before sampling, uploads) implicitly.
    if (!storage_writes_pending_) return;
    device_.gl().MemoryBarrier(GL_ALL_BARRIER_BITS);
    storage_writes_pending_ = false;
    record_gl_errors(call);
}

void GlCommandList::begin_render_pass(const rhi::RenderPassDesc& desc) {
    const GlFunctions& gl = device_.gl();
    rhi::RenderPassExtent extent;
    uint32_t id = OPAL_MESSAGE_NONE;
    char why[320];
    const Result checked = rhi::check_render_pass(desc, in_pass_, &extent, &id, why, sizeof(why));
    if (checked != OPAL_OK) fail_command(checked, id, "%s", why);
    if (in_pass_) return;  // an open pass stays as it was
    // A refused pass is open too (end_render_pass closes it), but nothing draws in it.
    in_pass_ = true;
    pass_valid_ = false;
    if (checked != OPAL_OK) return;
    const uint32_t width = extent.width, height = extent.height;

    GLuint framebuffer = 0;
    if (Result result = device_.framebuffer_for(desc, &framebuffer); result != OPAL_OK) {
        if (status_ == OPAL_OK) status_ = result;
        return;
    }
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);

    // Listed states that would change what a pass produces, set to what the RHI means (before
    // the clears: dithering applies to them).
    apply_fixed_state(gl, device_.state_limits());
    gl.Disablei(GL_SCISSOR_TEST, 0);
    gl.Disable(GL_STENCIL_TEST);
    gl.Disable(GL_RASTERIZER_DISCARD);
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.Disable(GL_PRIMITIVE_RESTART);
    gl.Disable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
    gl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    gl.Enable(GL_FRAMEBUFFER_SRGB);  // sRGB targets encode on write, as on Vulkan
    gl.ClipControl(GL_LOWER_LEFT,
                   desc.clip_depth == OPAL_CLIP_DEPTH_ZERO_TO_ONE ? GL_ZERO_TO_ONE : GL_NEGATIVE_ONE_TO_ONE);
    const rhi::Viewport& v = desc.viewport;
    if (v.width == 0.0f)
        gl.ViewportIndexedf(0, 0.0f, 0.0f, static_cast<GLfloat>(width), static_cast<GLfloat>(height));
    else
        gl.ViewportIndexedf(0, v.x, v.y, v.width, v.height);
    gl.DepthRangeIndexed(0, v.min_depth, v.max_depth);

    // Clears obey the colour and depth write masks, so they are opened first.
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        if (desc.colors[i].load != rhi::LoadOp::Clear) continue;
        gl.ColorMaski(i, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        gl.ClearNamedFramebufferfv(framebuffer, GL_COLOR, static_cast<GLint>(i), desc.colors[i].clear_color);
    }
    if (desc.depth.texture && desc.depth.load == rhi::LoadOp::Clear) {
        gl.DepthMask(GL_TRUE);
        gl.ClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &desc.depth.clear_depth);
    }
    record_gl_errors("glClearNamedFramebufferfv (begin_render_pass)");
    pass_valid_ = true;
    pass_color_count_ = desc.color_count;
    mirror_winding_ = desc.mirror_winding;
    depth_read_only_ = desc.depth.read_only;
    // A pipeline set before the pass keeps its meaning; the clears above changed masks.
    if (pipeline_ && !pipeline_->is_compute()) apply_pipeline_state();
}

void GlCommandList::end_render_pass() {
    if (!in_pass_) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "end_render_pass without begin_render_pass");
        return;
    }
    in_pass_ = pass_valid_ = false;
}

void GlCommandList::apply_pipeline_state() {
    const GlFunctions& gl = device_.gl();
    const GlPipeline& p = *pipeline_;
    gl.UseProgram(p.program());
    gl.BindVertexArray(p.vertex_array());
    for (uint32_t i = 0; i < p.color_count; ++i) {
        const rhi::BlendState& blend = p.blend[i];
        if (blend.enable)
            gl.Enablei(GL_BLEND, i);
        else
            gl.Disablei(GL_BLEND, i);
        gl.BlendFuncSeparatei(i, blend_factor(blend.src_color), blend_factor(blend.dst_color), blend_factor(blend.src_alpha),
                              blend_factor(blend.dst_alpha));
        gl.BlendEquationSeparatei(i, blend_equation(blend.color_op), blend_equation(blend.alpha_op));
        gl.ColorMaski(i, (blend.write_mask & rhi::kColorR) != 0, (blend.write_mask & rhi::kColorG) != 0,
                      (blend.write_mask & rhi::kColorB) != 0, (blend.write_mask & rhi::kColorA) != 0);
    }
    // GL writes depth only with the test enabled, as Vulkan does.
    if (p.depth_test)
        gl.Enable(GL_DEPTH_TEST);
    else
        gl.Disable(GL_DEPTH_TEST);
    gl.DepthFunc(p.depth_func);
    gl.DepthMask(p.depth_write && !depth_read_only_ ? GL_TRUE : GL_FALSE);
    if (p.cull == rhi::CullMode::None) {
        gl.Disable(GL_CULL_FACE);
    } else {
        gl.Enable(GL_CULL_FACE);
        gl.CullFace(p.cull == rhi::CullMode::Back ? GL_BACK : GL_FRONT);
    }
    gl.FrontFace(mirror_winding_ ? GL_CW : GL_CCW);
}

void GlCommandList::set_pipeline(rhi::Pipeline& pipeline) {
    pipeline_ = static_cast<GlPipeline*>(&pipeline);
    if (pipeline_->is_compute()) {
        device_.gl().UseProgram(pipeline_->program());
    } else {
        if (in_pass_ && pipeline_->color_count != pass_color_count_)
            fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                         "set_pipeline: the pipeline writes %u colour targets, the render pass has %u",
                         pipeline_->color_count, pass_color_count_);
        apply_pipeline_state();
    }
    record_gl_errors("glUseProgram (set_pipeline)");
}

void GlCommandList::set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    if (!in_pass_ || x < 0 || y < 0 || width > uint32_t(INT32_MAX) || height > uint32_t(INT32_MAX)) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "set_scissor: needs an open render pass, a non-negative origin and a size below 2^31 (got %d, %d, "
                     "%ux%u)",
                     x, y, width, height);
        return;
    }
    const GlFunctions& gl = device_.gl();
    gl.Enablei(GL_SCISSOR_TEST, 0);
    gl.ScissorIndexed(0, x, y, static_cast<GLsizei>(width), static_cast<GLsizei>(height));
    record_gl_errors("glScissorIndexed (set_scissor)");
}

bool GlCommandList::check_binding(uint32_t binding, const char* command) {
    if (binding < rhi::kMaxBindings) return true;
    fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE, "%s: binding %u is not below %u", command, binding,
                 rhi::kMaxBindings);
    return false;
}

bool GlCommandList::check_pipeline_bindings(const char* command) {
    const rhi::BindingLayout& layout = pipeline_->bindings;
    for (uint32_t i = 0; i < layout.slot_count; ++i) {
        const rhi::BindingSlot& slot = layout.slots[i];
        const BoundResource& resource = bound_[slot.binding];
        if (!resource.bound || resource.type != slot.type) {
            fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "%s: the pipeline needs binding %u (type %u), which is %s", command, slot.binding,
                         static_cast<unsigned>(slot.type), resource.bound ? "bound with another type" : "not bound");
            return false;
        }
        // GL image units convert between the unit's format and the shader's only when they match.
        if (slot.type == rhi::BindingType::StorageTexture && resource.format != slot.storage_format) {
            fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                         "%s: storage binding %u declares %s but the bound texture is %s", command, slot.binding,
                         rhi::format_name(slot.storage_format), rhi::format_name(resource.format));
            return false;
        }
    }
    return true;
}

bool GlCommandList::host_buffer_intact(rhi::Buffer& buffer, const char* command) {
    if (!buffer.is_host_buffer()) return true;
    // The host may have deleted or reallocated its buffer since import_buffer: drawing from a
    // smaller one could read past its end, so check again.
    uint64_t actual = 0;
    const GLuint name = static_cast<GlBuffer&>(buffer).name();
    if (!device_.buffer_object_size(name, &actual) || actual < buffer.desc().size) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INVALID_HANDLE,
                     "%s: the host's GL buffer %u is gone or now holds %llu bytes, fewer than the %llu it had", command,
                     name, (unsigned long long)actual, (unsigned long long)buffer.desc().size);
        return false;
    }
    return true;
}

bool GlCommandList::bind_buffer_range(GLenum target, uint32_t binding, rhi::Buffer& buffer, uint64_t offset,
                                      uint64_t size, const char* command) {
    if (!host_buffer_intact(buffer, command)) return false;
    const uint64_t capacity = buffer.desc().size;
    if (size == 0 && offset < capacity) size = capacity - offset;  // 0: the rest of the buffer
    const GLint alignment = target == GL_UNIFORM_BUFFER ? device_.limits().uniform_offset_alignment
                                                        : device_.limits().storage_offset_alignment;
    if (offset > capacity || size == 0 || size > capacity - offset) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "%s: bytes [%llu, +%llu) lie outside the %llu-byte buffer", command, (unsigned long long)offset,
                     (unsigned long long)size, (unsigned long long)capacity);
        return false;
    }
    if (alignment > 0 && offset % static_cast<uint64_t>(alignment) != 0) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "%s: offset %llu is not a multiple of this GL's %d-byte offset alignment", command,
                     (unsigned long long)offset, alignment);
        return false;
    }
    device_.gl().BindBufferRange(target, binding, static_cast<GlBuffer&>(buffer).name(), static_cast<GLintptr>(offset),
                                 static_cast<GLsizeiptr>(size));
    record_gl_errors(command);
    return true;
}

void GlCommandList::bind_uniform_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    if (!check_binding(binding, "bind_uniform_buffer")) return;
    if (!bind_buffer_range(GL_UNIFORM_BUFFER, binding, buffer, offset, size, "glBindBufferRange (bind_uniform_buffer)"))
        return;
    bound_[binding] = {true, rhi::BindingType::UniformBuffer, rhi::Format::Undefined};
}

void GlCommandList::bind_storage_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    if (!check_binding(binding, "bind_storage_buffer")) return;
    if (!bind_buffer_range(GL_SHADER_STORAGE_BUFFER, binding, buffer, offset, size,
                           "glBindBufferRange (bind_storage_buffer)"))
        return;
    bound_[binding] = {true, rhi::BindingType::StorageBuffer, rhi::Format::Undefined};
}

bool GlCommandList::host_texture_intact(rhi::Texture& texture, const char* command) {
    if (!texture.is_host_texture()) return true;
    // The host may have deleted its texture or redefined it since import_texture: sampling a
    // deleted name reads a default texture, and another size or format another picture.
    auto& host = static_cast<GlTexture&>(texture);
    const rhi::TextureDesc& desc = texture.desc();
    GlDevice::HostTextureLevel level;
    uint32_t id = OPAL_MESSAGE_NONE;
    char why[320];
    if (!device_.inspect_host_texture(host.name(), host.target(), &level, &id, why, sizeof(why))) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INVALID_HANDLE, "%s: the host's GL texture %u %s", command,
                     host.name(), why);
        return false;
    }
    if (uint32_t(level.width) != desc.width || uint32_t(level.height) != desc.height ||
        uint32_t(level.depth) != desc.depth || level.internal_format != host.format().internal_format) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INVALID_HANDLE,
                     "%s: the host's GL texture %u is now %dx%dx%d (internal format 0x%04X); it was %ux%ux%u (0x%04X) "
                     "when it was imported",
                     command, host.name(), level.width, level.height, level.depth, unsigned(level.internal_format),
                     desc.width, desc.height, desc.depth, unsigned(host.format().internal_format));
        return false;
    }
    return true;
}

void GlCommandList::bind_texture(uint32_t binding, rhi::Texture& texture, rhi::Sampler& sampler) {
    if (!check_binding(binding, "bind_texture")) return;
    if (!host_texture_intact(texture, "bind_texture")) return;
    const GlFunctions& gl = device_.gl();
    gl.BindTextureUnit(binding, static_cast<GlTexture&>(texture).sampling_name());
    gl.BindSampler(binding, static_cast<GlSampler&>(sampler).name());
    record_gl_errors("glBindTextureUnit (bind_texture)");
    bound_[binding] = {true, rhi::BindingType::SampledTexture, texture.desc().format};
}

void GlCommandList::bind_storage_texture(uint32_t binding, rhi::Texture& texture, uint32_t mip_level) {
    if (!check_binding(binding, "bind_storage_texture")) return;
    auto& gl_texture = static_cast<GlTexture&>(texture);
    const rhi::TextureDesc& desc = texture.desc();
    if (mip_level >= desc.mip_levels) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "bind_storage_texture: binding %u: mip %u of a texture with %u levels", binding, mip_level,
                     desc.mip_levels);
        return;
    }
    if (gl_texture.format().image_format == 0) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                     "bind_storage_texture: binding %u: %s cannot be a storage image", binding,
                     rhi::format_name(desc.format));
        return;
    }
    // Image units 0..7 are the ones the state restore covers (pipelines reject higher bindings).
    if (binding >= kSavedImageUnits) {
        fail_command(OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                     "bind_storage_texture: binding %u; the GL backend supports image bindings 0..%u", binding,
                     kSavedImageUnits - 1);
        return;
    }
    const GLboolean layered = desc.type == rhi::TextureType::Texture2D ? GL_FALSE : GL_TRUE;
    device_.gl().BindImageTexture(binding, gl_texture.name(), static_cast<GLint>(mip_level), layered, 0, GL_READ_WRITE,
                                  gl_texture.format().image_format);
    record_gl_errors("glBindImageTexture (bind_storage_texture)");
    bound_[binding] = {true, rhi::BindingType::StorageTexture, desc.format};
}

void GlCommandList::push_constants(const void* data, uint32_t size) {
    if (!data || size == 0 || size > rhi::kMaxPushConstantBytes) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "push_constants: %u bytes from %p; 1..%u bytes of data are needed", size, data,
                     rhi::kMaxPushConstantBytes);
        return;
    }
    device_.gl().NamedBufferSubData(device_.push_constant_buffer(), 0, size, data);
    record_gl_errors("glNamedBufferSubData (push_constants)");
}

void GlCommandList::bind_vertex_buffer(rhi::Buffer& buffer, uint64_t offset) {
    if (!host_buffer_intact(buffer, "bind_vertex_buffer")) return;
    if (offset >= buffer.desc().size) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "bind_vertex_buffer: offset %llu is past the %llu-byte buffer", (unsigned long long)offset,
                     (unsigned long long)buffer.desc().size);
        return;
    }
    // Applied to the pipeline's VAO at draw time, so binding before or after set_pipeline works.
    vertex_buffer_ = static_cast<GlBuffer&>(buffer).name();
    vertex_buffer_size_ = buffer.desc().size;
    vertex_offset_ = offset;
}

void GlCommandList::bind_index_buffer(rhi::Buffer& buffer, uint64_t offset, rhi::IndexType type) {
    const uint64_t index_size = type == rhi::IndexType::Uint16 ? 2 : 4;
    if (!host_buffer_intact(buffer, "bind_index_buffer")) return;
    if (uint32_t(type) > uint32_t(rhi::IndexType::Uint32) || offset >= buffer.desc().size || offset % index_size != 0) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "bind_index_buffer: offset %llu (index type %u) in a %llu-byte buffer", (unsigned long long)offset,
                     uint32_t(type), (unsigned long long)buffer.desc().size);
        return;
    }
    index_buffer_ = static_cast<GlBuffer&>(buffer).name();
    index_buffer_size_ = buffer.desc().size;
    index_offset_ = offset;
    index_type_ = type;
}

bool GlCommandList::prepare_draw(const char* command) {
    // As on Vulkan, nothing draws after a failed command: its bindings may be stale (e.g. a
    // refused host buffer leaves the previous one bound).
    if (status_ != OPAL_OK) {
        fail_command(status_, OPAL_MESSAGE_COMMAND_SKIPPED, "%s skipped: an earlier command of this list failed", command);
        return false;
    }
    if (!in_pass_ || !pass_valid_) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "%s outside a valid render pass", command);
        return false;
    }
    if (!pipeline_ || pipeline_->is_compute()) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "%s without a graphics pipeline", command);
        return false;
    }
    if (!check_pipeline_bindings(command)) return false;
    const GlFunctions& gl = device_.gl();
    if (pipeline_->has_vertex_input) {
        if (!vertex_buffer_) {
            fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                         "%s: the pipeline reads vertex attributes but no vertex buffer is bound", command);
            return false;
        }
        gl.VertexArrayVertexBuffer(pipeline_->vertex_array(), 0, vertex_buffer_, static_cast<GLintptr>(vertex_offset_),
                                   static_cast<GLsizei>(pipeline_->vertex_stride));
    }
    gl.BindBufferRange(GL_UNIFORM_BUFFER, kPushConstantBinding, device_.push_constant_buffer(), 0,
                       rhi::kMaxPushConstantBytes);
    return true;
}

void GlCommandList::draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) {
    if (!prepare_draw("draw")) return;
    // GL does not promise robust buffer access: fetching past the vertex buffer may crash.
    if (pipeline_->has_vertex_input && vertex_count > 0) {
        const uint64_t end = vertex_offset_ + (uint64_t(first_vertex) + vertex_count - 1) * pipeline_->vertex_stride +
                             pipeline_->vertex_extent;
        if (end > vertex_buffer_size_) {
            fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                         "draw: vertices [%u, +%u) read past the %llu-byte vertex buffer", first_vertex, vertex_count,
                         (unsigned long long)vertex_buffer_size_);
            return;
        }
    }
    device_.gl().DrawArraysInstancedBaseInstance(pipeline_->topology, static_cast<GLint>(first_vertex),
                                                 static_cast<GLsizei>(vertex_count), static_cast<GLsizei>(instance_count),
                                                 first_instance);
    if (has_storage_bindings(pipeline_->bindings)) storage_writes_pending_ = true;
    record_gl_errors("glDrawArraysInstancedBaseInstance (draw)");
}

void GlCommandList::draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index,
                                 int32_t vertex_offset, uint32_t first_instance) {
    if (!prepare_draw("draw_indexed")) return;
    if (!index_buffer_) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "draw_indexed without an index buffer");
        return;
    }
    const bool wide = index_type_ == rhi::IndexType::Uint32;
    const uint64_t index_size = wide ? 4u : 2u;
    const uint64_t byte_offset = index_offset_ + uint64_t(first_index) * index_size;
    // GL does not promise robust buffer access: reading past the index buffer may crash.
    if (byte_offset + uint64_t(index_count) * index_size > index_buffer_size_ || index_count > uint32_t(INT32_MAX)) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "draw_indexed: indices [%u, +%u) read past the %llu-byte index buffer", first_index, index_count,
                     (unsigned long long)index_buffer_size_);
        return;
    }
    const GlFunctions& gl = device_.gl();
    gl.VertexArrayElementBuffer(pipeline_->vertex_array(), index_buffer_);
    gl.DrawElementsInstancedBaseVertexBaseInstance(
        pipeline_->topology, static_cast<GLsizei>(index_count), wide ? GL_UNSIGNED_INT : GL_UNSIGNED_SHORT,
        reinterpret_cast<const void*>(static_cast<uintptr_t>(byte_offset)), static_cast<GLsizei>(instance_count),
        vertex_offset, first_instance);
    if (has_storage_bindings(pipeline_->bindings)) storage_writes_pending_ = true;
    record_gl_errors("glDrawElementsInstancedBaseVertexBaseInstance (draw_indexed)");
}

void GlCommandList::dispatch(uint32_t groups_x, uint32_t groups_y, uint32_t groups_z) {
    if (in_pass_) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "dispatch inside a render pass");
        return;
    }
    if (!pipeline_ || !pipeline_->is_compute()) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "dispatch without a compute pipeline");
        return;
    }
    if (groups_x > kMaxGroupCount || groups_y > kMaxGroupCount || groups_z > kMaxGroupCount) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "dispatch: %u x %u x %u groups; each count must be at most %u", groups_x, groups_y, groups_z,
                     kMaxGroupCount);
        return;
    }
    if (!check_pipeline_bindings("dispatch")) return;
    const GlFunctions& gl = device_.gl();
    apply_fixed_state(gl, device_.state_limits());  // cube-map sampling is seamless in compute too
    gl.UseProgram(pipeline_->program());
    gl.BindBufferRange(GL_UNIFORM_BUFFER, kPushConstantBinding, device_.push_constant_buffer(), 0,
                       rhi::kMaxPushConstantBytes);
    gl.DispatchCompute(groups_x, groups_y, groups_z);
    // Whatever reads the results next (vertex fetch, sampling, readback, another dispatch)
    // sees them: the RHI promises command lists insert the barriers between dispatches.
    gl.MemoryBarrier(GL_ALL_BARRIER_BITS);
    record_gl_errors("glDispatchCompute (dispatch)");
}

void GlCommandList::update_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint32_t size) {
    if (in_pass_) {
        fail_command(OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE, "update_buffer inside a render pass");
        return;
    }
    if (buffer.is_host_buffer()) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "update_buffer: the buffer belongs to the host; Opal only binds host buffers");
        return;
    }
    const uint64_t capacity = buffer.desc().size;
    if (!data || size == 0 || size % 4 != 0 || size > kMaxUpdateBytes || offset > capacity || size > capacity - offset) {
        fail_command(OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                     "update_buffer: %u bytes at offset %llu of a %llu-byte buffer (size must be a multiple of 4, at "
                     "most %u, inside the buffer)",
                     size, (unsigned long long)offset, (unsigned long long)capacity, kMaxUpdateBytes);
        return;
    }
    device_.gl().NamedBufferSubData(static_cast<GlBuffer&>(buffer).name(), static_cast<GLintptr>(offset), size, data);
    record_gl_errors("glNamedBufferSubData (update_buffer)");
}

void GlCommandList::copy_texture(rhi::Texture& source, rhi::Texture& destination, const rhi::TextureCopy& region) {
    // Like draws, a copy after a failed command is skipped: it may copy what that one left unwritten.
    if (status_ != OPAL_OK)
        return fail_command(status_, OPAL_MESSAGE_COMMAND_SKIPPED,
                            "copy_texture skipped: an earlier command of this list failed");
    rhi::TextureCopy copy;
    char why[320];
    const Result result = rhi::check_texture_copy(source, destination, region, in_pass_, &copy, why, sizeof(why));
    if (result != OPAL_OK) return fail_command(result, OPAL_MESSAGE_INTERNAL_RULE, "%s", why);
    if (!host_texture_intact(source, "copy_texture")) return;
    flush_storage_writes("glMemoryBarrier (copy_texture)");
    // Names and levels only: no binding or other context state changes.
    auto& from = static_cast<GlTexture&>(source);
    auto& to = static_cast<GlTexture&>(destination);
    device_.gl().CopyImageSubData(from.name(), from.target(), GLint(copy.src_mip), GLint(copy.src_x), GLint(copy.src_y),
                                  0, to.name(), to.target(), GLint(copy.dst_mip), GLint(copy.dst_x), GLint(copy.dst_y),
                                  0, GLsizei(copy.width), GLsizei(copy.height), 1);
    record_gl_errors("glCopyImageSubData (copy_texture)");
}

void GlCommandList::generate_mips(rhi::Texture& texture) {
    if (status_ != OPAL_OK)
        return fail_command(status_, OPAL_MESSAGE_COMMAND_SKIPPED,
                            "generate_mips skipped: an earlier command of this list failed");
    char why[320];
    const Result result = rhi::check_generate_mips(texture, in_pass_, why, sizeof(why));
    if (result != OPAL_OK) return fail_command(result, OPAL_MESSAGE_INTERNAL_RULE, "%s", why);
    flush_storage_writes("glMemoryBarrier (generate_mips)");
    // By name: no binding changes. Every format Opal creates as colour is colour-renderable and
    // filterable, as glGenerateMipmap requires.
    device_.gl().GenerateTextureMipmap(static_cast<GlTexture&>(texture).name());
    record_gl_errors("glGenerateTextureMipmap (generate_mips)");
}

}  // namespace opal::backends::gl
