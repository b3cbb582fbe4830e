// The WaterSurface world-units layer (water/sim/simulation.h) against known answers in metres
// and seconds: the linear wave speed sqrt(g h), the sub-step rule and its refusals, a lake at
// rest over a bump, the volume edits and their conservation, and Stoker's wet-bed dam break
// (h0 = 1 m, h1 = 0.5 m, g = 9.81 m/s^2: plateau 0.726920 m, shock speed 2.957918 m/s).
#include "water/sim/simulation.h"

#include "water_test_helpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace {

using opal::water::test::max_speed;
using opal::water::test::parabola_peak;
using opal::water::sim::Edge;
using opal::water::sim::Edges;
using opal::water::sim::kDirections;
using opal::water::sim::Simulation;
using opal::water::sim::SimulationSettings;
using opal::water::sim::SimulationStatus;

constexpr double kG = 9.81;

SimulationSettings settings(uint32_t nx, uint32_t ny, double dx, double depth, Edges edges = {}, double nu = 0.0) {
    SimulationSettings s;
    s.nx = nx;
    s.ny = ny;
    s.cell_size = dx;
    s.gravity = kG;
    s.viscosity = nu;
    s.depth = depth;
    s.edges = edges;
    EXPECT_EQ(opal::water::sim::check_settings(s), SimulationStatus::kOk);
    return s;
}

Edges walls() { return Edges{Edge::kWall, Edge::kWall, Edge::kWall, Edge::kWall}; }

