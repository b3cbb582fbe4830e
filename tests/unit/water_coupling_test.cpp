// The WaterSurface rigid-body coupling (water/sim/coupling.h) against known answers in still
// water of depth 2 m (rho_w = 1000 kg/m^3, g = 9.81 m/s^2, dx = 0.1 m, 4 x 4 samples per cell):
// a half-submerged 1 m^3 box (V_sub = 0.5 m^3, buoyancy 4905 N, centroid 0.25 m below eta), a
// submerged sphere (4/3 pi r^3 = 0.523599 m^3 at r = 0.5), capsules, a dry body, a rotated box,
// drag 1/2 rho C_d A v^2, the equilibrium draft 0.5 m of a density-500 cube and the
// volume-conserving displacement edit.
#include "water/sim/coupling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using opal::water::sim::body_forces;
using opal::water::sim::body_volume;
using opal::water::sim::BodyForces;
using opal::water::sim::BodyProxy;
using opal::water::sim::BodyShape;
using opal::water::sim::CouplingSettings;
using opal::water::sim::CouplingStatus;
using opal::water::sim::displace;
using opal::water::sim::Simulation;
using opal::water::sim::SimulationSettings;
using opal::water::sim::SimulationStatus;

constexpr double kG = 9.81, kRho = 1000.0, kDepth = 2.0, kPi = 3.14159265358979323846;
// The grid is 4 m x 4 m; bodies sit near its middle, off the cell and sample rows.
constexpr double kX = 2.03, kZ = 1.97;

Simulation<double> still_water() {
    SimulationSettings s;
    s.nx = s.ny = 40;
    s.cell_size = 0.1;
    s.gravity = kG;
    s.depth = kDepth;
    EXPECT_EQ(opal::water::sim::check_settings(s), SimulationStatus::kOk);
    return Simulation<double>(s);
}

BodyProxy box(double y, double half = 0.5) {
    BodyProxy b;
    b.shape = BodyShape::kBox;
    b.position[0] = kX;
    b.position[1] = y;
    b.position[2] = kZ;
    b.half_extents[0] = b.half_extents[1] = b.half_extents[2] = half;
    return b;
}

BodyProxy sphere(double y, double r) {
    BodyProxy b = box(y);
    b.shape = BodyShape::kSphere;
    b.radius = r;
    return b;
}

// A rotation of `degrees` about the world axis (ax, ay, az) (unit).
void rotate(BodyProxy* b, double degrees, double ax, double ay, double az) {
    const double half = 0.5 * degrees * kPi / 180.0, s = std::sin(half);
    b->rotation[0] = std::cos(half);
    b->rotation[1] = s * ax;
    b->rotation[2] = s * ay;
    b->rotation[3] = s * az;
}

BodyForces forces(const Simulation<double>& sim, const BodyProxy& b) {
    const BodyForces f = body_forces(sim, b);
    EXPECT_EQ(f.status, CouplingStatus::kOk);
    return f;
}

