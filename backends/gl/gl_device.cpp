// GlDevice: creation on the host's context, error handling, host-call state save/restore,
// standalone submission and memory accounting.
#include "backends/gl/gl_device.h"

#include <cstdio>
#include <cstring>
#include <new>

namespace opal::backends::gl {
namespace {

// A few errors at most are queued by GL; the bound protects against drivers that keep
// reporting GL_CONTEXT_LOST.
constexpr int kMaxErrorsRead = 32;

Result result_for(GLenum error) {
    switch (error) {
        case GL_OUT_OF_MEMORY: return OPAL_ERROR_OUT_OF_MEMORY;
        case GL_CONTEXT_LOST: return OPAL_ERROR_DEVICE_LOST;
        default: return OPAL_ERROR_BACKEND_ERROR;
    }
}

uint32_t message_for(GLenum error) {
    switch (error) {
        case GL_OUT_OF_MEMORY: return OPAL_MESSAGE_OUT_OF_MEMORY;
        case GL_CONTEXT_LOST: return OPAL_MESSAGE_DEVICE_LOST;
        default: return OPAL_MESSAGE_BACKEND_CALL_FAILED;
    }
}

void format_error(GLenum error, char (&text)[48]) {
    const char* name = gl_error_name(error);
    if (name)
        std::snprintf(text, sizeof(text), "%s", name);
    else
        std::snprintf(text, sizeof(text), "unknown GL error 0x%04X", error);
}

}  // namespace

GlDevice::GlDevice(core::Context& context, const opal_gl_backend_desc& desc)
    : context_(context),
      desc_(desc),
      shaders_(&context.allocator()),
      programs_(&context.allocator()),
      framebuffers_(&context.allocator()),
      frame_commands_(*this),
      standalone_commands_(*this) {
    info_.kind = rhi::BackendKind::GL;
}

GlDevice::~GlDevice() {
    if (!loaded_) return;
    drain_host_errors();
    // Wrappers first: their destructors drop framebuffers from the cache below.
    frame_color_.reset();
    frame_depth_.reset();
    for (const FramebufferEntry& entry : framebuffers_) gl_.DeleteFramebuffers(1, &entry.framebuffer);
    for (const ProgramEntry& entry : programs_) gl_.DeleteProgram(entry.program);
    for (const ShaderEntry& entry : shaders_) gl_.DeleteShader(entry.name);
    if (push_constants_) gl_.DeleteBuffers(1, &push_constants_);
    if (check_errors("deleting the backend's GL objects") != OPAL_OK) {
        // Already logged by fail(); a destructor has no caller to return it to.
    }
}

Result GlDevice::initialize() {
    OPAL_TRY(load_gl_functions(&context_, desc_.get_proc_address, desc_.user_data, &gl_));
    OPAL_TRY(check_version());
    loaded_ = true;
    drain_host_errors();

    gl_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &limits_.max_texture_size);
    gl_.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &limits_.max_3d_texture_size);
    gl_.GetIntegerv(GL_MAX_CUBE_MAP_TEXTURE_SIZE, &limits_.max_cube_size);
    gl_.GetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &limits_.max_storage_bindings);
    gl_.GetIntegerv(GL_MAX_UNIFORM_BUFFER_BINDINGS, &limits_.max_uniform_bindings);
    gl_.GetIntegerv(GL_MAX_IMAGE_UNITS, &limits_.max_image_units);
    gl_.GetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &limits_.uniform_offset_alignment);
    gl_.GetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &limits_.storage_offset_alignment);
    gl_.GetIntegerv(GL_MAX_LABEL_LENGTH, &limits_.max_label_length);
    state_limits_ = query_state_limits(gl_);
    // Push constants live in uniform block binding 15 (src/shaders/opal_bindings.glsl).
    if (limits_.max_uniform_bindings <= 15)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "GL_MAX_UNIFORM_BUFFER_BINDINGS is %d; Opal needs uniform binding 15 for push constants",
                          limits_.max_uniform_bindings);

    // The push-constant block: a small buffer Opal rewrites with glNamedBufferSubData per push.
    // It is backend overhead, not a module resource, so memory_usage() does not count it.
    gl_.CreateBuffers(1, &push_constants_);
    gl_.NamedBufferStorage(push_constants_, rhi::kMaxPushConstantBytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    label(GL_BUFFER, push_constants_, "opal.push_constants");
    return check_errors("glNamedBufferStorage (push-constant buffer)");
}

