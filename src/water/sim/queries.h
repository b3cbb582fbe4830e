// Batched queries of a WaterSurface simulation's free surface in world units (metres), over a
// const Simulation<Real> (simulation.h). The world is y up; the grid spans world x (the
// simulation's x axis) and world z (the simulation's y axis): cell (i, j) has its centre at
// world ((i + 1/2) dx, (j + 1/2) dx) in (x, z), and the domain is [0, nx dx] x [0, ny dx].
//
// Point samples: every field is bilinearly interpolated between the four nearest cell centres.
//   - A periodic axis wraps: a position p and p + k * width (any integer k) give the same
//     sample, and between the domain edge and the first centre the interpolation runs between
//     the last and the first cell.
//   - A non-periodic axis clamps: between the domain edge and the first (or last) cell centre
//     the value is that of the edge cell along that axis; a position outside [0, width] is
//     clamped the same way and flagged `outside` (the edges themselves are inside).
//   - Surface normal: the gradient of eta at each cell centre by central differences (one-sided
//     on the first and last cell of a non-periodic axis, zero along an axis of one cell),
//     bilinearly interpolated, then n = (-d eta/dx, 1, -d eta/dz) / |...| (unit, pointing up).
//     A planar eta gives its exact normal everywhere.
//   - Wet: the interpolated depth is above kWetDepth.
//   - A coordinate that is not finite gives outside = true, wet = false and NaN fields.
//
// Rays: origin and direction in world (x, y, z); the direction need not be unit length (it is
// normalised) and t is the distance in metres along it, hit = origin + t * direction / |direction|.
// Over the part of [0, max_distance] where the ray is inside the domain (non-periodic axes
// bound it; periodic axes do not), the height above the surface s(t) = y(t) - eta(x(t), z(t))
// (eta as for point samples) is sampled in equal steps of at most half a cell along the ray;
// the first step over which s changes sign or reaches 0 is bisected until its bracket is at most
// `tolerance` long, and t is that bracket's midpoint (so within tolerance / 2 of the crossing of
// the sampled surface). Either direction of crossing counts, so an origin under the surface
// finds the first point where the ray leaves the water. A crossing and its return within one
// step (a crest thinner than half a cell along the ray) can be missed.
//
// Results: kHit; kOutside when the ray never meets the domain within max_distance; kNoCrossing
// when it is inside but s keeps its sign up to max_distance or the domain's edge; kInvalid for
// an origin or direction that is not finite, a zero direction, or settings that are not finite
// and positive. Every result but kHit leaves t and point NaN.
//
// The queries read the simulation's current world fields; they allocate nothing and run on the
// calling thread.
#pragma once

#include "water/sim/simulation.h"

#include <cstddef>
#include <cstdint>

namespace opal::water::sim {

constexpr double kWetDepth = 1e-4;  // m: a sample is wet when its depth is above this

struct SurfaceSample {
    double height = 0.0;      // eta = z_b + h, m
    double depth = 0.0;       // h, m
    double velocity_x = 0.0;  // u along world x, m/s
    double velocity_z = 0.0;  // u along world z (the simulation's y), m/s
    double normal[3] = {0.0, 1.0, 0.0};  // unit, world (x, y, z), y >= 0
    bool wet = false;         // depth > kWetDepth
    bool outside = false;     // outside the domain along a non-periodic axis (or not finite)
};

// Samples count points (x[k], z[k]) in metres into out[k].
template <typename Real>
void sample_surface(const Simulation<Real>& sim, const double* x, const double* z, size_t count, SurfaceSample* out);

struct SurfaceRay {
    double origin[3] = {0.0, 0.0, 0.0};     // world (x, y, z), m
    double direction[3] = {0.0, -1.0, 0.0}; // any non-zero length
};

struct RaySettings {
    double max_distance = 100.0;  // m along the ray, finite and > 0
    double tolerance = 1e-6;      // m, the longest final bisection bracket, finite and > 0
};

enum class RayResult : uint8_t { kHit, kOutside, kNoCrossing, kInvalid };

struct RayHit {
    RayResult result = RayResult::kInvalid;
    double t = 0.0;                   // m along the normalised direction (NaN unless kHit)
    double point[3] = {0.0, 0.0, 0.0};  // origin + t * unit direction (NaN unless kHit)
};

// Intersects count rays with the free surface into out[k].
template <typename Real>
void intersect_surface(const Simulation<Real>& sim, const SurfaceRay* rays, size_t count, const RaySettings& settings,
                       RayHit* out);

extern template void sample_surface<float>(const Simulation<float>&, const double*, const double*, size_t,
                                           SurfaceSample*);
extern template void sample_surface<double>(const Simulation<double>&, const double*, const double*, size_t,
                                            SurfaceSample*);
extern template void intersect_surface<float>(const Simulation<float>&, const SurfaceRay*, size_t,
                                              const RaySettings&, RayHit*);
extern template void intersect_surface<double>(const Simulation<double>&, const SurfaceRay*, size_t,
                                               const RaySettings&, RayHit*);

}  // namespace opal::water::sim
