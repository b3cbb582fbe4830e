#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "opal_screen.glsl"

// Depth downsample (screen::Passes::downsample_depth): texel (i, j) of the R32F target receives
// the nearest linear view depth of its k x k block of host pixels (those inside the viewport),
// the block starting at host pixel block.yz + k (i, j). The block is read as 2 x 2 groups, one
// textureGather each (k is 2 or 4), and the four window depths of a group are linearised
// together as a vec4 (the arithmetic of opal_linear_depth, four at a time).
layout(OPAL_BINDING(0)) uniform sampler2D host_depth;
OPAL_PUSH_CONSTANTS(DownsampleConstants) {
    vec4 inverse_row2;  // row 2 of the inverse projection
    vec4 inverse_row3;  // row 3 of the inverse projection
    vec4 viewport;      // x, y, width, height of the host viewport
    vec4 depth;         // x, y: window depth -> NDC z scale and offset; z: 1 with host depth, 0 without
    vec4 block;         // x: k; y, z: the host pixel of the target's texel (0, 0); w: 0
} params;
layout(location = 0) out float out_nearest;

void main() {
    int k = int(params.block.x + 0.5);
    vec2 origin = params.block.yz + params.block.x * floor(gl_FragCoord.xy);
    vec2 limit = params.viewport.xy + params.viewport.zw;
    vec2 size = vec2(textureSize(host_depth, 0));
    vec4 row_z = params.inverse_row2, row_w = params.inverse_row3;
    vec4 nearest = vec4(kOpalNoGeometry);
    for (int j = 0; j < k; j += 2)
        for (int i = 0; i < k; i += 2) {
            vec2 corner = origin + vec2(i, j);
            // textureGather's texel order: (0, 1), (1, 1), (1, 0), (0, 0) from the group's corner.
            vec4 window = textureGather(host_depth, (corner + 1.0) / size, 0);
            vec4 px = corner.x + vec4(0.5, 1.5, 1.5, 0.5);
            vec4 py = corner.y + vec4(1.5, 1.5, 0.5, 0.5);
            vec4 ndc_x = 2.0 * (px - params.viewport.x) / params.viewport.z - 1.0;
            vec4 ndc_y = 2.0 * (py - params.viewport.y) / params.viewport.w - 1.0;
            vec4 ndc_z = window * params.depth.x + params.depth.y;
            vec4 qz = row_z.x * ndc_x + row_z.y * ndc_y + row_z.z * ndc_z + row_z.w;
            vec4 qw = row_w.x * ndc_x + row_w.y * ndc_y + row_w.z * ndc_z + row_w.w;
            // As opal_linear_depth: behind the eye, at infinity or degenerate is no geometry.
            vec4 depth = -qz / qw;
            bvec4 valid = bvec4(greaterThanEqual(depth, vec4(0.0)));
            valid = bvec4(vec4(valid) * step(vec4(1.0e-30), abs(qw)));
            depth = mix(vec4(kOpalNoGeometry), min(depth, vec4(kOpalNoGeometry)), vec4(valid));
            if (params.depth.z < 0.5) depth = vec4(kOpalNoGeometry);
            // Pixels past the viewport's edge (a block that overhangs it) do not count.
            vec4 inside = step(px, vec4(limit.x)) * step(py, vec4(limit.y));
            nearest = min(nearest, mix(vec4(kOpalNoGeometry), depth, inside));
        }
    out_nearest = min(min(nearest.x, nearest.y), min(nearest.z, nearest.w));
}
