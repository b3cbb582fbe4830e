// The particle simulation's settings after the C ABI has checked and normalised them: plain C++
// values the core uses as they are (no validation below src/capi).
#pragma once

#include <cstdint>

namespace opal::particles::sim {

// opal_particle_dynamics, with defaults applied: `up` is unit length, ambient > 0,
// frequency > 0, octaves >= 1.
struct Dynamics {
    float gravity[3] = {0.0f, 0.0f, 0.0f};
    float drag = 0.0f;
    float wind[3] = {0.0f, 0.0f, 0.0f};
    float buoyancy = 0.0f;
    float up[3] = {0.0f, 1.0f, 0.0f};
    float ambient_temperature = 293.15f;
    float cooling_time = 0.0f;  // 0 = no cooling
    float extinction_time = 0.0f;  // 0 = constant extinction
    float radius_growth = 0.0f;
    float turbulence_amplitude = 0.0f;
    float turbulence_frequency = 1.0f;
    uint32_t turbulence_octaves = 1;
};

enum class ColliderType : uint32_t { Plane = 0, Sphere = 1, Box = 2 };

// opal_particle_collider with the plane normal normalised and the box axes completed
// (axes[2] = axes[0] x axes[1]).
struct Collider {
    ColliderType type = ColliderType::Plane;
    float restitution = 0.0f;
    float friction = 0.0f;
    float radius_scale = 0.0f;
    float center[3] = {0.0f, 0.0f, 0.0f};
    float radius = 0.0f;
    float normal[3] = {0.0f, 1.0f, 0.0f};
    float half_extents[3] = {0.0f, 0.0f, 0.0f};
    float axes[3][3] = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
};

enum class Distribution : uint32_t { Uniform = 0, Normal = 1, LogUniform = 2 };

struct Range {
    float min = 0.0f;
    float max = 0.0f;
    Distribution distribution = Distribution::Uniform;
};

enum class Shape : uint32_t { Point = 0, Sphere = 1, Box = 2, MeshSurface = 3 };
enum class EmissionMode : uint32_t { Burst = 0, Rate = 1 };
enum class DirectionMode : uint32_t { Radial = 0, Cone = 1 };

// opal_particle_emitter_desc without the mesh arrays (the Emitter copies those).
struct EmitterSettings {
    Shape shape = Shape::Point;
    bool surface_only = false;
    float transform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // affine, column-major
    float sphere_radius = 1.0f;
    float box_half_extents[3] = {1.0f, 1.0f, 1.0f};
    EmissionMode mode = EmissionMode::Burst;
    uint32_t count = 0;      // Burst
    uint32_t max_count = 0;  // Rate, 0 = no limit
    double start_time = 0.0;
    float rate = 0.0f;
    float duration = 0.0f;
    DirectionMode direction_mode = DirectionMode::Radial;
    float direction[3] = {0.0f, 1.0f, 0.0f};  // unit length
    float cone_angle = 0.0f;
    float velocity_offset[3] = {0.0f, 0.0f, 0.0f};
    Range speed, radius, extinction, albedo;
    Range temperature;  // min = max = 0: the ambient temperature
    Range lifetime;     // min = max = 0: immortal
};

// True when two settings describe the same emission schedule (opal_particle_system_set_emitter
// keeps the schedule then).
bool same_schedule(const EmitterSettings& a, const EmitterSettings& b);

}  // namespace opal::particles::sim