// --- A 1 m^3 box with its centre at eta = 2 m: half submerged.
TEST(WaterCoupling, HalfSubmergedBox) {
    const Simulation<double> sim = still_water();
    const BodyForces f = forces(sim, box(kDepth));
    std::printf("half-submerged box: V_sub %.6f m^3, buoyancy %.3f N, centroid %.6f m below eta\n", f.volume,
                f.buoyancy[1], kDepth - f.centroid[1]);
    EXPECT_NEAR(f.volume, 0.5, 0.005);
    EXPECT_NEAR(f.buoyancy[1], 4905.0, 49.05);
    EXPECT_NEAR(f.force[1], kRho * kG * f.volume, 1e-9);
    EXPECT_NEAR(kDepth - f.centroid[1], 0.25, 0.0025);
    // Horizontally the point rule places the centroid within half a sample spacing (dx / 8) of
    // the exact one (here the box's edges fall inside sample cells: 5 mm off); at rest there is
    // no drag and the torque is that offset times the buoyancy.
    const double half_spacing = 0.1 / 8.0;
    EXPECT_NEAR(f.centroid[0], kX, half_spacing);
    EXPECT_NEAR(f.centroid[2], kZ, half_spacing);
    EXPECT_NEAR(f.torque[0], (f.centroid[2] - kZ) * -f.force[1], 1e-9);
    EXPECT_NEAR(f.torque[2], (f.centroid[0] - kX) * f.force[1], 1e-9);
    EXPECT_NEAR(f.torque[1], 0.0, 1e-9);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(f.drag[i], 0.0);
    // Centred on sample rows (edges on cell boundaries) the centroid is exact and the torque 0.
    BodyProxy aligned = box(kDepth);
    aligned.position[0] = aligned.position[2] = 2.0;
    const BodyForces g = forces(sim, aligned);
    EXPECT_NEAR(g.centroid[0], 2.0, 1e-12);
    EXPECT_NEAR(g.centroid[2], 2.0, 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(g.torque[i], 0.0, 1e-9);
}

TEST(WaterCoupling, SubmergedSphere) {
    const Simulation<double> sim = still_water();
    const BodyForces f = forces(sim, sphere(1.0, 0.5));
    const double exact = 4.0 / 3.0 * kPi * 0.125;
    std::printf("submerged sphere: V_sub %.6f m^3 (exact %.6f), relative error %.2e\n", f.volume, exact,
                f.volume / exact - 1.0);
    EXPECT_NEAR(exact, 0.523599, 1e-6);
    EXPECT_NEAR(f.volume, exact, 0.01 * exact);
    EXPECT_NEAR(f.centroid[1], 1.0, 1e-9);
    EXPECT_NEAR(f.buoyancy[1], kRho * kG * exact, 0.01 * kRho * kG * exact);
}

// The run-time float grid gives the same answer (the integration is in double).
TEST(WaterCoupling, FloatGrid) {
    SimulationSettings s;
    s.nx = s.ny = 40;
    s.cell_size = 0.1;
    s.gravity = kG;
    s.depth = kDepth;
    const Simulation<float> sim(s);
    const BodyForces f = body_forces(sim, box(kDepth));
    EXPECT_EQ(f.status, CouplingStatus::kOk);
    EXPECT_NEAR(f.volume, 0.5, 0.005);
    EXPECT_NEAR(f.buoyancy[1], 4905.0, 49.05);
}

TEST(WaterCoupling, BodyAboveWaterHasNoForce) {
    const Simulation<double> sim = still_water();
    BodyProxy b = box(kDepth + 0.501);
    b.velocity[0] = 1.0;
    b.angular_velocity[1] = 2.0;
    const BodyForces f = forces(sim, b);
    EXPECT_EQ(f.volume, 0.0);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(f.force[i], 0.0);
        EXPECT_EQ(f.torque[i], 0.0);
    }
    // The same box just touching the water has a force.
    EXPECT_GT(forces(sim, box(kDepth + 0.45)).force[1], 0.0);
}

TEST(WaterCoupling, RefusesInvalidBodiesAndSettings) {
    const Simulation<double> sim = still_water();
    BodyProxy b = sphere(1.0, 0.0);
    EXPECT_EQ(body_forces(sim, b).status, CouplingStatus::kInvalidBody);
    b = sphere(1.0, 0.5);
    b.rotation[0] = 0.0;
    EXPECT_EQ(body_forces(sim, b).status, CouplingStatus::kInvalidBody);
    b = sphere(1.0, 0.5);
    b.velocity[2] = std::nan("");
    EXPECT_EQ(body_forces(sim, b).status, CouplingStatus::kInvalidBody);
    CouplingSettings s;
    s.samples = 0;
    EXPECT_EQ(body_forces(sim, sphere(1.0, 0.5), s).status, CouplingStatus::kInvalidSettings);
    EXPECT_EQ(body_forces(sim, sphere(1.0, 0.5), s).volume, 0.0);
}

// --- The same half-submerged box turned 45 degrees about y: the same V_sub (its footprint is now
// a diamond, which the sampling resolves to a fraction of the sample spacing).
TEST(WaterCouplingShapes, RotatedBoxSameVolume) {
    const Simulation<double> sim = still_water();
    BodyProxy b = box(kDepth);
    rotate(&b, 45.0, 0.0, 1.0, 0.0);
    const BodyForces turned = forces(sim, b), straight = forces(sim, box(kDepth));
    std::printf("box turned 45 deg about y: V_sub %.6f m^3 (axis-aligned %.6f)\n", turned.volume, straight.volume);
    EXPECT_NEAR(turned.volume, straight.volume, 0.01 * straight.volume);
    EXPECT_NEAR(turned.volume, 0.5, 0.005);
    EXPECT_NEAR(kDepth - turned.centroid[1], 0.25, 0.0025);
}

