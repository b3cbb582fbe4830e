#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "prt_uniforms.glsl"

// Diffuse PRT (Sloan, Kautz & Snyder 2002): the exit radiance of each vertex is its transfer
// vector dotted with the object-space light, per colour channel, times its albedo and the
// exposure. The transfer is read from a storage buffer indexed by the vertex index, q vec4s
// per (vertex, channel) (coefficients padded with zeros to a multiple of 4).
layout(OPAL_BINDING(1), std430) readonly buffer PrtTransfer { vec4 transfer[]; };
layout(OPAL_BINDING(2), std430) readonly buffer PrtAlbedo { float albedo[]; };

layout(location = 0) in vec3 in_position;
layout(location = 0) out vec3 radiance;

void main() {
    gl_Position = prt.model_view_projection * vec4(in_position, 1.0);
    const int q = int(prt.parameters.y);
    const int channels = int(prt.parameters.z);
    const int v = OPAL_VERTEX_INDEX;
    vec3 sum = vec3(0.0);
    if (channels == 1) {
        const int base = v * q;
        for (int j = 0; j < q; ++j) {
            const vec4 t = transfer[base + j];
            sum += vec3(dot(t, prt.light[j]), dot(t, prt.light[q + j]), dot(t, prt.light[2 * q + j]));
        }
    } else {
        const int base = v * 3 * q;
        for (int j = 0; j < q; ++j) {
            sum.r += dot(transfer[base + j], prt.light[j]);
            sum.g += dot(transfer[base + q + j], prt.light[q + j]);
            sum.b += dot(transfer[base + 2 * q + j], prt.light[2 * q + j]);
        }
    }
    if (prt.parameters.w != 0.0) sum *= vec3(albedo[3 * v], albedo[3 * v + 1], albedo[3 * v + 2]);
    radiance = sum * prt.parameters.x;
}
