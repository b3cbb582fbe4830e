// The render hardware interface: what modules draw with and what every backend implements once.
//
// Conventions shared by all backends (docs/ARCHITECTURE.md explains the choices):
// - Image rows: texel row 0 is where normalised-device y = -1 lands, on GL and Vulkan alike, so
//   the same projection gives byte-identical images; read_texture returns rows from row 0 up.
// - Front faces are counter-clockwise in NDC with +y up (GL's rule); the Vulkan backend maps it.
// - Resources are bound by binding number in one namespace (shaders use OPAL_BINDING(n) from
//   src/shaders/opal_bindings.glsl): uniform buffers, storage buffers, sampled textures and
//   storage images share the numbers 0..kMaxBindings-1. Per-draw constants (<= 128 bytes, vec4
//   aligned members only) go through push_constants().
// - Hazards: command lists insert the barriers each use needs (Vulkan derives each from the
//   previous use of the buffer, or of the texture's mip and layer); modules declare a texture's
//   next use with transition() before a render pass that samples it, and a draw may not sample a
//   texture written since (nor one whose mips or layers are in different states). Storage
//   buffers are written by compute shaders only (graphics shaders read them); storage textures
//   likewise.
// - Lifetime: objects are destroyed by dropping their Owned<> handle; on Vulkan the GPU must be
//   done with them (the C ABI documents this for hosts).
#pragma once

#include "core/allocator.h"
#include "core/result.h"

#include <opal/opal.h>

#include <cstddef>
#include <cstdint>

namespace opal::core { class Context; }

