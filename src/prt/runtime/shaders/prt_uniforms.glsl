#ifndef PRT_UNIFORMS_GLSL
#define PRT_UNIFORMS_GLSL
// Per-draw uniforms of the PRT lighting runtime (src/prt/runtime/runtime.h, DiffuseUniforms).
// Coefficient vectors are padded to whole vec4s: q = ceil(n^2 / 4) vec4s per channel, the
// padding zero, so the vertex stage reads and dots four coefficients at a time.
layout(OPAL_BINDING(0), std140) uniform PrtUniforms {
    mat4 model_view_projection;
    vec4 parameters;  // x: exposure, y: vec4s per channel (q), z: transfer channels (1 or 3), w: 1 = albedo
    vec4 light[27];   // object-space RGB light: channel c, coefficients 4j..4j+3 in light[c * q + j]
} prt;
#endif
