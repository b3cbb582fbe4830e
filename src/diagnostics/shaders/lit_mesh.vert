#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "scene_uniforms.glsl"

// Integration test scene: transforms the mesh and passes its world normal to the fragment stage.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) out vec3 world_normal;

void main() {
    gl_Position = scene.model_view_projection * vec4(in_position, 1.0);
    world_normal = mat3(scene.normal_matrix) * in_normal;
}
