#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// Writes values far above 1 (and negative ones) into a float target: colour = base * (1 + 15 u)
// + offset * v. The conformance suite checks the read-back against the same formula.
OPAL_PUSH_CONSTANTS(GradientConstants) {
    vec4 base;
    vec4 offset;
} params;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = params.base * (1.0 + 15.0 * uv.x) + params.offset * uv.y;
}