namespace opal::rhi {

using core::Owned;
using core::Result;

constexpr uint32_t kMaxBindings = 12;
constexpr uint32_t kMaxColorTargets = 4;
constexpr uint32_t kMaxVertexAttributes = 8;
constexpr uint32_t kMaxPushConstantBytes = 128;

enum class BackendKind : uint32_t { Null = OPAL_BACKEND_TYPE_NULL, GL = OPAL_BACKEND_TYPE_GL, Vulkan = OPAL_BACKEND_TYPE_VULKAN };

enum class Format : uint32_t {
    Undefined,
    RGBA8Unorm,
    RGBA8Srgb,
    BGRA8Unorm,
    BGRA8Srgb,
    RGBA16Float,
    RGBA32Float,
    R32Float,
    Depth16,
    Depth24Stencil8,
    Depth32Float,
    Depth32FloatStencil8,
};

bool is_depth_format(Format format);
bool has_stencil(Format format);
// Bytes of one texel as read_texture returns it (depth formats read back as 32-bit float).
uint32_t readback_texel_bytes(Format format);
// Bytes of one texel in GPU memory (for memory accounting).
uint32_t storage_texel_bytes(Format format);
const char* format_name(Format format);
// The extent of mip `mip` of a side of `extent` texels: extent >> mip, at least 1.
uint32_t mip_extent(uint32_t extent, uint32_t mip);

// ---- buffers ----------------------------------------------------------------------------------

enum BufferUsage : uint32_t {
    kBufferVertex = 1u << 0,
    kBufferIndex = 1u << 1,
    kBufferUniform = 1u << 2,
    kBufferStorage = 1u << 3,
    kBufferTransferSource = 1u << 4,      // staging
    kBufferTransferDestination = 1u << 5, // update_buffer / write_buffer target
};

struct BufferDesc {
    uint64_t size = 0;
    uint32_t usage = 0;  // BufferUsage bits
    const char* debug_name = nullptr;
};

class Buffer {
public:
    virtual ~Buffer() = default;
    const BufferDesc& desc() const { return desc_; }
    // True for a host buffer wrapped by Device::import_buffer (Opal reads it, never writes or
    // frees it).
    bool is_host_buffer() const { return host_buffer_; }

protected:
    explicit Buffer(const BufferDesc& desc, bool host_buffer = false) : desc_(desc), host_buffer_(host_buffer) {}
    BufferDesc desc_;
    bool host_buffer_;
};

// A buffer the host owns, for Device::import_buffer: a GL buffer name or a VkBuffer (as a
// 64-bit handle). Opal only reads it (vertex, index and storage bindings): write_buffer and
// update_buffer refuse it, read_buffer works on GL only (Vulkan refuses: the host's VkBuffer
// need not allow transfers), and dropping the wrapper leaves it alone.
struct HostBufferDesc {
    uint64_t handle = 0;
    // Bytes Opal may read from offset 0. GL: 0 = the buffer's whole current size (queried),
    // else at most that; Vulkan: required (a VkBuffer's size cannot be queried); Null: 0 =
    // unknown.
    uint64_t size = 0;
    uint32_t usage = 0;  // kBufferVertex, kBufferIndex and/or kBufferStorage
    const char* debug_name = nullptr;
};

// ---- textures and samplers --------------------------------------------------------------------

enum class TextureType : uint32_t { Texture2D, Texture3D, Cube };

// Colour targets may be 2D, cube or 3D textures and depth targets 2D or cube ones, with any
// number of mips: a render pass attaches one mip of one layer (ColorAttachment::mip, ::layer).
enum TextureUsage : uint32_t {
    kTextureSampled = 1u << 0,
    kTextureColorTarget = 1u << 1,
    kTextureDepthTarget = 1u << 2,
    kTextureStorage = 1u << 3,
    // CommandList::generate_mips may fill its mips: colour formats only (create_texture refuses a
    // depth format); on Vulkan the format must support linear filtering and blits
    // (VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT, BLIT_SRC, BLIT_DST), else
    // create_texture returns OPAL_ERROR_UNSUPPORTED with OPAL_MESSAGE_UNSUPPORTED_FORMAT. Every
    // Vulkan image already allows transfers, so the flag adds no image usage.
    kTextureGenerateMips = 1u << 4,
};

struct TextureDesc {
    TextureType type = TextureType::Texture2D;
    Format format = Format::RGBA8Unorm;
    uint32_t width = 1;
    uint32_t height = 1;
    uint32_t depth = 1;       // Texture3D only; 1 otherwise
    uint32_t mip_levels = 1;
    uint32_t usage = kTextureSampled;  // TextureUsage bits
    const char* debug_name = nullptr;
};

// Where a texture is used next; Vulkan turns these into layouts and barriers, GL into
// glMemoryBarrier where needed.
enum class TextureState : uint32_t { Undefined, Sampled, ColorTarget, DepthTarget, DepthReadOnly, Storage, TransferSource, TransferDestination };

class Texture {
public:
    virtual ~Texture() = default;
    const TextureDesc& desc() const { return desc_; }
    // True for textures whose memory Opal does not own: host render targets wrapped for one
    // frame, and host textures wrapped by Device::import_texture.
    bool is_host_target() const { return host_target_; }
    // True for a host texture wrapped by Device::import_texture: sampled only, in a layout the
    // host keeps (transition accepts only Sampled and records nothing for it).
    bool is_host_texture() const { return host_texture_; }

protected:
    Texture(const TextureDesc& desc, bool host_target, bool host_texture = false)
        : desc_(desc), host_target_(host_target || host_texture), host_texture_(host_texture) {}
    TextureDesc desc_;
    bool host_target_;
    bool host_texture_;
};

// A texture the host owns, for Device::import_texture. Opal only samples it (bind_texture):
// it never writes, transitions, reads back or frees it, and dropping the wrapper leaves it alone.
struct HostTextureDesc {
    TextureType type = TextureType::Texture3D;  // the type the caller samples it as
    // GL: the texture name. Vulkan: the VkImage. Null: any non-zero value.
    uint64_t handle = 0;
    // Vulkan: the VkImageView (of `type`, colour aspect) Opal samples through; GL and Null: 0.
    uint64_t view = 0;
    // Vulkan: the view's VkFormat and the layout the image is in whenever Opal's work runs on
    // the GPU (VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL or VK_IMAGE_LAYOUT_GENERAL); GL and
    // Null: 0.
    int32_t vk_format = 0;
    int32_t vk_layout = 0;
    // Level 0's size. GL: 0 = as queried, else must equal it; Vulkan and Null: required.
    uint32_t width = 0;
    uint32_t height = 0;
    uint32_t depth = 0;
    // Names the argument in messages (e.g. "desc->gl_texture").
    const char* debug_name = nullptr;
};

// Initial contents for create_texture: `data` holds mip 0 of every layer/slice, rows tightly
// packed in texel row order (2D: height rows; 3D: depth slices of height rows; cube: 6 faces in
// +X, -X, +Y, -Y, +Z, -Z order). Texel layout as readback_texel_bytes except depth (not allowed).
struct TextureData {
    const void* data = nullptr;
    size_t size = 0;
};

enum class Filter : uint32_t { Nearest, Linear };
enum class AddressMode : uint32_t { Repeat, ClampToEdge, MirroredRepeat };

struct SamplerDesc {
    Filter min_filter = Filter::Linear;
    Filter mag_filter = Filter::Linear;
    Filter mip_filter = Filter::Nearest;
    AddressMode address_u = AddressMode::ClampToEdge;
    AddressMode address_v = AddressMode::ClampToEdge;
    AddressMode address_w = AddressMode::ClampToEdge;
};

class Sampler {
public:
    virtual ~Sampler() = default;
    const SamplerDesc& desc() const { return desc_; }

protected:
    explicit Sampler(const SamplerDesc& desc) : desc_(desc) {}
    SamplerDesc desc_;
};

// ---- shaders and pipelines --------------------------------------------------------------------

enum class ShaderStage : uint32_t { Vertex, Fragment, Compute };

// One shader compiled into the library by the build (src/shaders/embed_shaders.py): the GL
// variant's preprocessed GLSL and the Vulkan variant's SPIR-V.
struct EmbeddedShader {
    const char* name;          // path below src/, e.g. "diagnostics/shaders/lit_mesh.vert"
    ShaderStage stage;
    const char* glsl;          // NUL-terminated, includes resolved
    const uint32_t* spirv;
    size_t spirv_words;
};

// "vertex", "fragment" or "compute", for messages.
const char* shader_stage_name(ShaderStage stage);

// Looks an embedded shader up by name; nullptr when the build has no such shader.
const EmbeddedShader* find_shader(const char* name);

// The embedded shader `name` for `stage`, or a failure naming what is wrong (NULL name, no such
// shader, wrong stage). Every backend's pipeline creation starts here.
Result find_stage_shader(const core::Context& context, const char* name, ShaderStage stage,
                         const EmbeddedShader** out);

enum StageBits : uint32_t { kStageVertex = 1u << 0, kStageFragment = 1u << 1, kStageCompute = 1u << 2 };

enum class BindingType : uint32_t { UniformBuffer, StorageBuffer, SampledTexture, StorageTexture };

struct BindingSlot {
    uint32_t binding = 0;
    BindingType type = BindingType::UniformBuffer;
    uint32_t stages = 0;  // StageBits
    // StorageTexture only: the texel format the shader declares (rgba32f, r32f, rgba16f, rgba8).
    Format storage_format = Format::Undefined;
};

struct BindingLayout {
    BindingSlot slots[kMaxBindings] = {};
    uint32_t slot_count = 0;
    uint32_t push_constant_bytes = 0;  // <= kMaxPushConstantBytes, multiple of 16
    uint32_t push_constant_stages = 0;  // StageBits
};

enum class VertexFormat : uint32_t { Float1, Float2, Float3, Float4, UByte4Norm };

struct VertexAttribute {
    uint32_t location = 0;
    VertexFormat format = VertexFormat::Float3;
    uint32_t offset = 0;
};

struct VertexLayout {
    uint32_t stride = 0;  // 0 with attribute_count 0: no vertex buffer (vertex-id driven)
    VertexAttribute attributes[kMaxVertexAttributes] = {};
    uint32_t attribute_count = 0;
};

enum class Topology : uint32_t { TriangleList, TriangleStrip, LineList, PointList };
enum class CompareOp : uint32_t { Never, Less, LessEqual, Greater, GreaterEqual, Equal, NotEqual, Always };
enum class CullMode : uint32_t { None, Back, Front };
enum class BlendFactor : uint32_t { Zero, One, SrcColor, OneMinusSrcColor, DstColor, OneMinusDstColor, SrcAlpha, OneMinusSrcAlpha, DstAlpha, OneMinusDstAlpha };
enum class BlendOp : uint32_t { Add, Subtract, ReverseSubtract, Min, Max };

enum ColorMask : uint32_t { kColorR = 1, kColorG = 2, kColorB = 4, kColorA = 8, kColorAll = 15 };

struct BlendState {
    bool enable = false;
    BlendFactor src_color = BlendFactor::One;
    BlendFactor dst_color = BlendFactor::Zero;
    BlendOp color_op = BlendOp::Add;
    BlendFactor src_alpha = BlendFactor::One;
    BlendFactor dst_alpha = BlendFactor::Zero;
    BlendOp alpha_op = BlendOp::Add;
    uint32_t write_mask = kColorAll;
};

struct GraphicsPipelineDesc {
    const char* vertex_shader = nullptr;    // EmbeddedShader name
    const char* fragment_shader = nullptr;  // EmbeddedShader name
    VertexLayout vertex_layout;
    Topology topology = Topology::TriangleList;
    BindingLayout bindings;
    uint32_t color_count = 1;
    Format color_formats[kMaxColorTargets] = {};
    BlendState blend[kMaxColorTargets] = {};
    Format depth_format = Format::Undefined;  // Undefined: no depth attachment
    bool depth_test = false;
    bool depth_write = false;
    CompareOp depth_compare = CompareOp::Less;
    CullMode cull = CullMode::None;
    const char* debug_name = nullptr;
};

struct ComputePipelineDesc {
    const char* compute_shader = nullptr;
    BindingLayout bindings;
    const char* debug_name = nullptr;
};

class Pipeline {
public:
    virtual ~Pipeline() = default;
    bool is_compute() const { return compute_; }

protected:
    explicit Pipeline(bool compute) : compute_(compute) {}
    bool compute_;
};

// ---- command recording ------------------------------------------------------------------------

enum class LoadOp : uint32_t { Load, Clear, DontCare };

// An attachment is one 2D image: mip `mip` of layer `layer` of its texture. The layer is the
// cube face (0..5, +X, -X, +Y, -Y, +Z, -Z) of a cube texture, the z slice (below the selected
// mip's depth) of a 3D colour target, and 0 for a 2D texture; a host frame target has only mip 0,
// layer 0. A clear or load covers that image only: other mips, faces and slices keep their texels.
struct ColorAttachment {
    Texture* texture = nullptr;
    LoadOp load = LoadOp::Load;
    float clear_color[4] = {0, 0, 0, 0};
    uint32_t mip = 0;
    uint32_t layer = 0;
};

struct DepthAttachment {
    Texture* texture = nullptr;  // nullptr: no depth
    LoadOp load = LoadOp::Load;
    float clear_depth = 1.0f;
    bool read_only = false;      // depth test without writes; the texture may be sampled meanwhile
    uint32_t mip = 0;
    uint32_t layer = 0;          // cube face of a cube depth target, else 0
};

struct Viewport {
    float x = 0, y = 0, width = 0, height = 0;  // width 0: the whole attachment (its selected mip)
    float min_depth = 0, max_depth = 1;
};

// Rules (rhi::check_render_pass, applied by every backend): 1..kMaxColorTargets colour
// attachments or none with a depth attachment; each texture non-NULL, created with the target
// usage of its kind (colour formats as colour, depth formats as depth) and with the selected mip
// and layer; all selected mips of one extent; a read-only depth attachment is not cleared; the
// viewport is 0x0 or positive with depths in [0, 1]. Not inside another render pass.
struct RenderPassDesc {
    ColorAttachment colors[kMaxColorTargets];
    uint32_t color_count = 0;
    DepthAttachment depth;
    Viewport viewport;
    // Mirror the front-face rule (the projection flips handedness); see opal_frame_desc.
    bool mirror_winding = false;
    // GL only: the clip-space depth range of the projection used in this pass.
    opal_clip_depth clip_depth = OPAL_CLIP_DEPTH_BACKEND_DEFAULT;
};

enum class IndexType : uint32_t { Uint16, Uint32 };

// A rectangle of one mip copied by CommandList::copy_texture. Width/height 0: the rest of the
// source mip from (src_x, src_y).
struct TextureCopy {
    uint32_t src_x = 0, src_y = 0, dst_x = 0, dst_y = 0, width = 0, height = 0;
    uint32_t src_mip = 0, dst_mip = 0;
};

// Checks a copy_texture against its rules (CommandList::copy_texture) and resolves width and
// height 0; every backend's command list starts here. On failure returns the error to record
// (OPAL_ERROR_INVALID_STATE inside a render pass, else OPAL_ERROR_INVALID_ARGUMENT) with the
// rule it breaks in `why`.
Result check_texture_copy(const Texture& source, const Texture& destination, const TextureCopy& region,
                          bool in_render_pass, TextureCopy* resolved, char* why, size_t why_size);

// The extent shared by a render pass's attachments (of their selected mips).
struct RenderPassExtent {
    uint32_t width = 0, height = 0;
};

// Checks a begin_render_pass against the rules of RenderPassDesc and gives the attachments'
// extent; every backend's begin_render_pass starts here. On failure returns the error to record
// (OPAL_ERROR_INVALID_STATE inside a render pass, else OPAL_ERROR_INVALID_ARGUMENT) with the
// message id in `id` and the rule it breaks in `why`.
Result check_render_pass(const RenderPassDesc& desc, bool in_render_pass, RenderPassExtent* extent, uint32_t* id,
                         char* why, size_t why_size);

// Checks a generate_mips against its rules (CommandList::generate_mips); every backend's command
// list starts here (Vulkan then checks the format's blit and filter features). On failure
// returns the error to record (OPAL_ERROR_INVALID_STATE inside a render pass, else
// OPAL_ERROR_INVALID_ARGUMENT) with the rule it breaks in `why`.
Result check_generate_mips(const Texture& texture, bool in_render_pass, char* why, size_t why_size);

// Records GPU work. Frame command lists record into the host's frame (GL: execute immediately
// on the host context; Vulkan: the host's VkCommandBuffer); standalone command lists are
// submitted by Device::submit_and_wait (blocking).
class CommandList {
public:
    virtual ~CommandList() = default;

