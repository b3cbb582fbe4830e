#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"

// Compute conformance kernel: exact integer and float work whose results a CPU reproduces
// bit for bit. values[i] = float(hash(i + seed) & 0xFFFF) * scale + bias; the storage image
// receives (x, y, x * y, hash(x + width * y) & 0xFF).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(OPAL_BINDING(0), std430) buffer Values { float values[]; };
layout(OPAL_BINDING(1), rgba32f) uniform writeonly image2D grid;
OPAL_PUSH_CONSTANTS(HashConstants) {
    uvec4 counts;  // x: value count, y: seed, z: grid width, w: grid height
    vec4 affine;   // x: scale, y: bias
} params;

uint hash(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

void main() {
    uvec2 cell = gl_GlobalInvocationID.xy;
    uint index = cell.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + cell.x;
    if (index < params.counts.x) {
        values[index] = float(hash(index + params.counts.y) & 0xFFFFu) * params.affine.x + params.affine.y;
    }
    if (cell.x < params.counts.z && cell.y < params.counts.w) {
        float x = float(cell.x), y = float(cell.y);
        imageStore(grid, ivec2(cell), vec4(x, y, x * y, float(hash(cell.x + params.counts.z * cell.y) & 0xFFu)));
    }
}
