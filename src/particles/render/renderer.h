// ParticleFX rendering on a backend (opal_particles.h, RENDERING): one batch of particles per
// render, sorted back to front on the CPU, drawn as spherical (or planar) billboards that
// sample the host's depth and blend premultiplied "over" into the host's colour target. The
// C ABI (src/capi/opal_particles_render_api.cpp) validates every argument before calling in.
#pragma once

#include "core/context.h"
#include "core/math.h"
#include "rhi/frame_view.h"
#include "rhi/rhi.h"
#include "rhi/texture_pool.h"
#include "screen/passes.h"

#include <opal/opal_particles.h>

namespace opal::particles::render {

using core::Result;

// The uniform block of shaders/particle_common.glsl (std140: vec4 and mat4 members only).
struct RenderUniforms {
    float projection[16];
    float inverse_projection[16];
    float viewport[4];
    float light_direction[4];   // view space, unit; w: phase g
    float light_irradiance[4];  // w: phase function
    float ambient[4];           // w: emission scale
    float depth_params[4];      // window -> NDC scale, offset, host depth present, near plane
    float modes[4];             // billboard mode, density profile, kind, soft distance
    float table[4];             // texels, min temperature, (texels - 1) / (max - min), 0
    float lowres[4];            // divisor k, host pixel of the target's texel 0 (x, y), binding 3 is linear
    float clip_scale[4];        // x, y: clip-space scale of the reduced target's viewport
    float detail[4];            // detail mode, detail_opacity, detail_temperature, detail_size
    float detail2[4];           // fract(detail_time), heat weight, shimmer strength, 0
};
static_assert(sizeof(RenderUniforms) == 304, "std140 layout of ParticleUniforms");

// One particle as the shaders read it (std430 struct of four vec4s).
struct GpuParticle {
    float center_radius[4];  // view-space centre, radius
    float material[4];       // tau, albedo, temperature, coverage (0 rectangle, 1 full view, 2 hidden)
    float quad[4];           // the quad's rectangle in its plane
    float plane[4];          // depth of the plane that defines Q, depth the quad is drawn at, detail phase, 0
};
static_assert(sizeof(GpuParticle) == 64, "std430 layout of Particle");

// A validated batch (opal_particle_draw_desc with the defaults resolved).
struct Batch {
    uint32_t count = 0;
    opal_particle_kind kind = OPAL_PARTICLE_KIND_SCATTERING;
    opal_particle_billboard_mode mode = OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL;
    opal_particle_density_profile profile = OPAL_PARTICLE_DENSITY_PROFILE_RIM_FADE;
    opal_particle_phase_function phase = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
    float phase_g = 0;
    const float* position[3] = {};
    const float* radius = nullptr;
    const float* extinction = nullptr;
    const float* albedo = nullptr;       // nullptr for fire
    const float* temperature = nullptr;  // nullptr for scattering
    float light_direction[3] = {};       // world space, unit or zero
    float light_irradiance[3] = {};
    float ambient_radiance[3] = {};
    float emission_scale = 1;
    float soft_distance = 0;
    uint32_t divisor = 1;  // 1 (direct), 2 or 4 (reduced resolution)
    bool detail = false;   // detail_mode VOLUME
    float detail_opacity = 0;
    float detail_temperature = 0;
    float detail_time = 0;  // fract(detail_time), taken in double
    float detail_size = 0.5f;
    float heat_weight = 0;  // resolved: HEAT's 0 is 1; SCATTERING 0
    const float* detail_phase = nullptr;

    bool writes_heat() const { return heat_weight > 0 && kind != OPAL_PARTICLE_KIND_SCATTERING; }
    bool writes_color() const { return kind != OPAL_PARTICLE_KIND_HEAT; }
};

// Back-to-front order of `depths` (finite; largest first, equal depths in array order): the
// simulation's stable radix sort (particles/sim/radix_sort.h) on inverted float keys. The
// scratch arrays hold `count` values each, `histograms` 2048 (sim::kRadixBuckets).
void back_to_front(const float* depths, uint32_t count, uint32_t* keys, uint32_t* keys_scratch,
                   uint32_t* index_scratch, uint32_t* histograms, uint32_t* order);

class Renderer {
public:
    Renderer(core::Context& context, rhi::Device& device);

