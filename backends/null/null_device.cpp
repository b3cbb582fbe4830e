// The null backend: validates every call like a real backend and renders nothing. Buffers keep
// their bytes on the CPU so transfers round-trip; textures read back as zeros.
#include "core/context.h"
#include "core/structs.h"
#include "rhi/host_resources.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

#include <cstring>

namespace opal::backends {
namespace {

using namespace rhi;

uint64_t texture_bytes(const TextureDesc& desc);

class NullBuffer final : public Buffer {
public:
    NullBuffer(const BufferDesc& desc, core::Allocator& allocator, MemoryUsage* usage)
        : Buffer(desc), bytes(&allocator), usage_(usage) {
        bytes.resize(desc.size);
        usage_->buffer_bytes += desc.size;
        ++usage_->buffer_count;
    }
    // A host buffer: no storage here and nothing counted.
    NullBuffer(const BufferDesc& desc, core::Allocator& allocator)
        : Buffer(desc, true), bytes(&allocator), usage_(nullptr) {}
    ~NullBuffer() override {
        if (!usage_) return;
        usage_->buffer_bytes -= desc_.size;
        --usage_->buffer_count;
    }
    core::Vector<unsigned char> bytes;

private:
    MemoryUsage* usage_;
};

class NullTexture final : public Texture {
public:
    NullTexture(const TextureDesc& desc, bool host, MemoryUsage* usage, bool host_texture = false)
        : Texture(desc, host, host_texture), usage_(usage) {
        if (usage_) {
            usage_->texture_bytes += texture_bytes(desc);
            ++usage_->texture_count;
        }
    }
    ~NullTexture() override {
        if (usage_) {
            usage_->texture_bytes -= texture_bytes(desc_);
            --usage_->texture_count;
        }
    }

private:
    MemoryUsage* usage_;
};

class NullSampler final : public Sampler {
public:
    explicit NullSampler(const SamplerDesc& desc) : Sampler(desc) {}
};

class NullPipeline final : public Pipeline {
public:
    explicit NullPipeline(bool compute) : Pipeline(compute) {}
};

class NullCommandList final : public CommandList {
public:
    explicit NullCommandList(core::Context& context) : context_(context) {}
    void reset() {
        status_ = OPAL_OK;
        in_pass_ = false;
    }
    void transition(Texture&, TextureState) override {}
    // Validated like the real backends: a refused pass opens too (end_render_pass closes it).
    void begin_render_pass(const RenderPassDesc& desc) override {
        RenderPassExtent extent;
        uint32_t id = OPAL_MESSAGE_NONE;
        char why[320];
        const Result result = check_render_pass(desc, in_pass_, &extent, &id, why, sizeof(why));
        if (result != OPAL_OK) fail(result, id, why);
        in_pass_ = true;
    }
    void end_render_pass() override { in_pass_ = false; }
    void set_pipeline(Pipeline&) override {}
    void set_scissor(int32_t, int32_t, uint32_t, uint32_t) override {}
    void bind_uniform_buffer(uint32_t, Buffer&, uint64_t, uint64_t) override {}
    void bind_storage_buffer(uint32_t, Buffer&, uint64_t, uint64_t) override {}
    void bind_texture(uint32_t, Texture&, Sampler&) override {}
    void bind_storage_texture(uint32_t, Texture&, uint32_t) override {}
    void push_constants(const void*, uint32_t) override {}
    void bind_vertex_buffer(Buffer&, uint64_t) override {}
    void bind_index_buffer(Buffer&, uint64_t, IndexType) override {}
    void draw(uint32_t, uint32_t, uint32_t, uint32_t) override {}
    void draw_indexed(uint32_t, uint32_t, uint32_t, int32_t, uint32_t) override {}
    void dispatch(uint32_t, uint32_t, uint32_t) override {}
    void update_buffer(Buffer& buffer, uint64_t offset, const void* data, uint32_t size) override {
        auto& null_buffer = static_cast<NullBuffer&>(buffer);
        if (offset + size <= null_buffer.bytes.size()) std::memcpy(null_buffer.bytes.data() + offset, data, size);
    }
    // Validated like the real backends; the texels are zeros either way.
    void copy_texture(Texture& source, Texture& destination, const TextureCopy& region) override {
        TextureCopy resolved;
        char why[320];
        const Result result = check_texture_copy(source, destination, region, in_pass_, &resolved, why, sizeof(why));
        if (result != OPAL_OK) fail(result, OPAL_MESSAGE_INTERNAL_RULE, why);
    }
    void generate_mips(Texture& texture) override {
        char why[320];
        const Result result = check_generate_mips(texture, in_pass_, why, sizeof(why));
        if (result != OPAL_OK) fail(result, OPAL_MESSAGE_INTERNAL_RULE, why);
    }

private:
    // The first error is kept as the status and the thread's last error; later ones change nothing.
    void fail(Result result, uint32_t id, const char* why) {
        if (status_ == OPAL_OK) status_ = core::fail(&context_, result, id, "%s", why);
    }