// Every population and world field of the state, for comparisons bit for bit.
std::vector<double> snapshot(const Simulation<double>& sim) {
    const size_t n = size_t(sim.nx()) * sim.ny();
    std::vector<double> all;
    for (uint32_t i = 0; i < kDirections; ++i)
        all.insert(all.end(), sim.lattice().population(i), sim.lattice().population(i) + n);
    for (const double* field : {sim.depth(), sim.velocity_x(), sim.velocity_y(), sim.surface(), sim.bed()})
        all.insert(all.end(), field, field + n);
    all.push_back(sim.substep());
    return all;
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The sub-step bound of simulation.h, from world-unit maxima A and B.
double documented_max_substep(double a, double b, double dx) {
    return std::min(dx * std::sqrt(0.5 / a), 0.5 * dx / b);
}

// --- A small pulse on h = 1 m travels at sqrt(g h) = 3.13209 m/s (1D strip, dx = 5 cm).
TEST(WaterSimulationWaves, LinearWaveSpeed) {
    const uint32_t nx = 400;
    const double dx = 0.05, centre = 10.0;
    Simulation<double> sim(settings(nx, 1, dx, 1.0, Edges{}, 1e-6));
    std::vector<double> h(nx);
    for (uint32_t x = 0; x < nx; ++x) h[x] = 1.0 + 0.001 * std::exp(-std::pow(((x + 0.5) * dx - centre) / 0.4, 2));
    ASSERT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    auto peak = [&]() {
        const double* d = sim.depth();
        const int first = int(centre / dx);
        const int k = int(std::max_element(d + first, d + nx - 1) - d);
        return (parabola_peak(d[k - 1], d[k], d[k + 1], k) + 0.5) * dx;
    };
    for (int frame = 0; frame < 60; ++frame) ASSERT_EQ(sim.step(1.0 / 60.0), SimulationStatus::kOk);
    const double at1 = peak();
    for (int frame = 0; frame < 60; ++frame) ASSERT_EQ(sim.step(1.0 / 60.0), SimulationStatus::kOk);
    const double at2 = peak();
    const double speed = at2 - at1, expected = std::sqrt(kG * 1.0);
    EXPECT_NEAR(expected, 3.13209, 5e-6);
    EXPECT_NEAR(speed / expected, 1.0, 0.01);
    EXPECT_EQ(sim.last_substeps(), 3u);  // ceil((1/60) / (0.5 * 0.05 / 3.13209))
    std::printf("world wave speed %.5f m/s (sqrt(g h) = %.5f), %u sub-steps a frame\n", speed, expected,
                sim.last_substeps());
}

// --- The sub-step count is ceil(dt / dt_max) with the documented bound, over depth and speed.
TEST(WaterSimulationSubsteps, CountFollowsBound) {
    const uint32_t n = 16;
    const double dx = 0.1, depth = 2.0, peak_u = 1.5;
    for (double dt : {1.0 / 60.0, 0.05, 0.1, 0.0031}) {
        for (bool moving : {false, true}) {
            Simulation<double> sim(settings(n, n, dx, depth));
            std::vector<double> h(n * n, depth), ux(n * n, 0.0);
            if (moving) ux[5 * n + 7] = peak_u;
            ASSERT_EQ(sim.set_state(h.data(), ux.data(), nullptr), SimulationStatus::kOk);
            const double u = moving ? peak_u : 0.0;
            const double a = 5.0 * kG * depth / 6.0 + 2.0 * u * u / 3.0, b = u + std::sqrt(kG * depth);
            const uint32_t expected = uint32_t(std::ceil(dt / documented_max_substep(a, b, dx)));
            EXPECT_EQ(sim.plan(dt).substeps, expected) << dt << " " << moving;
            EXPECT_NEAR(sim.plan(dt).max_substep, documented_max_substep(a, b, dx), 1e-15);
            ASSERT_EQ(sim.step(dt), SimulationStatus::kOk);
            EXPECT_EQ(sim.last_substeps(), expected);
            EXPECT_NEAR(sim.substep(), dt / expected, 1e-18);
        }
    }
    // Spot values: at rest on 2 m the signal bound 0.5 dx / sqrt(g h) = 0.0112881 s binds.
    Simulation<double> rest(settings(n, n, dx, depth));
    EXPECT_NEAR(rest.plan(0.05).max_substep, 0.0112881, 1e-7);
    EXPECT_EQ(rest.plan(0.05).substeps, 5u);
    EXPECT_EQ(rest.plan(0.0).substeps, 0u);
    EXPECT_EQ(rest.step(0.0), SimulationStatus::kOk);
}

TEST(WaterSimulationSubsteps, RefusalsLeaveStateUnchanged) {
    const uint32_t n = 16;
    SimulationSettings s = settings(n, n, 0.1, 2.0, walls());
    s.forbid_substepping = true;
    Simulation<double> sim(s);
    ASSERT_EQ(sim.add_volume(0.8, 0.8, 0.3, 0.01), SimulationStatus::kOk);  // a state that moves
    ASSERT_EQ(sim.step(0.005), SimulationStatus::kOk);                      // one sub-step: allowed
    const std::vector<double> before = snapshot(sim);
    ASSERT_GT(sim.plan(0.05).substeps, 1u);
    EXPECT_EQ(sim.step(0.05), SimulationStatus::kSubsteppingForbidden);
    EXPECT_TRUE(same(before, snapshot(sim)));
    for (double bad : {-0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        EXPECT_EQ(sim.step(bad), SimulationStatus::kInvalidTimeStep) << bad;
        EXPECT_TRUE(same(before, snapshot(sim)));
    }

    s.forbid_substepping = false;
    s.max_substeps = 3;
    Simulation<double> limited(s);
    const std::vector<double> start = snapshot(limited);
    EXPECT_EQ(limited.plan(0.05).substeps, 5u);
    EXPECT_EQ(limited.step(0.05), SimulationStatus::kTooManySubsteps);
    EXPECT_TRUE(same(start, snapshot(limited)));
    EXPECT_EQ(limited.step(0.03), SimulationStatus::kOk);  // 3 sub-steps
    EXPECT_EQ(limited.last_substeps(), 3u);
    s.max_substeps = 0;
    Simulation<double> unlimited(s);
    EXPECT_EQ(unlimited.step(1e12), SimulationStatus::kTooManySubsteps);  // beyond 2^31 sub-steps
}

// --- Viscosity: tau = 1/2 + 3 nu dt_s / dx^2, clamped to 0.51 (and reported) below that.
TEST(WaterSimulation, ViscosityMapping) {
    Simulation<double> water(settings(8, 8, 0.1, 1.0, Edges{}, 1e-6));
    ASSERT_EQ(water.step(1.0 / 60.0), SimulationStatus::kOk);
    EXPECT_TRUE(water.viscosity_clamped());
    EXPECT_EQ(water.tau(), 0.51);
    EXPECT_NEAR(water.effective_viscosity(), 0.02 / 6.0 * 0.01 / water.substep(), 1e-15);

    Simulation<double> thick(settings(8, 8, 0.1, 1.0, Edges{}, 0.05));
    ASSERT_EQ(thick.step(1.0 / 60.0), SimulationStatus::kOk);
    EXPECT_FALSE(thick.viscosity_clamped());
    EXPECT_NEAR(thick.tau(), 0.5 + 3.0 * 0.05 * thick.substep() / 0.01, 1e-15);
    EXPECT_NEAR(thick.effective_viscosity() / 0.05, 1.0, 1e-12);
}

// --- A lake at rest (eta = 1 m) over a 0.3 m bump stays at rest, also when the frame time
// changes (the populations are re-initialised for the new sub-step).
template <typename Real>
double lake_at_rest(Edges e, bool vary) {
    const uint32_t n = 32;
    const double dx = 0.1;
    Simulation<Real> sim(settings(n, n, dx, 1.0, e, 1e-3));
    std::vector<Real> bed(n * n), h(n * n);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const double a = ((x + 0.5) * dx - 1.6) / 0.4, b = ((y + 0.5) * dx - 1.2) / 0.5;
            bed[y * n + x] = Real(0.3 * std::exp(-(a * a + b * b)));
            h[y * n + x] = Real(1) - bed[y * n + x];
        }
    EXPECT_EQ(sim.set_bed(bed.data()), SimulationStatus::kOk);
    EXPECT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    for (int s = 0; s < 100; ++s) EXPECT_EQ(sim.step(vary && s % 3 == 1 ? 1.0 / 30.0 : 1.0 / 60.0), SimulationStatus::kOk);
    double eta = 0.0;
    for (uint32_t c = 0; c < n * n; ++c) eta = std::max(eta, std::abs(double(sim.surface()[c]) - 1.0));
    EXPECT_LT(eta, sizeof(Real) == 8 ? 1e-12 : 1e-5);
    return max_speed(sim);
}

TEST(WaterSimulation, LakeAtRestDouble) {
    const double periodic = lake_at_rest<double>(Edges{}, false);
    const double walled = lake_at_rest<double>(Edges{Edge::kWall, Edge::kWall, Edge::kFreeSlip, Edge::kFreeSlip}, false);
    const double varied = lake_at_rest<double>(Edges{}, true);
    EXPECT_LT(periodic, 1e-9);
    EXPECT_LT(walled, 1e-9);
    EXPECT_LT(varied, 1e-9);
    std::printf("world lake at rest: max|u| = %.3e / %.3e / %.3e m/s\n", periodic, walled, varied);
}

TEST(WaterSimulation, LakeAtRestFloat) {
    const double u = lake_at_rest<float>(Edges{}, false);
    EXPECT_LT(u, 1e-4);
    std::printf("world lake at rest (float): max|u| = %.3e m/s\n", u);
}

// --- Volume edits: adding 0.5 m^3 raises the volume by 0.5 m^3, walls keep it for 500 steps,
// removal is proportional and refused beyond what is there, an impulse keeps the volume.
TEST(WaterSimulationVolume, AddRemoveConserve) {
    const uint32_t n = 64;
    const double dx = 0.1;
    Simulation<double> sim(settings(n, n, dx, 1.0, walls(), 1e-3));
    const double v0 = sim.total_volume();
    EXPECT_NEAR(v0, 40.96, 1e-12);
    ASSERT_EQ(sim.add_volume(3.2, 3.2, 0.5, 0.5), SimulationStatus::kOk);
    const double v1 = sim.total_volume();
    EXPECT_NEAR((v1 - v0) / 0.5, 1.0, 1e-12);
    EXPECT_GT(sim.depth()[32 * n + 32], 1.0);
    EXPECT_NEAR(sim.depth()[0], 1.0, 1e-15);  // outside the disc
    for (int s = 0; s < 500; ++s) ASSERT_EQ(sim.step(1.0 / 60.0), SimulationStatus::kOk) << s;
    EXPECT_GT(max_speed(sim), 1e-3);  // it moved
    EXPECT_NEAR(sim.total_volume() / v1, 1.0, 1e-12);
    std::printf("volume: +%.15f m^3, drift over 500 steps %.3e\n", v1 - v0, sim.total_volume() / v1 - 1.0);

    // Removal: a disc of radius 0.3 m holds about pi 0.09 m^2 x 1 m; taking all of it is refused.
    const std::vector<double> before = snapshot(sim);
    EXPECT_EQ(sim.remove_volume(1.0, 1.0, 0.3, 5.0), SimulationStatus::kRemovalTooLarge);
    EXPECT_TRUE(same(before, snapshot(sim)));
    double there = 0.0;
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x)
            if (std::hypot((x + 0.5) * dx - 1.0, (y + 0.5) * dx - 1.0) <= 0.3) there += sim.depth()[y * n + x] * dx * dx;
    EXPECT_EQ(sim.remove_volume(1.0, 1.0, 0.3, there), SimulationStatus::kRemovalTooLarge);
    EXPECT_TRUE(same(before, snapshot(sim)));
    const double v2 = sim.total_volume();
    ASSERT_EQ(sim.remove_volume(1.0, 1.0, 0.3, 0.9 * there), SimulationStatus::kOk);
    EXPECT_NEAR((v2 - sim.total_volume()) / (0.9 * there), 1.0, 1e-12);
    EXPECT_GT(*std::min_element(sim.depth(), sim.depth() + n * n), 0.0);

    // Impulse: the velocity in the disc rises by the given amount; the volume does not change.
    const double v3 = sim.total_volume(), u_before = sim.velocity_x()[10 * n + 50];
    ASSERT_EQ(sim.add_velocity(5.05, 1.05, 0.2, 0.25, -0.1), SimulationStatus::kOk);
    EXPECT_NEAR(sim.velocity_x()[10 * n + 50] - u_before, 0.25, 1e-12);
    EXPECT_NEAR(sim.total_volume() / v3, 1.0, 1e-14);

    // Edits that are not well formed are refused.
    EXPECT_EQ(sim.add_volume(1.0, 1.0, 0.0, 0.1), SimulationStatus::kInvalidEdit);
    EXPECT_EQ(sim.add_volume(-5.0, -5.0, 0.1, 0.1), SimulationStatus::kInvalidEdit);  // no cell in the disc
    EXPECT_EQ(sim.add_volume(1.0, 1.0, 0.3, -0.1), SimulationStatus::kInvalidEdit);
    EXPECT_EQ(sim.add_velocity(1.0, 1.0, 0.3, std::numeric_limits<double>::quiet_NaN(), 0.0), SimulationStatus::kInvalidEdit);
}