Result GlDevice::check_version() {
    // With no current context GL calls are no-ops: glGetString returns NULL and queries leave
    // their outputs untouched.
    const GLubyte* version = gl_.GetString(GL_VERSION);
    if (!version)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "no GL context is current on this thread (glGetString(GL_VERSION) returned NULL); make the "
                          "host's context current before creating the GL backend");
    GLint major = 0, minor = 0, profile = 0;
    gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
    gl_.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    if (major < 4 || (major == 4 && minor < 5))
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "the current GL context is version %d.%d (\"%s\"); Opal needs OpenGL 4.5 core", major, minor,
                          reinterpret_cast<const char*>(version));
    if ((profile & GL_CONTEXT_CORE_PROFILE_BIT) == 0)
        return core::fail(&context_, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "the current GL context is not a core profile context (GL_CONTEXT_PROFILE_MASK 0x%x); "
                          "Opal needs OpenGL 4.5 core",
                          static_cast<unsigned>(profile));
    const GLubyte* renderer = gl_.GetString(GL_RENDERER);
    std::snprintf(info_.device_name, sizeof(info_.device_name), "%s",
                  renderer ? reinterpret_cast<const char*>(renderer) : "unknown GL renderer");
    info_.api_version = static_cast<uint32_t>(major * 100 + minor * 10);
    return OPAL_OK;
}

Result GlDevice::check_errors(const char* call) {
    Result result = OPAL_OK;
    for (int i = 0; i < kMaxErrorsRead; ++i) {
        const GLenum error = gl_.GetError();
        if (error == GL_NO_ERROR) break;
        char name[48];
        format_error(error, name);
        if (result == OPAL_OK)
            result = core::fail(&context_, result_for(error), message_for(error), "%s raised %s", call, name);
        else
            core::log(&context_, OPAL_LOG_SEVERITY_ERROR, message_for(error), "%s also raised %s", call, name);
    }
    return result;
}

void GlDevice::log_errors(const char* call) {
    for (int i = 0; i < kMaxErrorsRead; ++i) {
        const GLenum error = gl_.GetError();
        if (error == GL_NO_ERROR) return;
        char name[48];
        format_error(error, name);
        core::log(&context_, OPAL_LOG_SEVERITY_ERROR, message_for(error), "%s raised %s", call, name);
    }
}

void GlDevice::drain_host_errors() {
    for (int i = 0; i < kMaxErrorsRead; ++i) {
        const GLenum error = gl_.GetError();
        if (error == GL_NO_ERROR) return;
        char name[48];
        format_error(error, name);
        core::log(&context_, OPAL_LOG_SEVERITY_WARNING, OPAL_MESSAGE_BACKEND_CALL_FAILED,
                  "%s was pending on the host's GL context before Opal's call; it is the host's error, not Opal's",
                  name);
    }
}

void GlDevice::enter_host_call() {
    if (host_call_depth_++ > 0 || !loaded_) return;
    drain_host_errors();
    if (desc_.skip_state_restore) return;
    capture_state(gl_, state_limits_, &saved_state_);
    if (check_errors("saving the host's GL state") != OPAL_OK) {
        // Logged; the snapshot still holds every value GL did return.
    }
}

