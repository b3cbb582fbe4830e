// Headless test hosts: a stand-in for a game engine that owns its own graphics context or
// device and its own render targets, and drives Opal only through the C ABI. opal-cts,
// opal-demo and the tests use them; they are not part of libopal (docs/ARCHITECTURE.md, section 6).
#pragma once

#include <opal/opal.h>

struct opal_gl_backend_desc;
struct opal_vulkan_backend_desc;

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace opal::hosts {

enum class ColorFormat : uint32_t { RGBA8, RGBA16F, RGBA32F };
enum class DepthFormat : uint32_t { Depth32F, Depth24Stencil8 };

// Formats of the host textures create_texture_3d makes: one (R) or four (RGBA) channels of
// half floats, floats, or (for refusal tests) 32-bit unsigned integers.
enum class VolumeFormat : uint32_t { R16F, R32F, RGBA16F, RGBA32F, R32UI };
uint32_t volume_channels(VolumeFormat format);
// The half float nearest to `value` (ties to even; overflow gives infinity), as bits.
uint16_t float_to_half_bits(float value);
// `count` texels of volume_channels(format) floats each, as the format's bytes (R32UI: the
// floats' values, truncated).
std::vector<unsigned char> volume_texel_bytes(VolumeFormat format, const float* texels, size_t count);

// A texture of the host's own API (create_texture_3d), in the fields
// opal_particle_detail_texture_desc takes. All zero on failure.
struct HostTexture {
    uint64_t gl_texture = 0;     // GL: the texture name
    uint64_t vk_image = 0;       // Vulkan: VkImage
    uint64_t vk_image_view = 0;  // Vulkan: VkImageView of the whole image
    int32_t vk_format = 0;       // Vulkan: VkFormat
    int32_t vk_layout = 0;       // Vulkan: VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL after the upload
    uint32_t width = 0, height = 0, depth = 0;
    bool valid() const { return gl_texture != 0 || vk_image != 0; }
};

class Host {
public:
    virtual ~Host() = default;

    virtual opal_backend_type type() const = 0;
    // "GL 4.5 (Core Profile) Mesa 22.3.6 / llvmpipe ...", "Vulkan 1.3 / llvmpipe (lavapipe)".
    virtual std::string description() const = 0;

    // Creates an Opal backend on this host's context/device with the host's loader.
    virtual opal_result create_backend(opal_context context, opal_backend* out) = 0;

    // (Re)creates the host's colour and depth targets (depth is sampleable).
    virtual bool create_targets(uint32_t width, uint32_t height, ColorFormat color, DepthFormat depth) = 0;
    // Host-side work with the host's own API calls (not Opal's): clear both targets; write
    // explicit depth values (width*height floats in [0,1], row 0 first).
    virtual bool clear_targets(const float color[4], float depth) = 0;
    virtual bool write_depth(const std::vector<float>& depth) = 0;

    // Starts a frame and returns the backend's target struct to chain into
    // opal_frame_desc.header.next (Vulkan: a command buffer in the recording state).
    virtual const void* begin_frame() = 0;
    // Ends the frame and waits until the GPU finished it (GL: glFinish; Vulkan: ends, submits
    // and waits for the command buffer).
    virtual bool end_frame() = 0;

    // Frames in flight, as an engine runs them. The host has `slot_count()` slots (one by
    // default), each with its own command buffer, fence and targets; select_slot(i) waits
    // until slot i's last frame has finished on the GPU and makes it current, so that
    // create_targets, clear_targets, begin_frame, end_frame and the read-backs act on it.
    // end_frame_async() ends the current frame without waiting (Vulkan: submits; GL: glFlush),
    // so the next slot's frame is recorded while it may still execute. Every frame gets the next
    // frame index (opal_vulkan_frame_targets.frame_index; the Vulkan host creates its backends
    // with frames_in_flight = kMaxSlots).
    static constexpr uint32_t kMaxSlots = 3;
    virtual bool set_slot_count(uint32_t count) = 0;
    virtual uint32_t slot_count() const = 0;
    virtual bool select_slot(uint32_t slot) = 0;
    virtual bool end_frame_async() = 0;
    // Inside an open frame, the target struct of ANOTHER slot's targets, recorded into this
    // frame (Vulkan: the same command buffer and frame index; layout_before and layout_after
    // are both the slot's current layout, so its tracking stays valid). For frames that draw
    // into two target sets of different sizes. nullptr (see error()) when the slot is the
    // current one, has no targets or is still executing.
    virtual const void* other_slot_targets(uint32_t slot) = 0;

    // Reads the targets back as floats, row 0 first (row 0 = NDC y = -1 on both APIs):
    // colour as RGBA, depth as one float per pixel.
    virtual bool read_color(std::vector<float>* rgba) = 0;
    virtual bool read_depth(std::vector<float>* depth) = 0;

    // A buffer of the host's own API holding `size` bytes of `data`, usable as vertex and index
    // buffer: GL a buffer name (glCreateBuffers + glNamedBufferStorage), Vulkan a VkBuffer as
    // uint64_t (host-visible memory). 0 on failure (see error()). The host frees what is left
    // on destruction.
    virtual uint64_t create_geometry_buffer(const void* data, size_t size) = 0;
    virtual void destroy_geometry_buffer(uint64_t handle) = 0;

    // A sampled texture of the host's own API with one level: 3D (width x height x depth), or
    // with `flat` 2D (depth must be 1). `texels`: width*height*depth texels of
    // volume_channels(format) floats, depth slices of height rows of width texels, uploaded
    // as volume_texel_bytes converts them. GL: glCreateTextures + glTextureStorage3D/2D +
    // glTextureSubImage3D/2D; Vulkan: an optimal-tiling image with SAMPLED and TRANSFER_DST
    // usage, filled through a staging buffer and left in SHADER_READ_ONLY_OPTIMAL, and a view
    // of the same type. Invalid (all zero) on failure (see error()). The host frees what is
    // left on destruction.
    virtual HostTexture create_texture_3d(uint32_t width, uint32_t height, uint32_t depth, VolumeFormat format,
                                          const float* texels, bool flat = false) = 0;
    // Frees a texture of create_texture_3d at once (Vulkan: after the device is idle).
    virtual void destroy_texture_3d(const HostTexture& texture) = 0;

    // Messages from the API's debug layer since creation (GL KHR_debug errors, Vulkan
    // validation messages of warning severity or above). Tests fail when this is non-zero.
    // Thread-safe: drivers may call back from their own threads.
    uint32_t debug_message_count() const;
    std::string debug_messages() const;
    void clear_debug_messages();

    // The host's last error (why a call above returned false).
    const std::string& error() const { return error_; }

    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

protected:
    // Counts one debug-layer message and keeps its text (the first 16 KiB of text in all).
    void record_debug_message(const char* prefix, const char* text, size_t length);

    std::string error_;
    uint32_t width_ = 0;
    uint32_t height_ = 0;

private:
    mutable std::mutex debug_mutex_;
    uint32_t debug_count_ = 0;
    std::string debug_text_;
};

// A GL 4.5 core context: EGL on a hardware device when one exists (EGL_EXT_platform_device,
// surfaceless), else OSMesa (llvmpipe); OPAL_GL_HOST=egl|osmesa overrides (egl then also takes
// Mesa's software device). Returns nullptr with *error set when no context can be created.
std::unique_ptr<Host> create_gl_host(std::string* error);

// Fills an opal_gl_backend_desc with a host's loader (for tests that create the RHI device
// directly or load GL functions themselves). Returns false when `host` is not a GL host.
bool gl_host_backend_desc(Host& host, opal_gl_backend_desc* desc);

// A Vulkan 1.3 instance with VK_LAYER_KHRONOS_validation and a debug messenger, and a device
// with dynamic rendering and VK_KHR_push_descriptor. Picks a discrete or integrated GPU when one
// exists, else the CPU device (lavapipe); OPAL_VULKAN_DEVICE=cpu|gpu overrides. Returns nullptr
// with *error set when none is usable.
std::unique_ptr<Host> create_vulkan_host(std::string* error);

// Fills an opal_vulkan_backend_desc for a host from create_vulkan_host (for tests that create
// the RHI device directly). Returns false when `host` is not a Vulkan host.
bool vulkan_host_backend_desc(Host& host, opal_vulkan_backend_desc* desc);

}  // namespace opal::hosts
