// Binding macros: one GLSL 4.50 source serves GL and Vulkan. glslangValidator defines VULKAN
// when it compiles SPIR-V for Vulkan (-V); the GL variant is compiled by the driver without it.
//
//   layout(OPAL_BINDING(2), std140) uniform Camera { ... };
//   layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
//   OPAL_PUSH_CONSTANTS(DrawConstants) { vec4 color; mat4 model; } draw;
//
// Push-constant blocks hold only vec4/mat4 members so std140 (GL) and std430 (Vulkan push
// constants) lay them out identically. On GL they live in uniform block binding 15, which the
// RHI's GL backend reserves.
#ifndef OPAL_BINDINGS_GLSL
#define OPAL_BINDINGS_GLSL

#ifdef VULKAN
#define OPAL_BINDING(n) set = 0, binding = n
#define OPAL_PUSH_CONSTANTS(block_name) layout(push_constant, std430) uniform block_name
#define OPAL_VERTEX_INDEX gl_VertexIndex
#define OPAL_INSTANCE_INDEX gl_InstanceIndex
#else
#define OPAL_BINDING(n) binding = n
#define OPAL_PUSH_CONSTANTS(block_name) layout(binding = 15, std140) uniform block_name
#define OPAL_VERTEX_INDEX gl_VertexID
#define OPAL_INSTANCE_INDEX gl_InstanceID
#endif

#endif
