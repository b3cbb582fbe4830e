#version 450
// The engine's scene shader for particles_host_vulkan.c (the GL example has the same in its
// source): ground and box, lit by a sun and a constant sky.
layout(push_constant) uniform Scene {
    mat4 view_projection;
    vec4 sun_direction;  // xyz: towards the sun, world space
    vec4 sun_irradiance; // rgb
    vec4 sky_radiance;   // rgb
} scene;

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 albedo;
layout(location = 3) in float id;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec3 v_albedo;
layout(location = 2) out float v_id;

void main() {
    v_normal = normal;
    v_albedo = albedo;
    v_id = id;
    gl_Position = scene.view_projection * vec4(position, 1.0);
}
