#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// Texel-for-texel copy of a rectangle of a sampled texture (screen::Passes::copy_color): texel
// (x, y) of the pass's target receives texel offset.xy + (x, y) of the source. Drawn rather than
// copied with a transfer so that a host colour target needs only to be sampled.
layout(OPAL_BINDING(0)) uniform sampler2D source;
OPAL_PUSH_CONSTANTS(CopyConstants) {
    vec4 offset;  // xy: the source texel of the target's texel (0, 0); zw: 0
} params;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = texelFetch(source, ivec2(params.offset.xy) + ivec2(gl_FragCoord.xy), 0);
}
