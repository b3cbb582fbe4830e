// Shared by the particle billboard shaders: the per-render uniform block
// (src/particles/render/renderer.h mirrors its layout as RenderUniforms).
#ifndef PARTICLE_COMMON_GLSL
#define PARTICLE_COMMON_GLSL

#include "opal_bindings.glsl"
#include "opal_screen.glsl"

layout(OPAL_BINDING(0), std140) uniform ParticleUniforms {
    mat4 projection;
    mat4 inverse_projection;
    vec4 viewport;          // x, y, width, height in pixels
    vec4 light_direction;   // view space, unit (or zero); w: phase g
    vec4 light_irradiance;  // rgb E; w: phase function (0 Henyey-Greenstein, 1 Cornette-Shanks)
    vec4 ambient;           // rgb L_ambient; w: emission scale (fire)
    vec4 depth_params;      // x, y: window depth -> NDC z scale and offset; z: host depth present; w: near plane f
    vec4 modes;             // x: billboard mode, y: density profile, z: kind, w: soft distance (0 = radius)
    vec4 table;             // x: black-body texels N, y: min temperature, z: (N - 1) / (max - min)
    vec4 lowres;            // x: resolution divisor k; yz: host pixel of reduced texel 0; w: 1 = reduced pass
    vec4 clip_scale;        // xy: s, the billboards' clip xy -> s xy + (s - 1) w (1 at full resolution)
    vec4 detail;            // x: detail mode (1 = VOLUME), y: detail_opacity w, z: detail_temperature, w: detail_size
    vec4 detail2;           // x: detail_time in [0, 8) loops, y: heat weight h, z: shimmer strength, w: 0
} u;

const float kNoGeometry = kOpalNoGeometry;

// Zs of the host pixel whose centre is `pixel` (window coordinates): the host's depth buffer
// linearised through the inverse projection (opal_linear_depth; the far end of an infinite
// projection is no geometry).
float host_linear_depth(sampler2D depth_texture, vec2 pixel) {
    if (u.depth_params.z < 0.5) return kNoGeometry;
    float window = texelFetch(depth_texture, ivec2(pixel), 0).r;
    mat4 m = u.inverse_projection;
    return opal_linear_depth(window, pixel, u.viewport, u.depth_params.xy, vec4(m[0].z, m[1].z, m[2].z, m[3].z),
                             vec4(m[0].w, m[1].w, m[2].w, m[3].w));
}

#endif