    core::Context& context_;
    bool in_pass_ = false;
};

uint64_t texture_bytes(const TextureDesc& desc) {
    uint64_t total = 0;
    uint32_t w = desc.width, h = desc.height, d = desc.depth;
    const uint32_t layers = desc.type == TextureType::Cube ? 6 : 1;
    for (uint32_t mip = 0; mip < desc.mip_levels; ++mip) {
        total += uint64_t(w) * h * d * layers * storage_texel_bytes(desc.format);
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
        d = d > 1 ? d / 2 : 1;
    }
    return total;
}

class NullDevice final : public Device {
public:
    explicit NullDevice(core::Context& context)
        : context_(context),
          commands_(context),
          color_(TextureDesc{TextureType::Texture2D, Format::RGBA8Unorm, 1, 1, 1, 1, kTextureColorTarget, "null.color"}, true, nullptr),
          depth_(TextureDesc{TextureType::Texture2D, Format::Depth32Float, 1, 1, 1, 1, kTextureDepthTarget, "null.depth"}, true, nullptr) {
        info_.kind = BackendKind::Null;
        std::strcpy(info_.device_name, "Opal null backend");
    }

    const DeviceInfo& info() const override { return info_; }
    MemoryUsage memory_usage() const override { return usage_; }

    Result create_buffer(const BufferDesc& desc, const void* initial_data, Owned<Buffer>* out) override {
        if (desc.size == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "buffer size is 0");
        auto buffer = core::make_owned<NullBuffer>(context_.allocator(), desc, context_.allocator(), &usage_);
        if (!buffer) return out_of_memory();
        if (initial_data) std::memcpy(buffer->bytes.data(), initial_data, desc.size);
        *out = core::owned_cast<Buffer>(std::move(buffer));
        return OPAL_OK;
    }

    Result import_buffer(const HostBufferDesc& desc, Owned<Buffer>* out) override {
        *out = nullptr;
        if (desc.handle == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                              "import_buffer: the host buffer handle is 0");
        BufferDesc wrapped;
        wrapped.size = desc.size;
        wrapped.usage = desc.usage;
        auto buffer = core::make_owned<NullBuffer>(context_.allocator(), wrapped, context_.allocator());
        if (!buffer) return out_of_memory();
        *out = core::owned_cast<Buffer>(std::move(buffer));
        return OPAL_OK;
    }

    Result import_texture(const HostTextureDesc& desc, Owned<Texture>* out) override {
        *out = nullptr;
        const char* what = desc.debug_name ? desc.debug_name : "host texture";
        if (desc.handle == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                              "%s: the host texture handle is 0", what);
        if (desc.width == 0 || desc.height == 0 || desc.depth == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "%s: the size is %ux%ux%u; every extent must be > 0", what, desc.width, desc.height,
                              desc.depth);
        TextureDesc wrapped;
        wrapped.type = desc.type;
        wrapped.format = Format::Undefined;  // the host's; nothing here reads it
        wrapped.width = desc.width;
        wrapped.height = desc.height;
        wrapped.depth = desc.depth;
        wrapped.usage = kTextureSampled;
        // Not counted: the memory is the host's.
        auto texture = core::make_owned<NullTexture>(context_.allocator(), wrapped, true, nullptr, true);
        if (!texture) return out_of_memory();
        *out = core::owned_cast<Texture>(std::move(texture));
        return OPAL_OK;
    }

    Result create_texture(const TextureDesc& desc, const TextureData*, Owned<Texture>* out) override {
        if (desc.width == 0 || desc.height == 0 || desc.depth == 0 || desc.mip_levels == 0)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "texture extent is 0");
        auto texture = core::make_owned<NullTexture>(context_.allocator(), desc, false, &usage_);
        if (!texture) return out_of_memory();
        *out = core::owned_cast<Texture>(std::move(texture));
        return OPAL_OK;
    }

    Result create_sampler(const SamplerDesc& desc, Owned<Sampler>* out) override {
        auto sampler = core::make_owned<NullSampler>(context_.allocator(), desc);
        if (!sampler) return out_of_memory();
        *out = core::owned_cast<Sampler>(std::move(sampler));
        return OPAL_OK;
    }