    virtual void transition(Texture& texture, TextureState next) = 0;
    // Draws into the attachments' selected mips and layers (RenderPassDesc's rules). Vulkan moves
    // exactly those subresources to their attachment layouts, with the barriers from their own
    // earlier uses; other mips and layers keep their layouts and uses.
    virtual void begin_render_pass(const RenderPassDesc& desc) = 0;
    virtual void end_render_pass() = 0;
    virtual void set_pipeline(Pipeline& pipeline) = 0;
    virtual void set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) = 0;
    // Buffer bindings with size 0 reach from offset to the end of the buffer.
    virtual void bind_uniform_buffer(uint32_t binding, Buffer& buffer, uint64_t offset, uint64_t size) = 0;
    virtual void bind_storage_buffer(uint32_t binding, Buffer& buffer, uint64_t offset, uint64_t size) = 0;
    virtual void bind_texture(uint32_t binding, Texture& texture, Sampler& sampler) = 0;
    virtual void bind_storage_texture(uint32_t binding, Texture& texture, uint32_t mip_level) = 0;
    virtual void push_constants(const void* data, uint32_t size) = 0;
    virtual void bind_vertex_buffer(Buffer& buffer, uint64_t offset) = 0;
    virtual void bind_index_buffer(Buffer& buffer, uint64_t offset, IndexType type) = 0;
    virtual void draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) = 0;
    virtual void draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset, uint32_t first_instance) = 0;
    virtual void dispatch(uint32_t groups_x, uint32_t groups_y, uint32_t groups_z) = 0;
    // Writes `size` bytes (multiple of 4, <= 65536) into `buffer` in command order; outside
    // render passes only.
    virtual void update_buffer(Buffer& buffer, uint64_t offset, const void* data, uint32_t size) = 0;
    // Copies a rectangle of mip `region.src_mip` of `source` to mip `region.dst_mip` of
    // `destination` at (dst_x, dst_y), texel for texel, in command order; outside render passes
    // only. Both are 2D textures (host frame targets included: modules copy the host's colour to
    // get a scene-colour copy) of the same format (depth: the same depth format, depth only), the
    // rectangle lies inside both mips, and they are not the same texture. A host texture
    // (import_texture) may be the source only, on GL (Vulkan refuses: the host's image need not
    // allow transfers). Vulkan moves the source mip to TransferSource and the destination mip to
    // TransferDestination, with the barriers from their earlier uses; GL changes no host state.
    virtual void copy_texture(Texture& source, Texture& destination, const TextureCopy& region) = 0;
    // Fills mips 1..mip_levels-1 of every layer (cube faces; a 3D texture's slices together)
    // from mip 0, in command order, outside render passes only. For even extents each texel of
    // mip m is the box average of the 2x2 texels (2x2x2 for 3D) of mip m-1 it covers; sRGB formats
    // average in linear space. GL uses glGenerateMipmap, Vulkan a vkCmdBlitImage chain
    // (VK_FILTER_LINEAR from each whole mip onto the next). Rounding: an average between two unorm8
    // steps may come out up to one step off (llvmpipe and lavapipe round each linear step
    // upwards: 0.25 becomes 1). Odd extents: a texel samples the mip above bilinearly at its own
    // centre (a 3x3 mip reduces to its centre texel), so not every texel weighs the same; Mesa's GL
    // does the same as the blit, other GL drivers may filter odd extents otherwise. The texture
    // needs kTextureGenerateMips (colour formats whose linear blits the device supports; Vulkan's
    // create_texture refuses others as unsupported), mip_levels > 1 and, on Vulkan, mip 0 written
    // (uploaded, rendered or copied into). Host textures and host frame targets are refused.
    // Afterwards Vulkan leaves mips 0..N-2 in TransferSource and mip N-1 in TransferDestination:
    // transition() (e.g. to Sampled, before a pass samples it) moves them all, as for any
    // texture; GL has no state to leave.
    virtual void generate_mips(Texture& texture) = 0;

    // The first error recorded (recording functions cannot return one); OPAL_OK when clean.
    Result status() const { return status_; }

