#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Heat shimmer, pass 1: the viewport of the host's colour target copied texel for texel into
// the renderer's scratch texture (texel (x, y) of the scratch is the host's texel
// viewport.xy + (x, y)), so that pass 2 can read it while writing the host's target.
layout(OPAL_BINDING(3)) uniform sampler2D host_color;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = texelFetch(host_color, ivec2(u.viewport.xy) + ivec2(gl_FragCoord.xy), 0);
}
