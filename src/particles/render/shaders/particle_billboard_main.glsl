// The spherical-billboard fragment (Umenhoffer, Szirmay-Kalos & Szijarto 2006, section 3) and
// its planar comparisons; the same arithmetic as src/particles/optics/opacity.cpp in float.
// Included by three fragment shaders that differ in their outputs:
//   PARTICLE_COLOR_OUTPUT  premultiplied (alpha (a C + (1 - a) Le), alpha) for "over" blending;
//   PARTICLE_HEAT_OUTPUT   premultiplied (alpha h G, alpha h B, 0, alpha) into the heat target
//                          (G, B: the detail volume's heat channels at the fragment).
// Each defines the location of the outputs it has; PARTICLE_FULL adds the detail volume and the
// LINEAR profile (the heat variants always have them); PARTICLE_DIRECT or PARTICLE_REDUCED fixes
// the pass (llvmpipe and lavapipe would run both sides of a uniform branch).
#ifndef PARTICLE_BILLBOARD_MAIN_GLSL
#define PARTICLE_BILLBOARD_MAIN_GLSL
#include "particle_common.glsl"

layout(OPAL_BINDING(2), std430) readonly buffer BlackbodyTable {
    float blackbody_rgb[];  // N RGB texels (opal_particle_blackbody_table's LAYOUT)
};
layout(OPAL_BINDING(3)) uniform sampler2D host_depth;
#ifdef PARTICLE_FULL
layout(OPAL_BINDING(4)) uniform sampler3D detail_volume;  // R: v, G and B: heat offset; REPEAT
#endif

layout(location = 0) flat in vec4 v_center_radius;  // the particle's record (see the vertex shader)
layout(location = 1) flat in vec4 v_material;
layout(location = 2) flat in vec4 v_plane;
#ifdef PARTICLE_COLOR_OUTPUT
layout(location = PARTICLE_COLOR_OUTPUT) out vec4 out_color;
#endif
#ifdef PARTICLE_HEAT_OUTPUT
layout(location = PARTICLE_HEAT_OUTPUT) out vec4 out_heat;
#endif

const float kPi = 3.14159265358979323846;
const int kSpherical = 0, kSphericalPerspective = 1, kPlanar = 2, kSoft = 3;

vec3 unproject(vec2 ndc, float z) {
    vec4 p = u.inverse_projection * vec4(ndc, z, 1.0);
    return p.xyz / p.w;
}

// Zs: the host's depth buffer linearised through the inverse projection (every clip range,
// reversed Z and infinite far alike; the far end of an infinite projection is no geometry).
// Reduced pass (lowres.w = 1): binding 3 holds the block's nearest linear depth
// (particle_depth_downsample). Otherwise the host's pixel.
// PARTICLE_REDUCED / PARTICLE_DIRECT fix the pass at compile time (the billboard variants);
// without either (the heat variants) the uniform decides.
float scene_depth(vec2 pixel) {
#if defined(PARTICLE_REDUCED)
    return texelFetch(host_depth, ivec2(gl_FragCoord.xy), 0).r;
#elif defined(PARTICLE_DIRECT)
    return host_linear_depth(host_depth, pixel);
#else
    if (u.lowres.w > 0.5) return texelFetch(host_depth, ivec2(gl_FragCoord.xy), 0).r;
    return host_linear_depth(host_depth, pixel);
#endif
}

float phase(float mu, float g) {
    float denominator = pow(max(1.0 + g * g - 2.0 * g * mu, 1.0e-12), 1.5);
    if (u.light_irradiance.w < 0.5) return (1.0 - g * g) / (4.0 * kPi * denominator);
    return 3.0 * (1.0 - g * g) * (1.0 + mu * mu) / (8.0 * kPi * (2.0 + g * g) * denominator);
}

vec3 blackbody(float temperature) {
    float last = u.table.x - 1.0;
    float x = clamp((temperature - u.table.y) * u.table.z, 0.0, last);
    int i = int(min(floor(x), last - 1.0));
    float t = x - float(i);
    vec3 a = vec3(blackbody_rgb[3 * i], blackbody_rgb[3 * i + 1], blackbody_rgb[3 * i + 2]);
    vec3 b = vec3(blackbody_rgb[3 * i + 3], blackbody_rgb[3 * i + 4], blackbody_rgb[3 * i + 5]);
    return mix(a, b, t);
}

// Antiderivative of sqrt(d^2 + u^2) in u, for the LINEAR density profile.
float chord_integral(float d, float x) {
    if (d <= 0.0) return 0.5 * x * abs(x);
    return 0.5 * (x * sqrt(d * d + x * x) + d * d * asinh(x / d));
}

