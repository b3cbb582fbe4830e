#version 450
#extension GL_GOOGLE_include_directive : require
#include "particle_common.glsl"

// Reduced resolution, pass a: texel (i, j) of the R32F block-depth target receives the nearest
// linear view depth of its k x k block of host pixels (those inside the viewport). The block is read as 2 x 2 groups, one textureGather each (k is 2 or
// 4), and the four window depths of a group are linearised together as a vec4.
layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
layout(location = 0) out float out_nearest;

void main() {
    int k = int(u.lowres.x + 0.5);
    vec2 origin = u.lowres.yz + u.lowres.x * floor(gl_FragCoord.xy);
    vec2 limit = u.viewport.xy + u.viewport.zw;
    vec2 size = vec2(textureSize(host_depth, 0));
    mat4 m = u.inverse_projection;
    vec4 row_z = vec4(m[0].z, m[1].z, m[2].z, m[3].z), row_w = vec4(m[0].w, m[1].w, m[2].w, m[3].w);
    vec4 nearest = vec4(kNoGeometry);
    for (int j = 0; j < k; j += 2)
        for (int i = 0; i < k; i += 2) {
            vec2 corner = origin + vec2(i, j);
            // textureGather's texel order: (0, 1), (1, 1), (1, 0), (0, 0) from the group's corner.
            vec4 window = textureGather(host_depth, (corner + 1.0) / size, 0);
            vec4 px = corner.x + vec4(0.5, 1.5, 1.5, 0.5);
            vec4 py = corner.y + vec4(1.5, 1.5, 0.5, 0.5);
            vec4 ndc_x = 2.0 * (px - u.viewport.x) / u.viewport.z - 1.0;
            vec4 ndc_y = 2.0 * (py - u.viewport.y) / u.viewport.w - 1.0;
            vec4 ndc_z = window * u.depth_params.x + u.depth_params.y;
            vec4 qz = row_z.x * ndc_x + row_z.y * ndc_y + row_z.z * ndc_z + row_z.w;
            vec4 qw = row_w.x * ndc_x + row_w.y * ndc_y + row_w.z * ndc_z + row_w.w;
            // As host_linear_depth: behind the eye, at infinity or degenerate is no geometry.
            vec4 depth = -qz / qw;
            bvec4 valid = bvec4(greaterThanEqual(depth, vec4(0.0)));
            valid = bvec4(vec4(valid) * step(vec4(1.0e-30), abs(qw)));
            depth = mix(vec4(kNoGeometry), min(depth, vec4(kNoGeometry)), vec4(valid));
            if (u.depth_params.z < 0.5) depth = vec4(kNoGeometry);
            // Pixels past the viewport's edge (a block that overhangs it) do not count.
            vec4 inside = step(px, vec4(limit.x)) * step(py, vec4(limit.y));
            nearest = min(nearest, mix(vec4(kNoGeometry), depth, inside));
        }
    out_nearest = min(min(nearest.x, nearest.y), min(nearest.z, nearest.w));
}
