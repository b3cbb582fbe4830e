// The shading model of a particle (paper section 2, eq. 1): its optical properties, the
// lighting it scatters, and premultiplied "over". The CPU reference that composites particle
// systems along rays with them is reference.h (libopal_reference).
#pragma once

#include "particles/optics/opacity.h"
#include "particles/optics/phase.h"

namespace opal::particles::optics {

struct ParticleOptics {
    Sphere sphere;
    double albedo = 0;    // a in [0, 1]
    double phase_g = 0;   // (-1, 1)
    double emission[3] = {0, 0, 0};  // Le, linear RGB radiance
};

struct Lighting {
    RayModel ray_model = RayModel::Paper;
    DensityProfile profile = DensityProfile::RimFade;
    PhaseFunction phase = PhaseFunction::HenyeyGreenstein;
    double near_plane = 0;
    Vec3 light_direction;  // unit, towards the light; zero when there is no light
    double light_irradiance[3] = {0, 0, 0};
    double ambient_radiance[3] = {0, 0, 0};
};

// Premultiplied over: dst = src + (1 - src.a) dst, on all four channels.
void blend_over(const double source[4], double destination[4]);

}  // namespace opal::particles::optics
