// The Vulkan 1.3 backend: an rhi::Device over the host's VkDevice (opal_vulkan.h).
//
// Ownership: the host owns the instance, device, queue and its frame command buffers; the
// backend owns what it creates (memory blocks, buffers, images, views, samplers, pipelines, the
// command pools of its blocking and standalone work). Resources keep a pointer to their VulkanDevice, which outlives
// them (the C ABI destroys a backend's objects before the backend).
//
// Layouts and last uses are tracked per buffer and per texture subresource (mip and layer) at
// record time; vulkan_sync.h derives every barrier from them. This is correct
// because Opal's command buffers execute in the order they were recorded (the host promises that
// for frames; standalone and blocking work is submitted and waited on at once).
#pragma once

#include "vulkan_functions.h"
#include "vulkan_memory.h"
#include "vulkan_sync.h"

#include "core/allocator.h"
#include "rhi/rhi.h"

#include <opal/opal_vulkan.h>

namespace opal::core { class Context; }

namespace opal::backends::vulkan {

class VulkanDevice;
using core::Owned;

// The most mip levels any texture may have (a 32768^2 texture has 16).
constexpr uint32_t kMaxMipLevels = 16;
// What generate_mips needs of a format: a linear blit from one mip of the image to another.
constexpr VkFormatFeatureFlags kMipGenerationFeatures =
    VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;

class VulkanBuffer final : public rhi::Buffer {
public:
    // `host`: a host VkBuffer (import_buffer), not destroyed and without memory of ours.
    VulkanBuffer(VulkanDevice& device, const rhi::BufferDesc& desc, bool host = false)
        : rhi::Buffer(desc, host), device_(&device) {}
    ~VulkanBuffer() override;

    VulkanDevice* device_;
    VkBuffer buffer = VK_NULL_HANDLE;
    MemoryAllocation memory;  // none for host buffers
    void* mapped = nullptr;  // persistently mapped when the memory is host-visible and coherent
    bool counted = false;    // included in memory_usage()
    SyncState sync;          // at the end of what has been recorded (not tracked for host buffers)
    // update_buffer's bytes [dirty_begin, dirty_end) written in command-list batch `dirty_batch`
    // with no barrier recorded since: a later update of other bytes needs none either.
    uint64_t dirty_batch = 0;
    uint64_t dirty_begin = 0;
    uint64_t dirty_end = 0;
};

// Every later read of `buffer` a barrier after a write must reach: its usage's, and the CPU's
// when it is mapped (read_buffer copies mapped memory directly).
inline Access buffer_read_scope(const VulkanBuffer& buffer) {
    Access reads = buffer_reads(buffer.desc().usage);
    if (buffer.mapped) {
        reads.stages |= VK_PIPELINE_STAGE_HOST_BIT;
        reads.access |= VK_ACCESS_HOST_READ_BIT;
    }
    return reads;
}

class VulkanTexture final : public rhi::Texture {
public:
    // `host_texture`: a host image and view (import_texture), neither destroyed nor counted,
    // whose layout is the host's and never changes.
    VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc, bool host_target, bool host_texture = false);
    ~VulkanTexture() override;

    // The layout and last use of one subresource at the end of what has been recorded.
    struct Subresource {
        VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
        SyncState sync;
    };
    // Mip `mip` of array layer `layer` (a cube face; 0 for 2D and 3D textures: a 3D mip is one
    // subresource, whose barriers cover all its slices).
    Subresource& at(uint32_t mip, uint32_t layer) { return subresources_[mip * layers + layer]; }
    const Subresource& at(uint32_t mip, uint32_t layer) const { return subresources_[mip * layers + layer]; }
    // True, with the layout in *out, when every subresource is in one layout.
    bool one_layout(VkImageLayout* out) const;
    // True when some subresource was uploaded, rendered or written (is not UNDEFINED).
    bool has_contents() const;
    // The range of `range` with VK_REMAINING_* resolved against this texture.
    ImageRange resolve(const ImageRange& range) const;

    VulkanDevice* device_;
    VkImage image = VK_NULL_HANDLE;
    MemoryAllocation memory;  // none for host targets
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkImageView sampled_view = VK_NULL_HANDLE;     // every mip; 2D, 3D or cube; depth aspect for depth
    VkImageView attachment_view = VK_NULL_HANDLE;  // mip 0, layer 0 (colour/depth targets)
    // Attachment views of other mips and layers (a 3D slice is a layer here), each made at the
    // first render pass that selects it.
    struct AttachmentView {
        uint32_t mip;
        uint32_t layer;
        VkImageView view;
    };
    core::Vector<AttachmentView> attachment_views;
    VkImageView storage_views[kMaxMipLevels] = {};  // one mip each (storage textures)
    uint32_t layers = 1;  // array layers: 6 for cubes, else 1
    uint64_t counted_bytes = 0;  // included in memory_usage() when non-zero
    VkFormatFeatureFlags host_features = 0;  // host textures: the optimal-tiling features of `format`

private:
    // Host textures: subresource 0 holds the host's layout and is not tracked.
    Subresource subresources_[kMaxMipLevels * 6];
};