protected:
    Result status_ = OPAL_OK;
};

// The host targets of one frame, wrapped as RHI textures for its duration.
struct FrameTargets {
    Texture* color = nullptr;
    Texture* depth = nullptr;
    uint32_t width = 0;
    uint32_t height = 0;
};

// Everything a backend knows about one frame after begin_frame validated it.
struct Frame {
    CommandList* commands = nullptr;
    FrameTargets targets;
};

struct DeviceInfo {
    BackendKind kind = BackendKind::Null;
    uint32_t api_version = 0;
    char device_name[256] = {};
};

struct MemoryUsage {
    uint64_t buffer_bytes = 0;
    uint64_t texture_bytes = 0;
    uint64_t buffer_count = 0;
    uint64_t texture_count = 0;
};

class Device {
public:
    virtual ~Device() = default;

    virtual const DeviceInfo& info() const = 0;
    BackendKind kind() const { return info().kind; }
    virtual MemoryUsage memory_usage() const = 0;

    // GL saves the host's state on the outermost enter and restores it on the matching leave;
    // other backends do nothing. The C ABI wraps every call in a HostCallScope.
    virtual void enter_host_call() {}
    virtual void leave_host_call() {}

    // Creation. Initial data is uploaded before the call returns (BLOCKING on Vulkan).
    virtual Result create_buffer(const BufferDesc& desc, const void* initial_data, Owned<Buffer>* out) = 0;
    // Wraps a host buffer (HostBufferDesc). GL checks that the name is a buffer of at least
    // `size` bytes, here and again each time a command list binds it (a host may have deleted
    // or reallocated it since); Vulkan trusts the handle, its usage flags and size (the host's
    // responsibility, as for its own draws). The host synchronises its own writes to it.
    virtual Result import_buffer(const HostBufferDesc& desc, Owned<Buffer>* out) = 0;
    // Wraps a host texture (HostTextureDesc) for sampling. GL checks that the name is a
    // texture of desc.type with a level 0 of the given size and a float or normalised colour
    // format that is sampled complete (base level 0; immutable, or max level 0, or a full mip
    // chain), here and again each time a command list binds it; Vulkan trusts the image, view,
    // format and layout (the host's responsibility) and checks only that the format can be
    // sampled with linear filtering. The host synchronises its own writes to it.
    virtual Result import_texture(const HostTextureDesc& desc, Owned<Texture>* out) = 0;
    virtual Result create_texture(const TextureDesc& desc, const TextureData* initial_data, Owned<Texture>* out) = 0;
    virtual Result create_sampler(const SamplerDesc& desc, Owned<Sampler>* out) = 0;
    virtual Result create_graphics_pipeline(const GraphicsPipelineDesc& desc, Owned<Pipeline>* out) = 0;
    virtual Result create_compute_pipeline(const ComputePipelineDesc& desc, Owned<Pipeline>* out) = 0;