void main() {
    vec3 center = v_center_radius.xyz;
    float r = v_center_radius.w;
    float center_depth = -center.z;
    float f = u.depth_params.w;
    int mode = int(u.modes.x + 0.5);

    // The host pixel this fragment stands for (reduced pass: the centre of its k x k block).
#if defined(PARTICLE_REDUCED)
    vec2 pixel = u.lowres.yz + u.lowres.x * gl_FragCoord.xy;
#elif defined(PARTICLE_DIRECT)
    vec2 pixel = gl_FragCoord.xy;
#else
    vec2 pixel = u.lowres.w > 0.5 ? u.lowres.yz + u.lowres.x * gl_FragCoord.xy : gl_FragCoord.xy;
#endif
    vec2 ndc = 2.0 * (pixel - u.viewport.xy) / u.viewport.zw - 1.0;
    vec3 origin = unproject(ndc, 0.25);
    vec3 direction = unproject(ndc, 0.75) - origin;
    if (direction.z > 0.0) direction = -direction;  // oriented into the view
    float zs = scene_depth(pixel);

    float distance;
    float s;
    float u0 = 0.0, u1 = 0.0;  // the kept segment along the ray, from its point closest to P
    vec2 local;                // (Q.xy - P.xy) / (2 r): the detail volume's footprint
    float fade = 1.0;
    if (mode == kSphericalPerspective) {
        vec3 v = normalize(direction);
        vec3 to_center = center - origin;
        distance = length(cross(to_center, v));
        if (!(distance < r)) discard;
        float half_chord = sqrt((r - distance) * (r + distance));
        float closest = dot(to_center, v);
        float t_near = -(f + origin.z) / v.z;
        float t_scene = -(zs + origin.z) / v.z;
        u0 = max(t_near, closest - half_chord) - closest;
        u1 = min(t_scene, closest + half_chord) - closest;
        s = max(0.0, u1 - u0);
        local = (origin.xy + closest * v.xy - center.xy) / (2.0 * r);
    } else {
        // Q: the pixel ray at the quad's plane (spherical: z_p + r, planar: z_p); the ray is
        // replaced by the line parallel to z through Q (the paper's approximation).
        float plane_depth = v_plane.x;
        float t = -(plane_depth + origin.z) / direction.z;
        vec2 q = origin.xy + t * direction.xy;
        distance = length(q - center.xy);
        if (!(distance < r)) discard;
        local = (q - center.xy) / (2.0 * r);
        float half_chord = sqrt((r - distance) * (r + distance));
        if (mode == kSpherical) {
            // s = max(0, min(Zs, B) - max(f, F)): the clamp the paper's code lacks.
            u0 = max(f, center_depth - half_chord) - center_depth;
            u1 = min(zs, center_depth + half_chord) - center_depth;
            s = max(0.0, u1 - u0);
        } else {
            // A classic billboard: the whole chord, cut by a hard depth test at z_p.
            if (plane_depth > zs || plane_depth < f) discard;
            u0 = -half_chord;
            u1 = half_chord;
            s = 2.0 * half_chord;
            if (mode == kSoft) {
                float soft = u.modes.w > 0.0 ? u.modes.w : r;
                fade = clamp((zs - center_depth) / soft, 0.0, 1.0);
            }
        }
    }

    // The detail volume at the particle's sub-rectangle and time (DETAIL VOLUME in
    // opal_particles.h); read for VOLUME detail and for heat.
    // The lean variant (PARTICLE_FULL undefined) has neither the volume nor the LINEAR profile:
    // llvmpipe and lavapipe run both sides of a branch under a mask, so a volume read that a
    // uniform turns off would still cost a trilinear 3D fetch per fragment.
    vec4 texel = vec4(1.0, 0.0, 0.0, 0.0);
#ifdef PARTICLE_FULL
    bool detail = u.detail.x > 0.5;
#ifdef PARTICLE_HEAT_OUTPUT
    bool read_volume = true;
#else
    bool read_volume = detail;
#endif
    if (read_volume) {
        float offset = v_plane.z;  // the particle's detail phase
        vec3 uvw = vec3(fract(37.0 * offset) + u.detail.w * local.x, fract(61.0 * offset) + u.detail.w * local.y,
                        fract(u.detail2.x) + offset);
        texel = textureLod(detail_volume, uvw, 0.0);
    }
#else
    const bool detail = false;
#endif
    float tau = v_material.x;
    if (detail) tau *= 1.0 + u.detail.y * (texel.r - 1.0);  // exactly tau where v = 1
    float optical_depth;
    if (u.modes.y < 0.5) {
        optical_depth = tau * (1.0 - distance / r) * s;  // eq. 3: rim fade
    } else {
        optical_depth = tau * s;  // constant density
#ifdef PARTICLE_FULL
        if (u.modes.y > 1.5) {
            // Linear density tau (1 - |x - P| / r), integrated exactly over the kept segment.
            optical_depth = s > 0.0 ? max(0.0, tau * (s - (chord_integral(distance, u1) - chord_integral(distance, u0)) / r))
                                    : 0.0;
        }
#endif
    }
    float alpha = (1.0 - exp(-optical_depth)) * fade;

#ifdef PARTICLE_COLOR_OUTPUT
    vec3 radiance;
    if (u.modes.z > 0.5) {
        float temperature = v_material.z;
        if (detail) temperature += u.detail.z * (texel.r - 1.0);  // T_i + T1 (v - 1)
        radiance = u.ambient.w * blackbody(temperature);  // fire: emission only
    } else {
        float mu = clamp(dot(u.light_direction.xyz, normalize(direction)), -1.0, 1.0);
        vec3 scattered = u.light_irradiance.rgb * phase(mu, u.light_direction.w) + u.ambient.rgb;
        radiance = v_material.y * scattered;
    }
    out_color = vec4(alpha * radiance, alpha);
#endif
#ifdef PARTICLE_HEAT_OUTPUT
    out_heat = vec4(alpha * u.detail2.y * texel.gb, 0.0, alpha);
#endif
}
#endif
