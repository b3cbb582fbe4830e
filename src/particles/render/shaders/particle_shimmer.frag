#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Heat shimmer, pass 2 (HEAT SHIMMER in opal_particles.h): host pixel p becomes C(p + strength
// H(p)), C the copy of pass 1 read bilinearly between texel centres and clamped to the
// viewport, H the heat layer (bilinear at reduced size; at full resolution the heat target has
// the host colour target's size and pixel coordinates). A zero offset writes nothing, so the
// pixel keeps its value bit for bit; an integer offset reads texel centres exactly (the
// interpolation is done here, weights 0 and 1 give the texel itself).
layout(OPAL_BINDING(4)) uniform sampler2D heat;
layout(OPAL_BINDING(5)) uniform sampler2D scene_copy;
layout(location = 0) out vec4 out_color;

vec4 copy_texel(ivec2 texel, ivec2 last) { return texelFetch(scene_copy, clamp(texel, ivec2(0), last), 0); }

void main() {
    vec2 pixel = gl_FragCoord.xy;
    vec2 local = pixel - u.viewport.xy;  // texel centre in the copy: integer + 0.5
    vec2 h;
    float k = u.lowres.x;
    if (k > 1.5) {
        ivec2 last = textureSize(heat, 0) - 1;
        vec2 q = local / k - 0.5;
        vec2 base = floor(q);
        vec2 t = q - base;
        ivec2 b = ivec2(base);
        vec2 h00 = texelFetch(heat, clamp(b, ivec2(0), last), 0).rg;
        vec2 h10 = texelFetch(heat, clamp(b + ivec2(1, 0), ivec2(0), last), 0).rg;
        vec2 h01 = texelFetch(heat, clamp(b + ivec2(0, 1), ivec2(0), last), 0).rg;
        vec2 h11 = texelFetch(heat, clamp(b + ivec2(1, 1), ivec2(0), last), 0).rg;
        h = mix(mix(h00, h10, t.x), mix(h01, h11, t.x), t.y);
    } else {
        h = texelFetch(heat, ivec2(pixel), 0).rg;  // full resolution: the host's pixel coordinates
    }
    vec2 offset = u.detail2.z * h;
    if (offset.x == 0.0 && offset.y == 0.0) discard;
    ivec2 last = ivec2(u.viewport.zw) - 1;
    vec2 p = clamp(local + offset - 0.5, vec2(0.0), vec2(last));
    vec2 base = floor(p);
    vec2 t = p - base;
    ivec2 b = ivec2(base);
    vec4 c00 = copy_texel(b, last), c10 = copy_texel(b + ivec2(1, 0), last);
    vec4 c01 = copy_texel(b + ivec2(0, 1), last), c11 = copy_texel(b + ivec2(1, 1), last);
    // mix(a, b, 0) is a exactly and mix(a, b, 1) is b up to rounding: write the weights out.
    vec4 top = t.x == 0.0 ? c00 : (1.0 - t.x) * c00 + t.x * c10;
    vec4 bottom = t.x == 0.0 ? c01 : (1.0 - t.x) * c01 + t.x * c11;
    out_color = t.y == 0.0 ? top : (1.0 - t.y) * top + t.y * bottom;
}