// Queues in `batch` the barriers (and layout changes) the subresources of `range` need before
// `next`: one for each run of consecutive mips whose subresources share a layout and last use
// (the whole texture when all do), else one per subresource.
void use_texture(BarrierBatch& batch, VulkanTexture& texture, const Access& next, const ImageRange& range = {});
// Records that `use` of the subresources of `range` happened (after the barriers it needed).
void record_texture_use(VulkanTexture& texture, const Access& use, const ImageRange& range = {});

class VulkanSampler final : public rhi::Sampler {
public:
    VulkanSampler(VulkanDevice& device, const rhi::SamplerDesc& desc) : rhi::Sampler(desc), device_(&device) {}
    ~VulkanSampler() override;

    VulkanDevice* device_;
    VkSampler sampler = VK_NULL_HANDLE;
};

class VulkanPipeline final : public rhi::Pipeline {
public:
    VulkanPipeline(VulkanDevice& device, bool compute, const rhi::BindingLayout& binding_layout)
        : rhi::Pipeline(compute), device_(&device), bindings(binding_layout) {}
    ~VulkanPipeline() override;

    VulkanDevice* device_;
    rhi::BindingLayout bindings;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    uint32_t vertex_stride = 0;  // 0: the pipeline reads no vertex buffer
    char name[96] = {};  // the debug name or the first shader's, for messages
};

// What is bound at one binding number, waiting to be pushed at the next draw or dispatch.
struct BoundResource {
    bool bound = false;
    rhi::BindingType type = rhi::BindingType::UniformBuffer;
    VulkanBuffer* buffer = nullptr;
    uint64_t offset = 0;
    uint64_t size = 0;
    VulkanTexture* texture = nullptr;
    VulkanSampler* sampler = nullptr;
    uint32_t mip_level = 0;
};

class VulkanCommandList final : public rhi::CommandList {
public:
    explicit VulkanCommandList(VulkanDevice& device);

    // Starts recording into `command_buffer` (already in the recording state).
    void reset(VkCommandBuffer command_buffer, bool frame);
    VkCommandBuffer command_buffer() const { return command_buffer_; }
    bool in_render_pass() const { return in_render_pass_; }
    // True once any command was recorded since reset().
    bool recorded() const { return recorded_; }
    // The first recording error's message (status() holds its code).
    const char* error_message() const { return error_message_; }
    uint32_t error_id() const { return error_id_; }
    // Queues the barriers the subresources of `range` need before `next` (vulkan_sync.h);
    // recorded by the next command, or by flush_barriers().
    void use_image(VulkanTexture& texture, const Access& next, const ImageRange& range = {});
    // Records the queued barriers (before the command that needs them, and before the command
    // buffer ends).
    void flush_barriers();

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

private:
    // Records the first error (reported through core::fail) and ignores later commands.
    void record_error(core::Result result, uint32_t id, const char* format, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 4, 5)))
#endif
        ;
    bool usable(const char* command);
    void bind(uint32_t binding, const BoundResource& resource, const char* command);
    // Pushes the current pipeline's descriptors; false (with the error recorded) when one is
    // missing, of the wrong type or in a layout it cannot be read in.
    bool flush_bindings(const char* command);
    // Records the reads of the bound vertex and index buffers (at each draw).
    void record_vertex_reads();
    // The view of mip `mip`, layer `layer` of a colour or depth target (made on first use);
    // VK_NULL_HANDLE, with the error recorded, when it cannot be made.
    VkImageView attachment_view(VulkanTexture& texture, uint32_t mip, uint32_t layer);

    VulkanDevice& device_;
    VkCommandBuffer command_buffer_ = VK_NULL_HANDLE;
    bool frame_ = false;
    bool in_render_pass_ = false;
    bool recorded_ = false;
    VulkanPipeline* pipeline_ = nullptr;
    bool bindings_dirty_ = true;
    // The bound vertex and index ranges, so draws that would read past them are refused
    // (Opal does not require robustBufferAccess from the host's device).
    uint64_t vertex_bytes_ = 0;  // from the bound offset to the buffer's end; 0: none bound
    uint64_t index_bytes_ = 0;
    uint32_t index_size_ = 0;
    VulkanBuffer* vertex_buffer_ = nullptr;
    VulkanBuffer* index_buffer_ = nullptr;
    BarrierBatch barriers_;
    uint64_t batch_id_ = 0;  // VulkanDevice::new_batch_id(), renewed at each flush_barriers
    BoundResource bound_[rhi::kMaxBindings] = {};
    VulkanTexture* depth_attachment_ = nullptr;  // of the open render pass
    bool depth_read_only_ = false;
    bool mirror_winding_ = false;
    char error_message_[256] = {};
    uint32_t error_id_ = OPAL_MESSAGE_NONE;
};

