#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// Reads the host's depth buffer and writes the view distance of each pixel (R32F), using the
// inverse projection so every clip range, reversed-Z and infinite-far projection works alike.
layout(OPAL_BINDING(1)) uniform sampler2D host_depth;
OPAL_PUSH_CONSTANTS(LinearizeConstants) {
    vec4 inverse_projection_row2;  // row 2 of inverse(projection)
    vec4 inverse_projection_row3;  // row 3 of inverse(projection)
    vec4 depth_to_ndc;             // x: scale, y: offset (ndc_z = depth * x + y)
} params;
layout(location = 0) out vec4 out_distance;

void main() {
    float depth = texelFetch(host_depth, ivec2(gl_FragCoord.xy), 0).r;
    vec4 ndc = vec4(0.0, 0.0, depth * params.depth_to_ndc.x + params.depth_to_ndc.y, 1.0);
    float view_z = dot(params.inverse_projection_row2, ndc) / dot(params.inverse_projection_row3, ndc);
    out_distance = vec4(-view_z, depth, 0.0, 1.0);
}
