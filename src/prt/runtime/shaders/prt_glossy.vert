#version 450
#extension GL_GOOGLE_include_directive : require
#include "opal_bindings.glsl"
#include "prt_uniforms.glsl"
#include "prt_diffuse.glsl"

// Glossy PRT from CPCA-compressed transfer matrices (Sloan, Hall, Hart & Snyder 2003):
// the CPU multiplies every cluster's mean and basis matrices by the object-space light (the
// per-cluster products P_k = M_C^k l); here each vertex forms its exit-radiance coefficients
// e = P_0 + sum_k w_k P_k and evaluates them in the reflected view direction
// r = reflect(-view, normal), in the object's frame: L = sum_j y_j(r) e_j, per colour. The
// diffuse term (prt_diffuse.glsl) is added when the lighting has a diffuse transfer.

layout(OPAL_BINDING(3), std430) readonly buffer PrtClusterProducts { float products[]; };
layout(OPAL_BINDING(4), std430) readonly buffer PrtClusterIds { uint cluster_ids[]; };
layout(OPAL_BINDING(5), std430) readonly buffer PrtWeights { float weights[]; };
// Unit object-space normals, 3 floats per vertex (Opal's copy: the host's vertex layout only
// supplies positions).
layout(OPAL_BINDING(6), std430) readonly buffer PrtNormals { float normals[]; };

layout(location = 0) in vec3 in_position;
layout(location = 0) out vec3 radiance;

// y_i(d) for i < order^2 (this library's convention: orthonormal, no Condon-Shortley phase),
// by the recurrences of src/prt/sh/sh.cpp; prt.normalisation holds K_l^|m| at index l^2+l+m.
void sh_basis(int order, vec3 d, out float y[36]) {
    float c[6], s[6];
    c[0] = 1.0;
    s[0] = 0.0;
    for (int m = 1; m < order; ++m) {
        c[m] = d.x * c[m - 1] - d.y * s[m - 1];
        s[m] = d.x * s[m - 1] + d.y * c[m - 1];
    }
    float pmm = 1.0;
    for (int m = 0; m < order; ++m) {
        if (m > 0) pmm *= 2.0 * float(m) - 1.0;
        float p_prev = 0.0, p = pmm;
        for (int l = m; l < order; ++l) {
            if (l > m) {
                const float next = ((2.0 * float(l) - 1.0) * d.z * p - (float(l + m) - 1.0) * p_prev) / float(l - m);
                p_prev = p;
                p = next;
            }
            const int i = l * l + l;
            const float kp = prt.normalisation[(i + m) >> 2][(i + m) & 3] * p;
            if (m == 0) {
                y[i] = kp;
            } else {
                y[i + m] = 1.41421356237 * kp * c[m];
                y[i - m] = 1.41421356237 * kp * s[m];
            }
        }
    }
}

void main() {
    gl_Position = prt.model_view_projection * vec4(in_position, 1.0);
    const int v = prt_vertex();
    const vec3 in_normal = vec3(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
    vec3 sum = prt.parameters.z > 0.0 ? prt_diffuse(v) : vec3(0.0);

    // The reflected view direction in the object's (rotation) frame.
    const vec3 world_position = (prt.model * vec4(in_position, 1.0)).xyz;
    const vec3 world_normal = normalize(mat3(prt.normal_matrix) * in_normal);
    const vec3 to_eye = normalize(prt.eye_world.xyz - world_position);
    const vec3 r = mat3(prt.world_to_object) * reflect(-to_eye, world_normal);
    const int out_order = int(prt.glossy.x);
    const int rows = out_order * out_order;
    const int terms = int(prt.glossy.y) + 1;  // N + 1 products per cluster
    float y[36];
    sh_basis(out_order, normalize(r), y);

    const int cluster = int(cluster_ids[v]);
    vec3 glossy = vec3(0.0);
    for (int ch = 0; ch < 3; ++ch) {
        float l = 0.0;
        for (int k = 0; k < terms; ++k) {
            const float w = k == 0 ? 1.0 : weights[v * (terms - 1) + k - 1];
            const int base = ((cluster * terms + k) * 3 + ch) * rows;
            float e = 0.0;
            for (int j = 0; j < rows; ++j) e += y[j] * products[base + j];
            l += w * e;
        }
        glossy[ch] = l;
    }
    radiance = (sum + glossy) * prt.parameters.x;
}
