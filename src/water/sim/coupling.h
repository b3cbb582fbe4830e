// WaterSurface's rigid-body coupling over the world-units layer (simulation.h), in the form of
// Chentanez & Müller 2010 ("Real-time simulation of large bodies of water with small scale
// details"): a body displaces water and receives buoyancy plus drag from it. The host's physics
// engine owns the bodies; each step it passes a proxy per body (shape, pose and velocity) and
// applies the force and torque returned here.
//
// Frames: world y is up; the water grid spans world x (grid x) and world z (grid y of the
// Simulation), so cell (i, j) covers [i dx, (i + 1) dx] x [j dx, (j + 1) dx] in (x, z), with bed
// z_b and surface eta = z_b + h (Simulation::bed() and surface()) constant over the cell.
// A pose is a position (the point torques are taken about, normally the centre of mass) and a
// unit quaternion (w, x, y, z) rotating body coordinates into world ones (normalised here). The
// shapes are centred on the position in body coordinates: a sphere (radius), a box (half extents
// along the body axes) and a capsule (radius around the segment from -half_height to
// +half_height on the body y axis).
//
// Submerged volume and centroid, integrated per water column: every cell whose square meets the
// body's horizontal bounding box is sampled at S x S points (CouplingSettings::samples, default
// 4, at the centres of an S x S subdivision of the cell). At each point the vertical line meets
// the body in one interval [y_lo, y_hi] (the shapes are convex; exact line intersections), and
//   V_sub = sum over points of max(0, min(y_hi, eta) - max(y_lo, z_b)) (dx / S)^2,
// the centroid being the same sum of each point's overlap times its midpoint. The error is that
// of the point rule on the footprint (of order the sample spacing dx / S times the footprint's
// perimeter, relative to its area) plus eta's variation within a cell; a footprint whose edges
// fall on sample boundaries is exact. Horizontally the centroid may be off by up to half a sample
// spacing (dx / (2 S)) where an edge cuts a sample, so a body at rest can see a spurious torque
// up to F_b dx / (2 S); raise S to shrink it. Columns outside the grid hold no water.
//
// Forces (water density rho_w, gravity g of the Simulation):
//   buoyancy  F_b = rho_w g V_sub, upward, applied at the centroid;
//   drag      F_d = -1/2 rho_w C_d A |v_rel| v_rel, applied at the centroid, where
//             v_rel = v + omega x (c - p) - u_w, the body's velocity at the centroid c minus the
//             water's velocity u_w = (u_x, 0, u_y) at c as sample_surface gives it (queries.h:
//             bilinear between cell centres; shallow water has no vertical velocity), and the
//             frontal area is approximated by
//             A = A_proj(v_rel / |v_rel|) min(1, V_sub / V_body),
//             the body's exact projected area across the flow scaled by its submerged fraction:
//             sphere pi r^2; box 4 (b_y b_z |n_x| + b_x b_z |n_y| + b_x b_y |n_z|) with n the flow
//             direction in body axes and b the half extents; capsule pi r^2 + 4 r l sin(theta)
//             with l the half height and theta the angle between the axis and the flow.
//             C_d is the body's (BodyProxy::drag_coefficient; about 0.47 for a sphere and 1.05
//             for a cube face on). There is no rotational (spin) drag and no added mass.
//   The torque about the position p is (c - p) x (F_b + F_d).
//
// Two-way (displace): with the body in the water, the heightfield carries the water the body
// pushed aside, so the quantity kept is the water's own volume,
//   sum h dx^2 - sum over bodies of V_sub.
// Between two steps the change dV = V_sub(now) - V_sub(before) is added to the water (dV > 0) or
// removed from it (dV < 0) over the disc around the body's (x, z) position that circumscribes its
// horizontal bounding box, with Simulation::add_volume / remove_volume (their rules: an equal rise, or a
// lowering in proportion to depth); the water then carries it away as waves. The disc must cover
// a cell centre (else kInvalidEdit) and a removal must be less than the water there.
#pragma once

#include "water/sim/simulation.h"

#include <cstdint>

namespace opal::water::sim {

enum class BodyShape : uint8_t { kSphere, kBox, kCapsule };

enum class CouplingStatus : uint8_t {
    kOk,
    kInvalidBody,      // a pose, velocity or C_d is not finite, C_d is negative, a size is not
                       // finite and positive, the quaternion is zero, or the shape is unknown
    kInvalidSettings,  // water density not finite and positive, or samples outside 1..64
};

struct BodyProxy {
    BodyShape shape = BodyShape::kSphere;
    double position[3] = {0.0, 0.0, 0.0};          // m, world (y up)
    double rotation[4] = {1.0, 0.0, 0.0, 0.0};     // w, x, y, z: body to world
    double velocity[3] = {0.0, 0.0, 0.0};          // m/s, of the position
    double angular_velocity[3] = {0.0, 0.0, 0.0};  // rad/s, world
    double radius = 0.5;                           // m: sphere, capsule
    double half_extents[3] = {0.5, 0.5, 0.5};      // m: box, along the body axes
    double half_height = 0.5;                      // m: capsule, half its axis segment
    double drag_coefficient = 1.0;                 // C_d
};

struct CouplingSettings {
    double water_density = 1000.0;  // rho_w, kg/m^3
    uint32_t samples = 4;           // S: S x S sample points per cell, 1..64
};

struct BodyForces {
    CouplingStatus status = CouplingStatus::kOk;
    double volume = 0.0;                      // V_sub, m^3
    double centroid[3] = {0.0, 0.0, 0.0};     // of the submerged part (the position when dry)
    double frontal_area = 0.0;                // A, m^2 (0 without relative motion)
    double buoyancy[3] = {0.0, 0.0, 0.0};     // N
    double drag[3] = {0.0, 0.0, 0.0};         // N
    double force[3] = {0.0, 0.0, 0.0};        // buoyancy + drag, N
    double torque[3] = {0.0, 0.0, 0.0};       // about the position, N m
};

CouplingStatus check_body(const BodyProxy& body);
CouplingStatus check_settings(const CouplingSettings& settings);

// The body's whole volume (m^3) and its projected area (m^2) seen along the unit direction
// `direction` (world); the body must have passed check_body.
double body_volume(const BodyProxy& body);
double projected_area(const BodyProxy& body, const double direction[3]);

// V_sub, its centroid, buoyancy, drag and their torque for one body over the current state.
template <typename Real>
BodyForces body_forces(const Simulation<Real>& sim, const BodyProxy& body, const CouplingSettings& settings = {});

// Adds (volume > previous_volume) or removes the difference to the water around the body; see
// the top of this file. Returns the edit's status (kOk with no edit when the two are equal).
template <typename Real>
SimulationStatus displace(Simulation<Real>& sim, const BodyProxy& body, double previous_volume, double volume);

extern template BodyForces body_forces<float>(const Simulation<float>&, const BodyProxy&, const CouplingSettings&);
extern template BodyForces body_forces<double>(const Simulation<double>&, const BodyProxy&, const CouplingSettings&);
extern template SimulationStatus displace<float>(Simulation<float>&, const BodyProxy&, double, double);
extern template SimulationStatus displace<double>(Simulation<double>&, const BodyProxy&, double, double);

}  // namespace opal::water::sim
