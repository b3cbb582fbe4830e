// Argument checks of the ParticleFX optics (opal_particles.h, OPTICS), shared by their C ABI in
// libopal (opal_particles_optics_api.cpp) and the CPU reference renderers in libopal_reference
// (opal_particles_reference_api.cpp): each rejects a bad value with a message naming the
// argument or field and converts floats into the optics core's doubles.
#pragma once

#include "core/result.h"
#include "core/structs.h"
#include "particles/optics/shading.h"

#include <opal/opal_particles.h>

#include <cstdint>
#include <cstdio>

namespace opal::capi::particle_optics {

namespace optics = opal::particles::optics;

// An INVALID_ARGUMENT failure whose format takes the argument's name and a double.
core::Result invalid(uint32_t id, const char* format, const char* argument, double value);

core::Result check_value_finite(double value, const char* argument);
// A finite value in [0, inf); a negative one fails with `id`.
core::Result check_non_negative(double value, uint32_t id, const char* argument);
core::Result check_non_negative_rgb(const float* rgb, uint32_t id, const char* argument);
// g of a phase function: finite and strictly inside (-1, 1).
core::Result check_phase_g(double g, const char* argument);
core::Result check_count(uint64_t count, const char* argument);
core::Result check_capacity(uint64_t have, uint64_t need, const char* argument);
core::Result check_reserved(uint32_t reserved, const char* argument);

// A desc every optics function reads alike: header, no chain.
template <typename T>
core::Result read_desc(const T* desc, uint32_t type, const char* argument, T* out) {
    OPAL_TRY(core::read_struct(nullptr, desc, type, sizeof(T), argument, out));
    char chain[64];
    std::snprintf(chain, sizeof(chain), "%s->header.next", argument);
    return core::walk_chain(nullptr, out->header.next, chain, nullptr, 0, nullptr);
}

// Builds "base->field" (a pointer argument's field) or "base[index].field" (an array
// element's) for messages.
struct Name {
    char text[96];
    Name(const char* base, const char* field) { std::snprintf(text, sizeof(text), "%s->%s", base, field); }
    Name(const char* base, uint32_t index, const char* field) {
        std::snprintf(text, sizeof(text), "%s[%u].%s", base, index, field);
    }
    operator const char*() const { return text; }
};

inline optics::Vec3 vec3(const float* v) { return {v[0], v[1], v[2]}; }

// One particle, every field checked; `indexed` names it base[index], else base.
core::Result read_particle(const opal_particle_sphere_optics& p, const char* base, uint32_t index, bool indexed,
                           optics::ParticleOptics* out);

// rays[0 .. count-1]: not NULL, count > 0, each ray finite, into the view, with a valid scene
// depth.
core::Result check_rays(const opal_particle_ray* rays, uint32_t count);

inline optics::Ray to_ray(const opal_particle_ray& ray) {
    return {vec3(ray.origin), vec3(ray.direction), ray.scene_depth};
}

// Reads and checks an opal_particle_optics_desc; `keep_order` receives its flag.
core::Result read_optics(const opal_particle_optics_desc* desc, const char* argument, optics::Lighting* out,
                         bool* keep_order);

inline void store_rgba(const double rgba[4], float* out) {
    for (int c = 0; c < 4; ++c) out[c] = float(rgba[c]);
}

}  // namespace opal::capi::particle_optics
