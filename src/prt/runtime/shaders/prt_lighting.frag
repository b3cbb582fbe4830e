#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// Writes the interpolated per-vertex PRT radiance as linear RGB (no tone mapping).
layout(location = 0) in vec3 radiance;
layout(location = 0) out vec4 out_color;

void main() { out_color = vec4(radiance, 1.0); }
