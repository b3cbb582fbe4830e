#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// One triangle that covers the pass's viewport (draw(3), no vertex buffer): the vertex shader
// of every full-screen pass (screen/passes.h).
void main() {
    vec2 corner = vec2(float((OPAL_VERTEX_INDEX << 1) & 2), float(OPAL_VERTEX_INDEX & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.5, 1.0);
}