// A box tilted about z with its centre at eta is still half submerged (it is symmetric about its
// centre), and the buoyancy's torque rights it: it turns the body back against its tilt.
TEST(WaterCouplingShapes, TiltedBoxRightingTorque) {
    const Simulation<double> sim = still_water();
    BodyProxy b = box(kDepth, 0.5);
    b.half_extents[0] = 1.0;  // a 2 x 1 x 1 m plank, stable flat
    rotate(&b, 10.0, 0.0, 0.0, 1.0);
    const BodyForces f = forces(sim, b);
    EXPECT_NEAR(f.volume, 1.0, 0.01);
    EXPECT_LT(f.torque[2], 0.0);
    EXPECT_NEAR(f.torque[2], (f.centroid[0] - kX) * f.force[1], 1e-6 * std::fabs(f.torque[2]));
}

TEST(WaterCouplingShapes, CapsuleVolume) {
    const Simulation<double> sim = still_water();
    BodyProxy c = sphere(1.0, 0.3);
    c.shape = BodyShape::kCapsule;
    c.half_height = 0.4;
    const double exact = kPi * 0.09 * 0.8 + 4.0 / 3.0 * kPi * 0.027;
    EXPECT_NEAR(body_volume(c), exact, 1e-12);
    const double upright = forces(sim, c).volume;
    rotate(&c, 90.0, 1.0, 0.0, 0.0);
    const double lying = forces(sim, c).volume;
    rotate(&c, 30.0, 0.6, 0.0, 0.8);
    const double tilted = forces(sim, c).volume;
    std::printf("capsule: exact %.6f, upright %.6f, lying %.6f, tilted %.6f m^3\n", exact, upright, lying, tilted);
    for (double v : {upright, lying, tilted}) EXPECT_NEAR(v, exact, 0.01 * exact);
    // Lying at eta it is half submerged.
    c.position[1] = kDepth;
    rotate(&c, 90.0, 1.0, 0.0, 0.0);
    EXPECT_NEAR(forces(sim, c).volume, 0.5 * exact, 0.005 * exact);
}

// --- A body moving at 1 m/s through still water: drag opposite to the velocity, of magnitude
// 1/2 rho C_d A v^2 with A the projected area times the submerged fraction.
TEST(WaterCouplingDrag, SubmergedSphereMovingAtOneMetrePerSecond) {
    const Simulation<double> sim = still_water();
    BodyProxy b = sphere(1.0, 0.5);
    b.drag_coefficient = 0.47;
    b.velocity[0] = 0.6;
    b.velocity[2] = -0.8;
    const BodyForces f = forces(sim, b);
    const double expected = 0.5 * kRho * 0.47 * kPi * 0.25 * 1.0;
    const double magnitude = std::sqrt(f.drag[0] * f.drag[0] + f.drag[1] * f.drag[1] + f.drag[2] * f.drag[2]);
    std::printf("sphere drag: %.4f N (formula %.4f N)\n", magnitude, expected);
    EXPECT_NEAR(magnitude, expected, 0.01 * expected);
    EXPECT_NEAR(f.drag[0] / magnitude, -0.6, 1e-9);
    EXPECT_NEAR(f.drag[2] / magnitude, 0.8, 1e-9);
    EXPECT_NEAR(f.drag[1], 0.0, 1e-9);
}

TEST(WaterCouplingDrag, HalfSubmergedBoxMovingAtOneMetrePerSecond) {
    const Simulation<double> sim = still_water();
    BodyProxy b = box(kDepth);
    b.drag_coefficient = 1.05;
    b.velocity[0] = -1.0;
    const BodyForces f = forces(sim, b);
    // Face on: A = 1 m^2 x the submerged half.
    const double expected = 0.5 * kRho * 1.05 * 0.5 * 1.0;
    std::printf("box drag: %.4f N (formula %.4f N), A %.6f m^2\n", f.drag[0], expected, f.frontal_area);
    EXPECT_NEAR(f.frontal_area, 0.5, 0.005);
    EXPECT_NEAR(f.drag[0], expected, 0.01 * expected);
    EXPECT_EQ(f.drag[1], 0.0);
    EXPECT_EQ(f.drag[2], 0.0);
    // Moving with the water there is no drag: water at -1 m/s along x everywhere.
    Simulation<double> moving = still_water();
    std::vector<double> h(40 * 40, kDepth), u(40 * 40, -1.0);
    ASSERT_EQ(moving.set_state(h.data(), u.data(), nullptr), SimulationStatus::kOk);
    EXPECT_NEAR(forces(moving, b).drag[0], 0.0, 1e-9);
}

