#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Reduced resolution, pass a: texel (i, j) of the RGBA32F depth-range target receives the
// nearest (r) and the farthest (g) linear view depth of its k x k block of host pixels (those
// inside the viewport).
layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
layout(location = 0) out vec4 out_range;

void main() {
    int k = int(u.lowres.x + 0.5);
    vec2 origin = u.lowres.yz + u.lowres.x * floor(gl_FragCoord.xy);
    vec2 limit = u.viewport.xy + u.viewport.zw;
    float nearest = kNoGeometry;
    float farthest = 0.0;
    for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
            vec2 corner = origin + vec2(i, j);
            if (corner.x >= limit.x || corner.y >= limit.y) continue;
            float depth = host_linear_depth(host_depth, corner + 0.5);
            nearest = min(nearest, depth);
            farthest = max(farthest, depth);
        }
    out_range = vec4(nearest, max(farthest, nearest), 0.0, 0.0);
}