// --- Stoker's wet-bed dam break in world units: h0 = 1 m, h1 = 0.5 m, g = 9.81, t = 2 s on a
// 30 m strip with walls: plateau h_m = 0.726920 m, shock at S t, S = 2.957918 m/s.
TEST(WaterSimulationWaves, StokerDamBreak) {
    const uint32_t nx = 1200;
    const double dx = 0.025, dam = 15.0, t = 2.0;
    Simulation<double> sim(settings(nx, 1, dx, 1.0, Edges{Edge::kWall, Edge::kWall, Edge::kPeriodic, Edge::kPeriodic}, 0.005));
    std::vector<double> h(nx);
    for (uint32_t x = 0; x < nx; ++x) h[x] = (x + 0.5) * dx < dam ? 1.0 : 0.5;
    ASSERT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    for (int frame = 0; frame < 120; ++frame) ASSERT_EQ(sim.step(1.0 / 60.0), SimulationStatus::kOk);
    const double h_m = 0.726920, shock_speed = 2.957918;
    const double plateau = sim.depth()[uint32_t((dam + 2.0) / dx)];  // between tail (-3.5 m) and shock (+5.9 m)
    EXPECT_NEAR(plateau / h_m, 1.0, 0.02);
    // The shock: the first crossing of (h_m + h1) / 2 from the right, interpolated.
    const double level = (h_m + 0.5) / 2.0;
    int k = int(nx) - 1;
    while (k > 0 && sim.depth()[k] < level) --k;
    ASSERT_GT(k, 0);
    const double frac = (sim.depth()[k] - level) / (sim.depth()[k] - sim.depth()[k + 1]);
    const double shock = (k + 0.5 + frac) * dx - dam;
    EXPECT_NEAR(shock / (shock_speed * t), 1.0, 0.05);
    std::printf("world Stoker: plateau %.6f m (h_m %.6f), shock at %.4f m (S t = %.4f m)\n", plateau, h_m, shock,
                shock_speed * t);
}

TEST(WaterSimulation, SettingsRefusals) {
    using opal::water::sim::check_settings;
    SimulationSettings s;
    s.nx = s.ny = 4;
    EXPECT_EQ(check_settings(s), SimulationStatus::kOk);
    s.cell_size = 0.0;
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidCellSize);
    s.cell_size = 0.1;
    s.viscosity = -1e-6;
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidViscosity);
    s.viscosity = 0.0;
    s.gravity = std::numeric_limits<double>::infinity();
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidGravity);
    s.gravity = 9.81;
    s.depth = 0.0;
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidDepth);
    s.depth = 1.0;
    s.nx = 0;
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidSize);
    s.nx = 4;
    s.edges = Edges{Edge::kPeriodic, Edge::kWall, Edge::kWall, Edge::kWall};
    EXPECT_EQ(check_settings(s), SimulationStatus::kInvalidEdges);
}

}  // namespace
