// Screen-space building blocks shared by the modules that draw into the host's frame
// (ParticleFX; WaterSurface and RefractiveVolume build on the same): the full-screen triangle,
// the scene-colour copy and the depth downsample with linearisation. Each module owns one
// Passes per renderer; its pipelines are made on first use for each target format.
//
// GLSL side: screen/shaders/fullscreen.vert (kFullscreenVertexShader) is the vertex shader of
// every full-screen pass, and src/shaders/opal_screen.glsl gives fragment shaders
// opal_linear_depth (host depth -> linear view depth through the inverse projection, every clip
// convention alike). Half floats for RGBA16F uploads: core/half.h.
#pragma once

#include "core/allocator.h"
#include "core/context.h"
#include "rhi/frame_view.h"
#include "rhi/rhi.h"
#include "rhi/texture_pool.h"

namespace opal::screen {

using core::Result;

// One triangle over the pass's viewport: draw(3, 1, 0, 0) with no vertex buffer.
inline constexpr const char* kFullscreenVertexShader = "screen/shaders/fullscreen.vert";

// The constants that turn a host depth value into linear view depth (opal_screen.glsl's
// opal_linear_depth arguments), from a validated frame: rows 2 and 3 of the inverse projection,
// the viewport and the window-depth -> NDC z mapping of the frame's clip convention.
struct DepthLinearization {
    float inverse_row2[4];
    float inverse_row3[4];
    float viewport[4];      // x, y, width, height
    float depth_to_ndc[2];  // ndc_z = window * [0] + [1]
};
DepthLinearization depth_linearization(const rhi::FrameView& view);

class Passes {
public:
    Passes(core::Context& context, rhi::Device& device);

    // Records a texel-for-texel copy into all of `destination` (a 2D colour target of the
    // source's format) of the rectangle of `source` (a 2D sampled texture, the host's colour
    // target included) that starts at texel (x, y): texel (i, j) of the destination receives
    // source texel (x + i, y + j). Drawn, not transferred, so a host target needs only sampled
    // usage. Leaves `source` and `destination` Sampled. Outside render passes only.
    Result copy_color(rhi::CommandList& commands, rhi::Texture& source, uint32_t x, uint32_t y,
                      rhi::Texture& destination, opal_clip_depth clip_depth);

    // The scene-colour copy: the view's viewport of the host colour target, copied (copy_color)
    // into a texture of its format and the viewport's size (rounded up) from `pool` under
    // `purpose`. *out stays valid until the pool's next get of that purpose and shape.
    Result copy_scene_color(const rhi::FrameView& view, rhi::TexturePool& pool, uint32_t purpose, rhi::Texture** out);

    // Records the depth downsample into all of `destination` (R32F colour target): texel (i, j)
    // receives the nearest linear view depth (opal_linear_depth) of the k x k block of host
    // pixels starting at the viewport's corner + k (i, j), counting only pixels inside the
    // viewport; blocks without geometry get 3e38. `depth`: the host depth target, sampled (made
    // Sampled here), or any 2D texture with `host_depth` false (every block then has no
    // geometry). k is 2 or 4. Leaves `destination` Sampled. Outside render passes only.
    Result downsample_depth(rhi::CommandList& commands, const rhi::FrameView& view, rhi::Texture& depth,
                            bool host_depth, uint32_t k, rhi::Texture& destination);

private:
    enum class Program : uint32_t { Copy, DepthDownsample };
    struct Entry {
        Program program;
        rhi::Format format;
        core::Owned<rhi::Pipeline> pipeline;
    };
    Result pipeline_for(Program program, rhi::Format format, rhi::Pipeline** out);
    Result sampler();

    core::Context& context_;
    rhi::Device& device_;
    core::Vector<Entry> pipelines_;
    core::Owned<rhi::Sampler> nearest_;
};

}  // namespace opal::screen