    // BLOCKING transfers, for bakes, tools and tests: wait until the GPU is idle with the
    // resource, then copy. read_texture writes mip `mip_level` of layer `layer` as tightly packed
    // rows (readback_texel_bytes each), row 0 first; `size` must be exactly the level's size.
    // A 3D texture has one layer (0) and returns every slice of the level; a cube has six.
    virtual Result write_buffer(Buffer& buffer, uint64_t offset, const void* data, uint64_t size) = 0;
    virtual Result read_buffer(Buffer& buffer, uint64_t offset, void* data, uint64_t size) = 0;
    virtual Result read_texture(Texture& texture, uint32_t mip_level, uint32_t layer, void* data, size_t size) = 0;

    // A frame in the host's targets: validates the targets chained into frame.header.next for
    // this backend, wraps them, and returns the command list that records into the host's frame.
    // end_frame finishes it (Vulkan: final layout transitions). Exactly one frame at a time.
    virtual Result begin_frame(const opal_frame_desc& frame, Frame* out) = 0;
    virtual Result end_frame() = 0;
    // Called before end_frame when the work recorded since begin_frame failed: end_frame then
    // undoes what it can for the host (Vulkan: the images go back to layout_before). A frame
    // that succeeds without recording anything still ends normally.
    virtual void abandon_frame() {}