class VulkanDevice final : public rhi::Device {
public:
    VulkanDevice(core::Context& context, const opal_vulkan_backend_desc& desc);
    ~VulkanDevice() override;

    core::Result initialize();

    const rhi::DeviceInfo& info() const override { return info_; }
    rhi::MemoryUsage memory_usage() const override { return usage_; }

    core::Result create_buffer(const rhi::BufferDesc& desc, const void* initial_data, Owned<rhi::Buffer>* out) override;
    core::Result import_buffer(const rhi::HostBufferDesc& desc, Owned<rhi::Buffer>* out) override;
    core::Result import_texture(const rhi::HostTextureDesc& desc, Owned<rhi::Texture>* out) override;
    core::Result create_texture(const rhi::TextureDesc& desc, const rhi::TextureData* initial_data,
                                Owned<rhi::Texture>* out) override;
    core::Result create_sampler(const rhi::SamplerDesc& desc, Owned<rhi::Sampler>* out) override;
    core::Result create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc, Owned<rhi::Pipeline>* out) override;
    core::Result create_compute_pipeline(const rhi::ComputePipelineDesc& desc, Owned<rhi::Pipeline>* out) override;

    core::Result write_buffer(rhi::Buffer& buffer, uint64_t offset, const void* data, uint64_t size) override;
    core::Result read_buffer(rhi::Buffer& buffer, uint64_t offset, void* data, uint64_t size) override;
    core::Result read_texture(rhi::Texture& texture, uint32_t mip_level, uint32_t layer, void* data,
                              size_t size) override;

    core::Result begin_frame(const opal_frame_desc& frame, rhi::Frame* out) override;
    core::Result end_frame() override;
    void abandon_frame() override { frame_abandoned_ = true; }
    core::Result begin_standalone(rhi::CommandList** out) override;
    core::Result submit_and_wait() override;

    core::Context& context() const { return context_; }
    const Functions& vk() const { return vk_; }
    VkDevice device() const { return desc_.device; }
    const VkAllocationCallbacks* allocator() const { return desc_.allocation_callbacks; }
    VkPipelineCache pipeline_cache() const { return desc_.pipeline_cache; }
    const VkPhysicalDeviceLimits& limits() const { return properties_.limits; }
    // Makes a view of one mip and layer of a colour or depth target, for rendering.
    core::Result create_attachment_view(VulkanTexture& texture, uint32_t mip, uint32_t layer, VkImageView* out);
    // Optimal-tiling features of an RHI format on this device (queried once at creation).
    VkFormatFeatureFlags format_features(rhi::Format format) const {
        const uint32_t index = static_cast<uint32_t>(format);
        return index < kFormatCount ? format_features_[index] : 0;
    }

    // Memory accounting, called by resource constructors/destructors.
    void track_buffer(int64_t sign, uint64_t bytes);
    void track_texture(int64_t sign, uint64_t bytes);

    // Allocates memory for a buffer or (with `buffer` VK_NULL_HANDLE) an optimal-tiling image
    // (vulkan_memory.h) and binds it: `required` flags must all be present; `preferred` ones are
    // used when some type offers them.
    core::Result bind_memory(VkBuffer buffer, VkImage image, VkMemoryPropertyFlags required,
                             VkMemoryPropertyFlags preferred, const char* what, MemoryAllocation* out);
    // Returns memory at once (for staging buffers, whose blocking use has completed).
    void free_memory(const MemoryAllocation& allocation) { memory_.free(allocation); }
    // A fresh id for a command list's barrier batch (VulkanBuffer::dirty_batch).
    uint64_t new_batch_id() { return ++batch_ids_; }
    // Names a Vulkan object for the validation layer and captures (no-op without debug utils).
    void set_name(VkObjectType type, uint64_t handle, const char* name) const;

    // Blocking one-shot work on the backend's own command buffer: begin records, finish submits
    // on the host's queue and waits on a fence. Both fail cleanly (nothing left recording). The
    // barriers of that work are queued in blocking_barriers_, which finish records first.
    core::Result begin_blocking(VkCommandBuffer* out);
    core::Result finish_blocking();
    // Waits until the queue has finished everything submitted to it (for blocking transfers of
    // resources the GPU may still use).
    core::Result wait_queue_idle();

    bool recording_open() const { return frame_open_ || standalone_open_; }

    // Destroys `handle` (a VkImage, VkImageView, VkBuffer, VkDeviceMemory, VkSampler, VkPipeline,
    // VkPipelineLayout or VkDescriptorSetLayout this backend created) once no command buffer
    // Opal recorded into can still execute (opal_vulkan.h, FRAMES IN FLIGHT): at once while no
    // host frame was ever recorded, else when a frame index frames_in_flight past the newest
    // one seen arrives, or when the backend is destroyed.
    void release(VkObjectType type, uint64_t handle);
    template <typename Handle>
    void release(VkObjectType type, Handle handle) {
        release(type, reinterpret_cast<uint64_t>(handle));
    }
    // Likewise for memory: a block's sub-range returns to its block, dedicated memory is freed.
    void release(const MemoryAllocation& memory);
    // Objects waiting in the release queue (for tests).
    size_t pending_releases() const { return retired_.size(); }
    // Memory blocks held by the sub-allocator (for tests).
    size_t memory_blocks() const { return memory_.block_count(); }