    // Creates the particle buffer, the black-body table (BLOCKING on Vulkan) and the stand-in
    // depth texture. table: texel_count RGB texels over [min_temperature, max_temperature].
    Result create(uint32_t max_particles, const float* table, uint32_t texel_count, float min_temperature,
                  float max_temperature);

    // Records one batch into the frame.
    Result render(const rhi::FrameView& view, const Batch& batch);

    // Replaces the detail volume (DETAIL VOLUME): `host` NULL makes a procedural one from
    // `seed`. The new texture is made before the old one is dropped.
    Result set_detail_volume(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, const float* host,
                             uint32_t channels, uint32_t frames_x);

    // Samples `texture` (a host texture from rhi::Device::import_texture, 3D) as the detail
    // volume from now on; the previous volume is released.
    void set_detail_texture(core::Owned<rhi::Texture> texture);

    // The heat shimmer composite into the frame's colour target; consumes the heat. Records
    // nothing without heat.
    Result apply_shimmer(const rhi::FrameView& view, float strength);

private:
    enum class Program : uint32_t { Billboards, BillboardsReduced, BillboardsFull, BillboardsFullReduced, BillboardsHeat, Heat, Composite, Shimmer };
    struct PipelineEntry {
        Program program;
        rhi::Format color;
        core::Owned<rhi::Pipeline> pipeline;
    };
    // The reduced-resolution targets of one size (from the transient pool).
    struct ReducedTargets {
        rhi::Texture* nearest = nullptr;  // R32F: the nearest linear view depth of the block
        rhi::Texture* color = nullptr;    // RGBA16F premultiplied particles over 0
    };
    // What each pooled texture holds (textures of equal shape with different contents).
    enum Transient : uint32_t { kBlockDepth, kReducedColor, kHeat, kSceneCopy };
    static bool uses_detail_volume(Program program);  // binding 4 (all but the lean variants)
    Result pipeline_for(Program program, rhi::Format color, rhi::Pipeline** out);
    Result targets_for(uint32_t width, uint32_t height, ReducedTargets* out);
    // The heat target for a heat-writing pass of width x height (full resolution: the host
    // colour target's size; reduced: the reduced layer's): (re)made when no heat is pending;
    // INVALID_STATE when pending heat has another size, divisor or viewport. *clear: the pass
    // clears it.
    Result heat_target_for(uint32_t width, uint32_t height, uint32_t divisor, const rhi::FrameView& view, bool* clear);
    void prepare_particles(const rhi::FrameView& view, const Batch& batch);

    core::Context& context_;
    rhi::Device& device_;
    core::Vector<PipelineEntry> pipelines_;
    // Reduced layers, heat targets and scene copies, recycled by size and format: a host that
    // changes divisors or target sizes every frame reuses them, and the ones it stops using
    // are released only when the frames in flight are done with them (rhi/texture_pool.h).
    rhi::TexturePool transients_;
    screen::Passes screen_;  // the depth downsample and the scene-colour copy
    core::Owned<rhi::Buffer> particles_;
    core::Owned<rhi::Buffer> table_;
    core::Owned<rhi::Buffer> uniforms_;
    core::Owned<rhi::Texture> no_depth_;  // bound when the frame has no depth target
    core::Owned<rhi::Sampler> sampler_;
    core::Owned<rhi::Texture> detail_;          // RGBA16F 3D: v, heat x, heat y, 1 (or the host's)
    core::Owned<rhi::Sampler> detail_sampler_;  // trilinear, REPEAT
    rhi::Texture* heat_ = nullptr;              // RGBA16F: the heat layer (pooled; pinned while pending)
    uint32_t heat_divisor_ = 1;
    float heat_viewport_[4] = {};               // the viewport (x, y, w, h) the pending heat was written for
    bool heat_pending_ = false;
    core::Vector<GpuParticle> staging_;
    core::Vector<float> centers_;  // view-space centres of the batch, in array order (3 floats each)
    core::Vector<float> depths_;
    core::Vector<uint32_t> order_;
    core::Vector<uint32_t> sort_scratch_;  // keys, key scratch and index scratch (3 x max), histograms
    uint32_t max_particles_ = 0;
    uint32_t texel_count_ = 0;
    float min_temperature_ = 0;
    float max_temperature_ = 0;
};

}  // namespace opal::particles::render
