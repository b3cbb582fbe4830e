#ifndef SCENE_UNIFORMS_GLSL
#define SCENE_UNIFORMS_GLSL
// Per-draw uniforms of the integration test scenes (src/diagnostics/test_scenes.cpp).
layout(OPAL_BINDING(0), std140) uniform SceneUniforms {
    mat4 model_view_projection;
    mat4 normal_matrix;            // world-from-object for normals (upper 3x3 used)
    vec4 base_color;               // linear RGBA
    vec4 light_direction_ambient;  // xyz: unit world direction to the light, w: ambient
} scene;
#endif
