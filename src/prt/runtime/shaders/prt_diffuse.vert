#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "prt_uniforms.glsl"

// Diffuse PRT (Sloan, Kautz & Snyder 2002): the exit radiance of each vertex is its transfer
// vector dotted with the object-space light, per colour channel, times its albedo and the
// exposure. The transfer is read from a storage buffer indexed by the vertex index.
layout(OPAL_BINDING(1), std430) readonly buffer PrtTransfer { float transfer[]; };
layout(OPAL_BINDING(2), std430) readonly buffer PrtAlbedo { float albedo[]; };

layout(location = 0) in vec3 in_position;
layout(location = 0) out vec3 radiance;

float light_coefficient(int k) { return prt.light[k >> 2][k & 3]; }

void main() {
    gl_Position = prt.model_view_projection * vec4(in_position, 1.0);
    const int n2 = int(prt.parameters.y);
    const int channels = int(prt.parameters.z);
    const int v = OPAL_VERTEX_INDEX;
    vec3 sum = vec3(0.0);
    if (channels == 1) {
        const int base = v * n2;
        for (int i = 0; i < n2; ++i) {
            const float t = transfer[base + i];
            sum += t * vec3(light_coefficient(i), light_coefficient(n2 + i), light_coefficient(2 * n2 + i));
        }
    } else {
        for (int c = 0; c < 3; ++c) {
            const int base = (v * 3 + c) * n2;
            float s = 0.0;
            for (int i = 0; i < n2; ++i) s += transfer[base + i] * light_coefficient(c * n2 + i);
            sum[c] = s;
        }
    }
    if (prt.parameters.w != 0.0) sum *= vec3(albedo[3 * v], albedo[3 * v + 1], albedo[3 * v + 2]);
    radiance = sum * prt.parameters.x;
}
