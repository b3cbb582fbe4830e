#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// One triangle covering the viewport; uv (0,0) at NDC (-1,-1), i.e. texel row 0.
layout(location = 0) out vec2 uv;

void main() {
    vec2 corner = vec2(float((OPAL_VERTEX_INDEX << 1) & 2), float(OPAL_VERTEX_INDEX & 2));
    uv = corner;
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
