#version 450
// Lambert under a sun and a constant sky: radiance = albedo (E cos / pi + L_sky). Alpha carries
// the material id (1 ground, 2 box) for the example's checks.
layout(push_constant) uniform Scene {
    mat4 view_projection;
    vec4 sun_direction;
    vec4 sun_irradiance;
    vec4 sky_radiance;
} scene;

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec3 v_albedo;
layout(location = 2) in float v_id;

layout(location = 0) out vec4 color;

void main() {
    float cosine = max(dot(normalize(v_normal), normalize(scene.sun_direction.xyz)), 0.0);
    color = vec4(v_albedo * (scene.sun_irradiance.rgb * cosine / 3.14159265 + scene.sky_radiance.rgb), v_id);
}
