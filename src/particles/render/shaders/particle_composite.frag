#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Reduced resolution, pass c: the depth-aware upsample of the reduced particle layer, blended
// premultiplied "over" into the host's colour target. Of the 4 reduced texels nearest to the
// pixel (the bilinear footprint) only those whose block depth range [min, max] contains the
// pixel's depth d keep their bilinear weight (the pixel's own block always does), scaled by
// 1 / (1 + x^2), x = (d - min) / (0.02 d): a block was clipped at its min, so one whose min
// lies far in front of d (a block straddling a depth edge) lacks the medium between min and d
// and yields to its neighbours. Without any weight (a clamped border), the texel whose
// nearest depth is closest to d. Straight-line code with 9 fetches: llvmpipe and lavapipe run
// both sides of a branch under a mask, so a "fast path" branch only adds its own cost.
layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
layout(OPAL_BINDING(4)) uniform sampler2D block_range;  // r: nearest, g: farthest block depth
layout(OPAL_BINDING(6)) uniform sampler2D reduced_color;
layout(location = 0) out vec4 out_color;

void main() {
    vec2 pixel = gl_FragCoord.xy;
    vec2 q = (pixel - u.lowres.yz) / u.lowres.x - 0.5;
    float depth = host_linear_depth(host_depth, pixel);
    float tolerance = 1.0e-4 * depth;
    vec2 base = floor(q);
    vec2 f = q - base;
    ivec2 last = textureSize(block_range, 0) - 1;
    vec4 sum = vec4(0.0);
    float weight_sum = 0.0;
    float best_gap = 3.4e38;
    vec4 best = vec4(0.0);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            ivec2 texel = clamp(ivec2(base) + ivec2(i, j), ivec2(0), last);
            float w = (i == 1 ? f.x : 1.0 - f.x) * (j == 1 ? f.y : 1.0 - f.y);
            vec2 range = texelFetch(block_range, texel, 0).rg;  // nearest, farthest
            vec4 color = texelFetch(reduced_color, texel, 0);
            if (depth >= range.x - tolerance && depth <= range.y + tolerance) {
                float x = max(depth - range.x, 0.0) / (0.02 * depth);
                w /= 1.0 + x * x;
                sum += w * color;
                weight_sum += w;
            }
            float gap = abs(depth - range.x);
            if (gap < best_gap) {
                best_gap = gap;
                best = color;
            }
        }
    out_color = weight_sum > 1.0e-6 ? sum / weight_sum : best;
}
