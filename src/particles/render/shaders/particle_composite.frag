#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Reduced resolution, pass c: the depth-aware upsample of the reduced particle layer, blended
// premultiplied "over" into the host's colour target. Of the 4 reduced texels nearest to the
// pixel (the bilinear footprint) only those whose block's nearest depth min is not behind the
// pixel's depth d keep their bilinear weight (the pixel's own block always does), scaled by
// 1 / (1 + x^2), x = (d - min) / (0.02 d): a block was clipped at its min, so one whose min
// lies far in front of d (a block straddling a depth edge) lacks the medium between min and d
// and yields to its neighbours. Without any weight (a clamped border), the texel whose
// nearest depth is closest to d. Straight-line code with 1 + 2 gathers + 4 fetches: llvmpipe
// and lavapipe run both sides of a branch under a mask, so a "fast path" branch only adds its
// own cost.
layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
layout(OPAL_BINDING(4)) uniform sampler2D block_min;  // the nearest depth of each block
layout(OPAL_BINDING(6)) uniform sampler2D reduced_color;
layout(location = 0) out vec4 out_color;

void main() {
    vec2 pixel = gl_FragCoord.xy;
    vec2 q = (pixel - u.lowres.yz) / u.lowres.x - 0.5;
    float depth = host_linear_depth(host_depth, pixel);
    float tolerance = 1.0e-4 * depth;
    vec2 base = floor(q);
    vec2 f = q - base;
    ivec2 size = textureSize(block_min, 0);
    ivec2 last = size - 1;
    // The 2 x 2 footprint's nearest depths in one gather (texel order of textureGather:
    // (0,1), (1,1), (1,0), (0,0)), clamped at the edges like the fetches.
    vec2 uv = (base + 1.0) / vec2(size);
    vec4 near4 = textureGather(block_min, uv, 0);
    ivec2 b = ivec2(base);
    vec4 c00 = texelFetch(reduced_color, clamp(b, ivec2(0), last), 0);
    vec4 c10 = texelFetch(reduced_color, clamp(b + ivec2(1, 0), ivec2(0), last), 0);
    vec4 c01 = texelFetch(reduced_color, clamp(b + ivec2(0, 1), ivec2(0), last), 0);
    vec4 c11 = texelFetch(reduced_color, clamp(b + ivec2(1, 1), ivec2(0), last), 0);
    vec4 w = vec4((1.0 - f.x) * f.y, f.x * f.y, f.x * (1.0 - f.y), (1.0 - f.x) * (1.0 - f.y));
    vec4 inside = step(near4 - tolerance, vec4(depth));
    vec4 x = max(vec4(depth) - near4, 0.0) / (0.02 * depth);
    w *= inside / (1.0 + x * x);
    float weight_sum = w.x + w.y + w.z + w.w;
    vec4 sum = w.x * c01 + w.y * c11 + w.z * c10 + w.w * c00;
    // No weight left (a clamped border): the texel whose nearest depth is closest to d.
    vec4 gap = abs(vec4(depth) - near4);
    vec4 best = c01;
    float best_gap = gap.x;
    if (gap.y < best_gap) { best = c11; best_gap = gap.y; }
    if (gap.z < best_gap) { best = c10; best_gap = gap.z; }
    if (gap.w < best_gap) { best = c00; }
    out_color = weight_sum > 1.0e-6 ? sum / weight_sum : best;
}