// A spinning sphere's surface speed at the centroid is zero (it is its centre): no drag; a box
// spinning about a vertical axis away from its centroid does feel one, at its centroid.
TEST(WaterCouplingDrag, AngularVelocityAtTheCentroid) {
    const Simulation<double> sim = still_water();
    BodyProxy s = sphere(1.0, 0.5);
    s.angular_velocity[0] = 3.0;
    EXPECT_NEAR(forces(sim, s).drag[2], 0.0, 1e-9);
    BodyProxy b = box(kDepth);
    b.angular_velocity[0] = 1.0;  // about x: the centroid 0.25 m below moves along -z at 0.25 m/s
    const BodyForces f = forces(sim, b);
    // v_rel = omega x (c - p) = (0, -(c_z - p_z), c_y - p_y): mostly -z, with a small y part from
    // the centroid's horizontal sampling offset; A = A_proj(v_rel) x the submerged half.
    const double vy = -(f.centroid[2] - kZ), vz = f.centroid[1] - kDepth, speed = std::hypot(vy, vz);
    const double n[3] = {0.0, vy / speed, vz / speed};
    EXPECT_NEAR(vz, -0.25, 0.0025);
    EXPECT_NEAR(f.frontal_area, opal::water::sim::projected_area(b, n) * f.volume / 1.0, 1e-12);
    EXPECT_NEAR(f.frontal_area, 0.5, 0.02);
    EXPECT_GT(f.drag[2], 0.0);
    EXPECT_NEAR(f.drag[1], -0.5 * kRho * f.frontal_area * speed * vy, 1e-9);
    EXPECT_NEAR(f.drag[2], -0.5 * kRho * f.frontal_area * speed * vz, 1e-9);
}

// --- A 1 m^3 cube of density 500 kg/m^3 floats with draft 0.5 m: bisection on its height for
// buoyancy = weight.
TEST(WaterCouplingEquilibrium, DensityHalfCubeDraft) {
    const Simulation<double> sim = still_water();
    const double weight = 500.0 * 1.0 * kG;
    double lo = kDepth - 0.5, hi = kDepth + 0.5;  // fully submerged .. dry
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (forces(sim, box(mid)).force[1] > weight ? lo : hi) = mid;
    }
    const double centre = 0.5 * (lo + hi), draft = kDepth - (centre - 0.5);
    const BodyForces f = forces(sim, box(centre));
    std::printf("density-500 cube: draft %.6f m, buoyancy %.3f N\n", draft, f.buoyancy[1]);
    EXPECT_NEAR(draft, 0.5, 0.005);
    EXPECT_NEAR(f.buoyancy[1], 4905.0, 49.05);
}

// --- Two-way: lowering the box into the water adds the displaced volume around it; lifting it
// out takes it back. The water's own volume, sum h dx^2 - V_sub, is kept.
TEST(WaterCouplingTwoWay, DisplacementConservesWaterVolume) {
    Simulation<double> sim = still_water();
    const double water = sim.total_volume();
    const BodyProxy b = box(kDepth);
    const double v = forces(sim, b).volume;
    ASSERT_EQ(displace(sim, b, 0.0, v), SimulationStatus::kOk);
    std::printf("displaced %.6f m^3: water volume %.12f -> %.12f m^3\n", v, water, sim.total_volume() - v);
    EXPECT_NEAR(sim.total_volume() - v, water, 1e-9 * water);
    EXPECT_GT(sim.surface()[20 * 40 + 20], kDepth);  // the water under the body rose
    EXPECT_NEAR(sim.surface()[0], kDepth, 1e-12);     // not far from it
    ASSERT_EQ(displace(sim, b, v, 0.0), SimulationStatus::kOk);
    EXPECT_NEAR(sim.total_volume(), water, 1e-9 * water);
    EXPECT_EQ(displace(sim, b, v, v), SimulationStatus::kOk);
    EXPECT_NEAR(sim.total_volume(), water, 1e-9 * water);
    // A step after the edit carries the rise away and keeps the volume (walls are periodic here).
    ASSERT_EQ(displace(sim, b, 0.0, v), SimulationStatus::kOk);
    ASSERT_EQ(sim.step(0.05), SimulationStatus::kOk);
    EXPECT_NEAR(sim.total_volume() - v, water, 1e-9 * water);
}

TEST(WaterCouplingTwoWay, RefusesWhatTheEditsRefuse) {
    Simulation<double> sim = still_water();
    BodyProxy b = box(kDepth);
    EXPECT_EQ(displace(sim, b, 0.0, std::nan("")), SimulationStatus::kInvalidEdit);
    EXPECT_EQ(displace(sim, b, 1e6, 0.0), SimulationStatus::kRemovalTooLarge);
    b.position[0] = -10.0;  // the disc covers no cell centre
    EXPECT_EQ(displace(sim, b, 0.0, 0.1), SimulationStatus::kInvalidEdit);
}

}  // namespace
