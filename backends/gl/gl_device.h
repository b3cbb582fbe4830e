// The OpenGL 4.5 core backend: an rhi::Device on the host's current GL context.
//
// Everything executes immediately on the host's context (GL has no command buffers a host could
// hand over), so a "command list" is a thin validating layer over GL calls. All objects are
// created with DSA; Opal binds only what a draw or dispatch needs, and the state restore in
// gl_state.h puts the host's bindings back at the end of every C ABI call.
#pragma once

#include "backends/gl/gl_formats.h"
#include "backends/gl/gl_functions.h"
#include "backends/gl/gl_state.h"
#include "core/allocator.h"
#include "core/context.h"
#include "rhi/rhi.h"

#include <opal/opal_gl.h>

namespace opal::backends::gl {

using core::Owned;
using core::Result;

class GlDevice;

class GlBuffer final : public rhi::Buffer {
public:
    // `host`: a host buffer (import_buffer), neither deleted nor counted.
    GlBuffer(GlDevice& device, const rhi::BufferDesc& desc, GLuint name, bool host = false);
    ~GlBuffer() override;
    GLuint name() const { return name_; }

private:
    GlDevice& device_;
    GLuint name_;
};

class GlTexture final : public rhi::Texture {
public:
    // `name` is deleted on destruction unless the texture is a host target. `host_texture`: a
    // host texture (import_texture), sampled directly, neither deleted nor counted.
    GlTexture(GlDevice& device, const rhi::TextureDesc& desc, const GlFormat& format, GLuint name, bool host_target,
              uint64_t bytes, bool host_texture = false);
    ~GlTexture() override;
    GLuint name() const { return name_; }
    // The name to sample through. A host target is sampled through a view of its own (made on
    // first use), so the host's texture parameters (swizzle, depth/stencil texture mode, base
    // and max level) do not reach Opal's shaders; a mutable host texture, which cannot have
    // views, is sampled directly. A host texture (import_texture) is sampled directly: its
    // name is checked again at every bind, and a view would keep deleted storage alive.
    GLuint sampling_name();
    GLenum target() const;
    const GlFormat& format() const { return format_; }

private:
    GlDevice& device_;
    GlFormat format_;
    GLuint name_;
    GLuint view_ = 0;  // host targets: the sampling view
    uint64_t bytes_;
};

class GlSampler final : public rhi::Sampler {
public:
    GlSampler(GlDevice& device, const rhi::SamplerDesc& desc, GLuint name);
    ~GlSampler() override;
    GLuint name() const { return name_; }

private:
    GlDevice& device_;
    GLuint name_;
};

class GlPipeline final : public rhi::Pipeline {
public:
    GlPipeline(GlDevice& device, bool compute, GLuint program, GLuint vertex_array);
    ~GlPipeline() override;

    GLuint program() const { return program_; }
    GLuint vertex_array() const { return vertex_array_; }  // 0 for compute pipelines

    // Graphics state, copied from the desc (the desc's strings are not kept).
    GLenum topology = GL_TRIANGLES;
    uint32_t vertex_stride = 0;
    uint32_t vertex_extent = 0;  // bytes of one vertex the attributes read (max offset + size)
    bool has_vertex_input = false;
    rhi::BindingLayout bindings;
    uint32_t color_count = 0;
    rhi::BlendState blend[rhi::kMaxColorTargets];
    bool depth_test = false;
    bool depth_write = false;
    GLenum depth_func = GL_LESS;
    rhi::CullMode cull = rhi::CullMode::None;

private:
    GlDevice& device_;
    GLuint program_;  // owned by the device's program cache
    GLuint vertex_array_;
};

// Executes immediately; shared by frames and standalone work (both run on the host context).
class GlCommandList final : public rhi::CommandList {
public:
    explicit GlCommandList(GlDevice& device) : device_(device) {}

    void transition(rhi::Texture& texture, rhi::TextureState next) override;
    void begin_render_pass(const rhi::RenderPassDesc& desc) override;
    void end_render_pass() override;
    void set_pipeline(rhi::Pipeline& pipeline) override;
    void set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) override;
    void bind_uniform_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) override;
    void bind_storage_buffer(uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size) override;
    void bind_texture(uint32_t binding, rhi::Texture& texture, rhi::Sampler& sampler) override;
    void bind_storage_texture(uint32_t binding, rhi::Texture& texture, uint32_t mip_level) override;
    void push_constants(const void* data, uint32_t size) override;
    void bind_vertex_buffer(rhi::Buffer& buffer, uint64_t offset) override;
    void bind_index_buffer(rhi::Buffer& buffer, uint64_t offset, rhi::IndexType type) override;
    void draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) override;
    void draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                      uint32_t first_instance) override;
    void dispatch(uint32_t groups_x, uint32_t groups_y, uint32_t groups_z) override;
    void update_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint32_t size) override;
    void copy_texture(rhi::Texture& source, rhi::Texture& destination, const rhi::TextureCopy& region) override;
    void generate_mips(rhi::Texture& texture) override;

    // Starts a new recording: clears the status and every binding the list remembers.
    void reset();

