#ifndef PRT_UNIFORMS_GLSL
#define PRT_UNIFORMS_GLSL
// Per-draw uniforms of the PRT lighting runtime (src/prt/runtime/runtime.h, DiffuseUniforms).
layout(OPAL_BINDING(0), std140) uniform PrtUniforms {
    mat4 model_view_projection;
    vec4 parameters;  // x: exposure, y: coefficients per channel (n^2), z: transfer channels (1 or 3), w: 1 = albedo
    vec4 light[27];   // object-space RGB light: coefficient k = c * n^2 + i is light[k / 4][k % 4]
} prt;
#endif