    // Standalone recording for off-frame work (tests, bakes): BLOCKING submit on Vulkan.
    virtual Result begin_standalone(CommandList** out) = 0;
    virtual Result submit_and_wait() = 0;

protected:
    Device() = default;
};

// Enters/leaves a host call on a device for the enclosing scope.
class HostCallScope {
public:
    explicit HostCallScope(Device& device) : device_(device) { device_.enter_host_call(); }
    ~HostCallScope() { device_.leave_host_call(); }
    HostCallScope(const HostCallScope&) = delete;
    HostCallScope& operator=(const HostCallScope&) = delete;

private:
    Device& device_;
};

}  // namespace opal::rhi

namespace opal::core { class Context; }

// The backend descs (opal_gl.h, opal_vulkan.h), declared here so the RHI needs neither header.
struct opal_gl_backend_desc;
struct opal_vulkan_backend_desc;

// Backend factories (backends/*/), called by src/capi after argument checks on the desc header.
namespace opal::backends {
rhi::Result create_null_device(core::Context& context, core::Owned<rhi::Device>* out);
rhi::Result create_gl_device(core::Context& context, const ::opal_gl_backend_desc& desc, core::Owned<rhi::Device>* out);
rhi::Result create_vulkan_device(core::Context& context, const ::opal_vulkan_backend_desc& desc, core::Owned<rhi::Device>* out);
}  // namespace opal::backends