void GlDevice::leave_host_call() {
    if (host_call_depth_ == 0) return;  // unbalanced leave: nothing was saved
    if (--host_call_depth_ > 0 || !loaded_) return;
    // Every Opal operation checks its own errors; anything left here escaped a check and must
    // not reach the host as if it were the host's.
    if (check_errors("Opal's GL work") != OPAL_OK) {
        // Logged.
    }
    if (desc_.skip_state_restore) return;
    restore_state(gl_, state_limits_, saved_state_);
    if (check_errors("restoring the host's GL state") != OPAL_OK) {
        // Logged; leave_host_call cannot fail the call it closes.
    }
}

void GlDevice::prepare_pixel_transfer() {
    gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    const GLenum zero_state[] = {GL_PACK_ROW_LENGTH,   GL_PACK_IMAGE_HEIGHT,   GL_PACK_SKIP_PIXELS,   GL_PACK_SKIP_ROWS,
                                 GL_PACK_SKIP_IMAGES,  GL_PACK_SWAP_BYTES,     GL_PACK_LSB_FIRST,     GL_UNPACK_ROW_LENGTH,
                                 GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS, GL_UNPACK_SKIP_IMAGES,
                                 GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST};
    for (GLenum pname : zero_state) gl_.PixelStorei(pname, 0);
    // RHI rows are tightly packed.
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
}

void GlDevice::label(GLenum identifier, GLuint name, const char* debug_name) {
    if (!debug_name || !debug_name[0] || limits_.max_label_length <= 1) return;
    // A label longer than GL_MAX_LABEL_LENGTH is a GL error; a long debug name is cut instead.
    const size_t length = std::strlen(debug_name);
    const size_t most = static_cast<size_t>(limits_.max_label_length) - 1;
    gl_.ObjectLabel(identifier, name, static_cast<GLsizei>(length < most ? length : most), debug_name);
}

void GlDevice::account_buffer(uint64_t bytes, bool add) {
    if (add) {
        memory_.buffer_bytes += bytes;
        ++memory_.buffer_count;
    } else {
        memory_.buffer_bytes -= bytes;
        --memory_.buffer_count;
    }
}

void GlDevice::account_texture(uint64_t bytes, bool add) {
    if (add) {
        memory_.texture_bytes += bytes;
        ++memory_.texture_count;
    } else {
        memory_.texture_bytes -= bytes;
        --memory_.texture_count;
    }
}

Result GlDevice::begin_standalone(rhi::CommandList** out) {
    if (!out)
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "begin_standalone: out must not be NULL");
    *out = nullptr;
    if (in_standalone_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "begin_standalone called twice without submit_and_wait");
    drain_host_errors();
    standalone_commands_.reset();
    in_standalone_ = true;
    *out = &standalone_commands_;
    return OPAL_OK;
}

Result GlDevice::submit_and_wait() {
    if (!in_standalone_)
        return core::fail(&context_, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INTERNAL_RULE,
                          "submit_and_wait called without begin_standalone");
    in_standalone_ = false;
    // The commands already ran; glFinish makes "submitted and complete" literal for callers
    // that time the work or hand results to another context.
    gl_.Finish();
    const Result finish = check_errors("glFinish (submit_and_wait)");
    const Result recorded = standalone_commands_.status();
    standalone_commands_.reset();
    return recorded != OPAL_OK ? recorded : finish;
}

}  // namespace opal::backends::gl

namespace opal::backends {

rhi::Result create_gl_device(core::Context& context, const opal_gl_backend_desc& desc, core::Owned<rhi::Device>* out) {
    if (!out)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "create_gl_device: out must not be NULL");
    *out = nullptr;
    if (!desc.get_proc_address)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "desc->get_proc_address must not be NULL");
    if (desc.skip_state_restore > 1)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "desc->skip_state_restore is %u; booleans are 0 or 1", desc.skip_state_restore);
    auto device = core::make_owned<gl::GlDevice>(context.allocator(), context, desc);
    if (!device)
        return core::fail(&context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for the GL device");
    OPAL_TRY(device->initialize());
    *out = core::owned_cast<rhi::Device>(std::move(device));
    return OPAL_OK;
}

}  // namespace opal::backends