    Result create_graphics_pipeline(const GraphicsPipelineDesc& desc, Owned<Pipeline>* out) override {
        OPAL_TRY(check_shader(desc.vertex_shader, ShaderStage::Vertex));
        OPAL_TRY(check_shader(desc.fragment_shader, ShaderStage::Fragment));
        return make_pipeline(false, out);
    }

    Result create_compute_pipeline(const ComputePipelineDesc& desc, Owned<Pipeline>* out) override {
        OPAL_TRY(check_shader(desc.compute_shader, ShaderStage::Compute));
        return make_pipeline(true, out);
    }

    Result write_buffer(Buffer& buffer, uint64_t offset, const void* data, uint64_t size) override {
        auto& null_buffer = static_cast<NullBuffer&>(buffer);
        OPAL_TRY(check_writable(buffer, "write_buffer"));
        OPAL_TRY(check_range(null_buffer, offset, size));
        std::memcpy(null_buffer.bytes.data() + offset, data, size);
        return OPAL_OK;
    }

    Result read_buffer(Buffer& buffer, uint64_t offset, void* data, uint64_t size) override {
        auto& null_buffer = static_cast<NullBuffer&>(buffer);
        OPAL_TRY(check_writable(buffer, "read_buffer"));  // no bytes to read: like Vulkan
        OPAL_TRY(check_range(null_buffer, offset, size));
        std::memcpy(data, null_buffer.bytes.data() + offset, size);
        return OPAL_OK;
    }

    Result read_texture(Texture& texture, uint32_t, uint32_t, void* data, size_t size) override {
        if (texture.is_host_texture())  // as GL and Vulkan: the host reads its own textures
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE,
                              "read_texture: the texture is the host's (import_texture); the host reads it itself");
        std::memset(data, 0, size);
        return OPAL_OK;
    }

    Result begin_frame(const opal_frame_desc& frame, Frame* out) override {
        // The null backend takes no targets, but still refuses anything it cannot identify.
        const void* chained = nullptr;
        OPAL_TRY(rhi::find_backend_struct(context_, BackendKind::Null, frame.header.next, "frame->header.next",
                                          rhi::BackendStruct::FrameTargets, false, &chained));
        commands_.reset();
        out->commands = &commands_;
        out->targets = FrameTargets{&color_, &depth_, 1, 1};
        return OPAL_OK;
    }

    Result end_frame() override { return commands_.status(); }

    Result begin_standalone(CommandList** out) override {
        commands_.reset();
        *out = &commands_;
        return OPAL_OK;
    }

    Result submit_and_wait() override { return commands_.status(); }

private:
    Result out_of_memory() {
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory");
    }

    Result check_shader(const char* name, ShaderStage stage) {
        const EmbeddedShader* shader = nullptr;
        return find_stage_shader(context_, name, stage, &shader);
    }

    Result make_pipeline(bool compute, Owned<Pipeline>* out) {
        auto pipeline = core::make_owned<NullPipeline>(context_.allocator(), compute);
        if (!pipeline) return out_of_memory();
        *out = core::owned_cast<Pipeline>(std::move(pipeline));
        return OPAL_OK;
    }

    // Host buffers are only bound, never written or read back (rhi.h, HostBufferDesc).
    Result check_writable(const Buffer& buffer, const char* what) {
        if (!buffer.is_host_buffer()) return OPAL_OK;
        return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "%s: the buffer belongs to the host; Opal only binds host buffers", what);
    }

    Result check_range(const NullBuffer& buffer, uint64_t offset, uint64_t size) {
        if (offset > buffer.bytes.size() || size > buffer.bytes.size() - offset)
            return core::fail(&context_, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "range %llu+%llu exceeds the %zu-byte buffer", (unsigned long long)offset,
                              (unsigned long long)size, buffer.bytes.size());
        return OPAL_OK;
    }

    core::Context& context_;
    DeviceInfo info_;
    MemoryUsage usage_;  // declared before the textures that report into it
    NullCommandList commands_;
    NullTexture color_;
    NullTexture depth_;
};

}  // namespace

Result create_null_device(core::Context& context, core::Owned<Device>* out) {
    auto device = core::make_owned<NullDevice>(context.allocator(), context);
    if (!device)
        return core::fail(&context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory");
    *out = core::owned_cast<Device>(std::move(device));
    return OPAL_OK;
}

}  // namespace opal::backends
