#ifndef PRT_DIFFUSE_GLSL
#define PRT_DIFFUSE_GLSL
// The diffuse PRT term (Sloan, Kautz & Snyder 2002): vertex v's transfer vector dotted with the
// object-space light per colour channel, times its albedo. The transfer is read from a storage
// buffer indexed by the vertex index, q vec4s per (vertex, channel) (coefficients padded with
// zeros to a multiple of 4); a monochrome transfer is dotted with each colour of the light.
layout(OPAL_BINDING(1), std430) readonly buffer PrtTransfer { vec4 transfer[]; };
layout(OPAL_BINDING(2), std430) readonly buffer PrtAlbedo { float albedo[]; };

vec3 prt_diffuse(int v) {
    const int q = int(prt.parameters.y);
    const int channels = int(prt.parameters.z);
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
    return sum;
}
#endif