private:
    // Records a failure: the first one becomes status() and the thread's last error, later ones
    // are only logged so the message a caller reads names the cause, not a consequence.
    void fail_command(Result result, uint32_t id, const char* format, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 4, 5)))
#endif
        ;
    void record_gl_errors(const char* call);
    void apply_pipeline_state();
    bool check_binding(uint32_t binding, const char* command);
    // Every slot of the current pipeline's layout must be bound with its type (as on Vulkan,
    // bindings may be made before or after set_pipeline and persist across pipelines).
    bool check_pipeline_bindings(const char* command);
    bool prepare_draw(const char* command);
    // False (and the command list failed) when a host buffer is gone or shrank since import.
    bool host_buffer_intact(rhi::Buffer& buffer, const char* command);
    // False (and the command list failed) when a host texture is gone or changed since import.
    bool host_texture_intact(rhi::Texture& texture, const char* command);
    // Makes storage writes of earlier draws visible to what follows (`call` names it in errors).
    void flush_storage_writes(const char* call);
    bool bind_buffer_range(GLenum target, uint32_t binding, rhi::Buffer& buffer, uint64_t offset, uint64_t size,
                           const char* command);

    struct BoundResource {
        bool bound = false;
        rhi::BindingType type = rhi::BindingType::UniformBuffer;
        rhi::Format format = rhi::Format::Undefined;  // storage textures: the texture's format
    };

    GlDevice& device_;
    BoundResource bound_[rhi::kMaxBindings];
    bool in_pass_ = false;
    bool pass_valid_ = false;
    bool mirror_winding_ = false;
    bool depth_read_only_ = false;
    bool storage_writes_pending_ = false;
    uint32_t pass_color_count_ = 0;
    GlPipeline* pipeline_ = nullptr;
    GLuint vertex_buffer_ = 0;
    uint64_t vertex_buffer_size_ = 0;
    uint64_t vertex_offset_ = 0;
    GLuint index_buffer_ = 0;
    uint64_t index_buffer_size_ = 0;
    uint64_t index_offset_ = 0;
    rhi::IndexType index_type_ = rhi::IndexType::Uint32;
};

// Implementation limits Opal checks its requests against.
struct GlLimits {
    GLint max_texture_size = 0;
    GLint max_3d_texture_size = 0;
    GLint max_cube_size = 0;
    GLint max_storage_bindings = 0;
    GLint max_uniform_bindings = 0;
    GLint max_image_units = 0;
    GLint uniform_offset_alignment = 256;
    GLint storage_offset_alignment = 256;
    GLint max_label_length = 0;
};

class GlDevice final : public rhi::Device {
public:
    GlDevice(core::Context& context, const opal_gl_backend_desc& desc);
    ~GlDevice() override;

    // Loads GL, checks version and profile, creates the push-constant buffer.
    Result initialize();

    const rhi::DeviceInfo& info() const override { return info_; }
    rhi::MemoryUsage memory_usage() const override { return memory_; }
    void enter_host_call() override;
    void leave_host_call() override;