private:
    core::Result create_texture_views(VulkanTexture& texture);
    core::Result upload_texture(VulkanTexture& texture, const rhi::TextureData& data);
    // Copies `size` bytes between `staging` (at 0) and `buffer` (at `offset`): into the buffer
    // when `upload`, else out of it.
    core::Result copy_buffer_blocking(VkBuffer staging, VulkanBuffer& buffer, uint64_t offset, uint64_t size, bool upload);
    core::Result create_pipeline_layout(const rhi::BindingLayout& bindings, const char* name, VulkanPipeline& pipeline);
    core::Result create_shader_module(const char* name, rhi::ShaderStage stage, VkShaderModule* out);
    core::Result wrap_host_image(const opal_vulkan_image& image, rhi::Format format, bool depth,
                                 Owned<VulkanTexture>* out);
    // Checks a frame's frame_index against the backend's pacing and destroys what the frames
    // completed since allow.
    core::Result advance_frame(uint64_t frame_index);
    struct Released;
    void destroy_object(const Released& released);
    void destroy_released(uint64_t up_to_frame);  // releases tagged <= up_to_frame
    void enqueue(const Released& released);


    core::Context& context_;
    opal_vulkan_backend_desc desc_;
    Functions vk_;
    VkPhysicalDeviceProperties properties_ = {};
    VkPhysicalDeviceMemoryProperties memory_properties_ = {};
    static constexpr uint32_t kFormatCount = static_cast<uint32_t>(rhi::Format::Depth32FloatStencil8) + 1;
    VkFormatFeatureFlags format_features_[kFormatCount] = {};
    rhi::DeviceInfo info_;
    rhi::MemoryUsage usage_;

    MemoryAllocator memory_;
    // One pool per command buffer, each reset whole before it records again.
    VkCommandPool blocking_pool_ = VK_NULL_HANDLE;
    VkCommandPool standalone_pool_ = VK_NULL_HANDLE;
    VkCommandBuffer blocking_commands_ = VK_NULL_HANDLE;
    VkCommandBuffer standalone_commands_ = VK_NULL_HANDLE;
    BarrierBatch blocking_barriers_;
    uint64_t batch_ids_ = 0;
    VkFence fence_ = VK_NULL_HANDLE;
    bool blocking_open_ = false;

    VulkanCommandList frame_list_;
    VulkanCommandList standalone_list_;
    bool frame_open_ = false;
    bool frame_abandoned_ = false;  // abandon_frame() since begin_frame
    bool standalone_open_ = false;
    Owned<VulkanTexture> frame_color_;
    Owned<VulkanTexture> frame_depth_;
    VkImageLayout frame_color_before_ = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImageLayout frame_depth_before_ = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImageLayout frame_color_after_ = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImageLayout frame_depth_after_ = VK_IMAGE_LAYOUT_UNDEFINED;

    struct Released {
        uint64_t frame;   // the newest frame index seen when it was released
        uint64_t handle;  // VK_OBJECT_TYPE_DEVICE_MEMORY: unused, `memory` says what to free
        VkObjectType type;
        MemoryAllocation memory;
    };
    core::Vector<Released> retired_;
    uint64_t newest_frame_ = 0;   // the newest frame_index seen (0: none, or no pacing)
    bool frames_recorded_ = false;  // begin_frame ever succeeded
};

}  // namespace opal::backends::vulkan
