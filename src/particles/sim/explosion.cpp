#include "particles/sim/explosion.h"

#include "particles/sim/emitter.h"

#include <algorithm>
#include <cmath>

namespace opal::particles::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kGravity = 9.81f;          // |g|, m s^-2
constexpr float kAmbient = 293.15f;        // K
constexpr float kIdealGasBuoyancy = kGravity / kAmbient;  // Archimedes for an ideal-gas parcel, linearised

Range constant(float value) { return Range{value, value, Distribution::Uniform}; }
Range uniform(float min, float max) { return Range{min, max, Distribution::Uniform}; }

// Local frame of the explosion: +Y along `up`, right-handed, origin `height` metres above the
// ground point.
void frame(const ExplosionSettings& e, float height, float transform[16]) {
    const float* n = e.up;
    float t[3], b[3];
    tangent_frame(n, t, b);  // (t, b, n) right-handed, so (b, n, t) is too
    for (int r = 0; r < 3; ++r) {
        transform[0 + r] = b[r];
        transform[4 + r] = n[r];
        transform[8 + r] = t[r];
        transform[12 + r] = e.position[r] + n[r] * height * e.scale;
    }
    transform[3] = transform[7] = transform[11] = 0.0f;
    transform[15] = 1.0f;
}

}  // namespace

uint32_t explosion_count(uint32_t paper_count, float count_scale) {
    const double n = std::round(double(paper_count) * double(count_scale));
    return uint32_t(std::max(1.0, n));
}

ExplosionLayerSettings explosion_layer(const ExplosionSettings& e, ExplosionLayer layer) {
    const float s = e.scale;
    ExplosionLayerSettings out;
    SystemSettings& system = out.system;
    EmitterSettings& emitter = out.emitter;
    Dynamics& d = system.dynamics;
    system.capacity = explosion_count(kExplosionPaperCount[uint32_t(layer)], e.count_scale);
    system.seed = e.seed + uint64_t(layer);
    system.threads = e.threads;
    system.max_substep = 1.0f / 60.0f;
    for (int a = 0; a < 3; ++a) d.up[a] = e.up[a];
    d.ambient_temperature = kAmbient;
    d.turbulence_frequency = 0.6f / s;
    d.turbulence_octaves = 2;

    out.ground.type = ColliderType::Plane;
    out.ground.restitution = 0.2f;
    out.ground.friction = 0.3f;
    for (int a = 0; a < 3; ++a) {
        out.ground.center[a] = e.position[a];
        out.ground.normal[a] = e.up[a];
    }

    emitter.mode = EmissionMode::Burst;
    emitter.count = system.capacity;
    emitter.direction_mode = DirectionMode::Radial;
    emitter.temperature = constant(0.0f);  // ambient
    switch (layer) {
        case ExplosionLayer::Dust:
            // Dust thrown up and out from the ground, swirling and slowly settling.
            frame(e, 0.0f, emitter.transform);
            emitter.shape = Shape::Sphere;
            emitter.surface_only = true;
            emitter.sphere_radius = 0.5f * s;
            emitter.start_time = 0.05;
            emitter.direction_mode = DirectionMode::Cone;
            emitter.cone_angle = float(75.0 * kPi / 180.0);
            emitter.speed = uniform(1.5f * s, 3.0f * s);
            emitter.radius = uniform(1.0f * s, 1.6f * s);
            emitter.extinction = constant(0.4f / s);
            emitter.albedo = constant(0.9f);
            emitter.lifetime = uniform(4.0f, 6.0f);
            for (int a = 0; a < 3; ++a) d.gravity[a] = -0.5f * s * e.up[a];
            d.drag = 1.2f;
            d.turbulence_amplitude = 0.8f * s;
            d.radius_growth = 0.3f * s;
            break;
        case ExplosionLayer::Fire:
            // Ignition: a hot ball bursting outwards, slowed by drag, rising and cooling.
            frame(e, 0.5f, emitter.transform);
            emitter.shape = Shape::Sphere;
            emitter.sphere_radius = 0.4f * s;
            emitter.start_time = 0.0;
            emitter.speed = uniform(2.0f * s, 5.0f * s);
            emitter.radius = uniform(0.3f * s, 0.55f * s);
            emitter.extinction = constant(1.0f / s);
            emitter.albedo = constant(0.0f);
            emitter.temperature = uniform(2500.0f, 3200.0f);
            emitter.lifetime = uniform(0.8f, 1.6f);
            d.drag = 3.0f;
            d.buoyancy = 0.15f * kIdealGasBuoyancy * s;
            d.cooling_time = 0.9f;
            d.extinction_time = 0.5f;  // cooled gas turns transparent, not into black soot
            d.turbulence_amplitude = 1.0f * s;
            d.radius_growth = 0.7f * s;
            break;
        case ExplosionLayer::Smoke:
            // Rising smoke: warm puffs released over a second above the fireball.
            frame(e, 1.2f, emitter.transform);
            emitter.shape = Shape::Sphere;
            emitter.sphere_radius = 0.7f * s;
            emitter.mode = EmissionMode::Rate;
            emitter.start_time = 0.25;
            emitter.rate = float(system.capacity) / 1.0f;  // the whole count over one second
            emitter.max_count = system.capacity;
            emitter.direction_mode = DirectionMode::Cone;
            emitter.cone_angle = float(35.0 * kPi / 180.0);
            emitter.speed = uniform(0.5f * s, 1.5f * s);
            emitter.radius = uniform(0.5f * s, 0.8f * s);
            emitter.extinction = constant(0.4f / s);
            emitter.albedo = constant(0.2f);
            emitter.temperature = uniform(600.0f, 900.0f);
            emitter.lifetime = uniform(4.5f, 6.5f);
            d.drag = 1.5f;
            d.buoyancy = 0.3f * kIdealGasBuoyancy * s;
            d.cooling_time = 2.5f;
            d.turbulence_amplitude = 0.6f * s;
            d.radius_growth = 0.45f * s;
            break;
    }
    return out;
}

}  // namespace opal::particles::sim