    Result create_buffer(const rhi::BufferDesc& desc, const void* initial_data, Owned<rhi::Buffer>* out) override;
    Result import_buffer(const rhi::HostBufferDesc& desc, Owned<rhi::Buffer>* out) override;
    // The current size of the buffer object `name`; false when `name` is not a buffer (any
    // more). Changes no binding.
    bool buffer_object_size(GLuint name, uint64_t* size);
    Result import_texture(const rhi::HostTextureDesc& desc, Owned<rhi::Texture>* out) override;
    // Level 0 of a host texture as import_texture found it.
    struct HostTextureLevel {
        GLint width = 0, height = 0, depth = 0;
        GLenum internal_format = 0;
    };
    // True when `name` is a texture of `target` Opal can sample as float with a mipmap
    // filter (see import_texture); *level gets its level 0. Otherwise false, with the reason
    // in `why`. Queries only what cannot raise GL errors; changes no binding.
    // *id classifies the reason: INVALID_HANDLE (no texture), TARGET_MISMATCH (another
    // target), UNSUPPORTED_FORMAT, ZERO_SIZE, HOST_TEXTURE_BASE_LEVEL, HOST_TEXTURE_INCOMPLETE.
    bool inspect_host_texture(GLuint name, GLenum target, HostTextureLevel* level, uint32_t* id, char* why,
                              size_t why_size);
    Result create_texture(const rhi::TextureDesc& desc, const rhi::TextureData* initial_data,
                          Owned<rhi::Texture>* out) override;
    Result create_sampler(const rhi::SamplerDesc& desc, Owned<rhi::Sampler>* out) override;
    Result create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc, Owned<rhi::Pipeline>* out) override;
    Result create_compute_pipeline(const rhi::ComputePipelineDesc& desc, Owned<rhi::Pipeline>* out) override;

    Result write_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint64_t size) override;
    Result read_buffer(rhi::Buffer& buffer, uint64_t offset, void* data, uint64_t size) override;
    Result read_texture(rhi::Texture& texture, uint32_t mip_level, uint32_t layer, void* data, size_t size) override;

    Result begin_frame(const opal_frame_desc& frame, rhi::Frame* out) override;
    Result end_frame() override;
    Result begin_standalone(rhi::CommandList** out) override;
    Result submit_and_wait() override;

    // ---- for the backend's own objects ----
    const GlFunctions& gl() const { return gl_; }
    core::Context& context() const { return context_; }
    const GlLimits& limits() const { return limits_; }
    const StateLimits& state_limits() const { return state_limits_; }
    GLuint push_constant_buffer() const { return push_constants_; }

    // Reads every pending GL error; the first becomes the returned failure naming `call`.
    Result check_errors(const char* call);
    // Reads pending GL errors and only logs them (a command list already holds its first error).
    void log_errors(const char* call);
    // Logs errors the host left pending (they are not Opal's) as warnings.
    void drain_host_errors();
    // Pack/unpack state for Opal's transfers: no pixel buffers, tightly packed rows.
    void prepare_pixel_transfer();
    // The framebuffer for an attachment set (textures with their selected mips and layers),
    // created on first use.
    Result framebuffer_for(const rhi::RenderPassDesc& desc, GLuint* out);
    // Drops cached framebuffers that reference `texture` (it is being destroyed or unwrapped).
    void forget_texture(GLuint texture);
    // Linked programs, compiled on first request and kept for the backend's lifetime.
    Result graphics_program(const char* vertex_shader, const char* fragment_shader, GLuint* out);
    Result compute_program(const char* compute_shader, GLuint* out);
    void label(GLenum identifier, GLuint name, const char* debug_name);

    void account_buffer(uint64_t bytes, bool add);
    void account_texture(uint64_t bytes, bool add);

private:
    struct ShaderEntry {
        const rhi::EmbeddedShader* shader;
        GLuint name;
    };
    struct ProgramEntry {
        const rhi::EmbeddedShader* first;
        const rhi::EmbeddedShader* second;  // nullptr for compute
        GLuint program;
    };
    // One attachment of a cached framebuffer: a texture's mip and layer (0 for 2D textures,
    // which are attached whole at that mip; 0 names: none).
    struct FramebufferAttachment {
        GLuint texture;
        uint32_t mip;
        uint32_t layer;
    };
    struct FramebufferEntry {
        FramebufferAttachment colors[rhi::kMaxColorTargets];
        uint32_t color_count;
        FramebufferAttachment depth;
        GLuint framebuffer;
    };

    Result check_version();
    Result shader(const char* name, rhi::ShaderStage stage, const rhi::EmbeddedShader** found, GLuint* out);
    Result link(const rhi::EmbeddedShader* first, const rhi::EmbeddedShader* second, GLuint* out);
    Result wrap_host_target(GLuint name, bool depth, uint32_t width, uint32_t height, const char* argument,
                            Owned<rhi::Texture>* out);

    core::Context& context_;
    opal_gl_backend_desc desc_;
    GlFunctions gl_;
    GlLimits limits_;
    StateLimits state_limits_;
    rhi::DeviceInfo info_;
    rhi::MemoryUsage memory_;
    GLuint push_constants_ = 0;
    uint32_t host_call_depth_ = 0;
    bool loaded_ = false;
    StateSnapshot saved_state_;

    core::Vector<ShaderEntry> shaders_;
    core::Vector<ProgramEntry> programs_;
    core::Vector<FramebufferEntry> framebuffers_;

    // Separate lists so standalone work (a bake, an upload) may run inside a frame.
    GlCommandList frame_commands_;
    GlCommandList standalone_commands_;
    bool in_frame_ = false;
    bool in_standalone_ = false;
    Owned<rhi::Texture> frame_color_;
    Owned<rhi::Texture> frame_depth_;
};

}  // namespace opal::backends::gl
