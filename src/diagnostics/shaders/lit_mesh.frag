#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "scene_uniforms.glsl"

// Lambert from one directional light plus ambient; the CPU reference in the conformance suite
// evaluates exactly this per pixel.
layout(location = 0) in vec3 world_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 normal = normalize(world_normal);
    float lambert = max(dot(normal, scene.light_direction_ambient.xyz), 0.0);
    out_color = vec4(scene.base_color.rgb * (lambert + scene.light_direction_ambient.w), scene.base_color.a);
}
