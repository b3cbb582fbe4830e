// The WaterSurface solver core (water/sim/lattice.h) against known answers of the D2Q9
// shallow-water lattice-Boltzmann model (Salmon 1999, Zhou 2004; the solver of Ojeda & Susin
// 2013): equilibrium moments and values, the positivity bound, mass conservation, lake at
// rest over a bump, shear-wave viscosity, linear wave speed, isotropy, the Stoker wet-bed dam
// break, the edge rules, bit-identical results across thread counts and the refusal of a
// non-positive depth. Everything is in lattice units (dx = dt = 1).
#include "water/sim/lattice.h"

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
using opal::water::sim::equilibrium;
using opal::water::sim::kDirections;
using opal::water::sim::kEx;
using opal::water::sim::kEy;
using opal::water::sim::Lattice;
using opal::water::sim::LatticeSettings;
using opal::water::sim::LatticeStatus;

constexpr double kPi = 3.14159265358979323846;

LatticeSettings settings(uint32_t nx, uint32_t ny, double g, double tau, Edges edges = {}, uint32_t threads = 1) {
    LatticeSettings s;
    s.nx = nx;
    s.ny = ny;
    s.gravity = g;
    s.tau = tau;
    s.edges = edges;
    s.threads = threads;
    EXPECT_EQ(opal::water::sim::check_settings(s), LatticeStatus::kOk);
    return s;
}

Edges edges(Edge x, Edge y) { return Edges{x, x, y, y}; }

template <typename Real>
double total_mass(const Lattice<Real>& lattice) {
    double m = 0.0;
    for (size_t c = 0, n = size_t(lattice.nx()) * lattice.ny(); c < n; ++c) m += double(lattice.depth()[c]);
    return m;
}

// --- Property 1: the equilibrium's moments are h, h u and g h^2/2 delta + h u u.
template <typename Real>
void check_moments(double tolerance_scale) {
    const double cases[][4] = {{1.3, 0.11, -0.07, 0.37}, {1.0, 0.0, 0.0, 0.1}, {0.4, -0.2, 0.15, 0.9}};
    for (const auto& k : cases) {
        const double h = k[0], ux = k[1], uy = k[2], g = k[3];
        Real f[kDirections];
        equilibrium<Real>(Real(h), Real(ux), Real(uy), Real(g), f);
        double m0 = 0, mx = 0, my = 0, pxx = 0, pxy = 0, pyy = 0;
        for (uint32_t i = 0; i < kDirections; ++i) {
            m0 += double(f[i]);
            mx += kEx[i] * double(f[i]);
            my += kEy[i] * double(f[i]);
            pxx += kEx[i] * kEx[i] * double(f[i]);
            pxy += kEx[i] * kEy[i] * double(f[i]);
            pyy += kEy[i] * kEy[i] * double(f[i]);
        }
        const double stress = g * h * h / 2 + h * (ux * ux + uy * uy);
        EXPECT_NEAR(m0, h, tolerance_scale * h);
        EXPECT_NEAR(mx, h * ux, tolerance_scale * h);
        EXPECT_NEAR(my, h * uy, tolerance_scale * h);
        EXPECT_NEAR(pxx, g * h * h / 2 + h * ux * ux, tolerance_scale * stress);
        EXPECT_NEAR(pxy, h * ux * uy, tolerance_scale * stress);
        EXPECT_NEAR(pyy, g * h * h / 2 + h * uy * uy, tolerance_scale * stress);
    }
}

TEST(WaterSim, EquilibriumMomentsDouble) { check_moments<double>(1e-12); }
TEST(WaterSim, EquilibriumMomentsFloat) { check_moments<float>(1e-6); }

// --- Property 2: at rest, h = 1, g = 0.1: f0 = 11/12, axis 1/60, diagonals 1/240.
TEST(WaterSim, RestEquilibrium) {
    double f[kDirections];
    equilibrium<double>(1.0, 0.0, 0.0, 0.1, f);
    EXPECT_NEAR(f[0], 0.9166667, 5e-8);
    EXPECT_NEAR(f[0], 11.0 / 12.0, 1e-15);
    double sum = f[0];
    for (uint32_t i = 1; i < kDirections; ++i) {
        EXPECT_NEAR(f[i], i < 5 ? 0.0166667 : 0.0041667, 5e-8) << i;
        EXPECT_NEAR(f[i], i < 5 ? 1.0 / 60.0 : 1.0 / 240.0, 1e-15) << i;
        sum += f[i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
}

// --- Property 3: f0^eq >= 0 needs 5 g h / 6 + 2 u.u / 3 <= 1; at rest that is g h <= 6/5.
TEST(WaterSim, PositivityBound) {
    double f[kDirections];
    equilibrium<double>(1.0, 0.0, 0.0, 1.2, f);
    EXPECT_NEAR(f[0], 0.0, 1e-15);
    equilibrium<double>(1.0, 0.0, 0.0, 1.2 * (1 - 1e-6), f);
    EXPECT_GT(f[0], 0.0);
    equilibrium<double>(1.0, 0.0, 0.0, 1.2 * (1 + 1e-6), f);
    EXPECT_LT(f[0], 0.0);

    Lattice<double> rest(settings(4, 4, 1.2, 0.6));
    EXPECT_NEAR(rest.measure().positivity, 1.0, 1e-15);
    EXPECT_NEAR(rest.measure().signal_speed, std::sqrt(1.2), 1e-15);

    Lattice<double> moving(settings(4, 4, 0.1, 0.6));
    std::vector<double> h(16, 1.0), ux(16, 0.0), uy(16, 0.0);
    ux[5] = 0.1;
    uy[5] = 0.2;
    ASSERT_EQ(moving.set_equilibrium(h.data(), ux.data(), uy.data()), LatticeStatus::kOk);
    EXPECT_NEAR(moving.measure().positivity, 5 * 0.1 / 6 + 2 * 0.05 / 3, 1e-15);  // 0.116667
    EXPECT_NEAR(moving.measure().signal_speed, std::sqrt(0.05) + std::sqrt(0.1), 1e-15);  // 0.539835
}

// A 32^2 state that moves: a Gaussian hump of water over a bump with a swirl, so every edge
// sees inflow and outflow.
template <typename Real>
void disturbed_state(Lattice<Real>& lattice) {
    const uint32_t nx = lattice.nx(), ny = lattice.ny();
    std::vector<Real> h(size_t(nx) * ny), ux(h.size()), uy(h.size()), bed(h.size());
    for (uint32_t y = 0; y < ny; ++y)
        for (uint32_t x = 0; x < nx; ++x) {
            const double dx = (x - 0.4 * nx) / 5.0, dy = (y - 0.6 * ny) / 4.0;
            const size_t c = size_t(y) * nx + x;
            bed[c] = Real(0.2 * std::exp(-((x - 0.7 * nx) * (x - 0.7 * nx) + (y - 0.3 * ny) * (y - 0.3 * ny)) / 30.0));
            h[c] = Real(1.0 - double(bed[c]) + 0.2 * std::exp(-(dx * dx + dy * dy)));
            ux[c] = Real(0.05 * std::sin(2 * kPi * y / ny) + 0.02);
            uy[c] = Real(0.05 * std::cos(2 * kPi * x / nx) - 0.03);
        }
    lattice.set_bed(bed.data());
    ASSERT_EQ(lattice.set_equilibrium(h.data(), ux.data(), uy.data()), LatticeStatus::kOk);
}

// --- Property 4: mass is conserved by periodic edges, bounce-back walls and free-slip walls.
template <typename Real>
void check_mass(Edges e, double tolerance) {
    Lattice<Real> lattice(settings(32, 32, 0.1, 0.6, e));
    disturbed_state(lattice);
    const double m0 = total_mass(lattice);
    for (int s = 0; s < 1000; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk) << s;
    EXPECT_LT(std::abs(total_mass(lattice) - m0) / m0, tolerance);
    EXPECT_GT(max_speed(lattice), 1e-4);  // it did move
}

TEST(WaterSim, MassPeriodicDouble) { check_mass<double>(edges(Edge::kPeriodic, Edge::kPeriodic), 1e-12); }
TEST(WaterSim, MassWallsDouble) { check_mass<double>(edges(Edge::kWall, Edge::kWall), 1e-12); }
TEST(WaterSim, MassFreeSlipDouble) { check_mass<double>(edges(Edge::kFreeSlip, Edge::kFreeSlip), 1e-12); }
TEST(WaterSim, MassMixedEdgesDouble) {
    check_mass<double>(edges(Edge::kPeriodic, Edge::kWall), 1e-12);
    check_mass<double>(Edges{Edge::kWall, Edge::kFreeSlip, Edge::kFreeSlip, Edge::kWall}, 1e-12);
    check_mass<double>(edges(Edge::kFreeSlip, Edge::kPeriodic), 1e-12);
}
TEST(WaterSim, MassPeriodicFloat) { check_mass<float>(edges(Edge::kPeriodic, Edge::kPeriodic), 1e-5); }
TEST(WaterSim, MassWallsFloat) { check_mass<float>(edges(Edge::kWall, Edge::kWall), 1e-5); }

// --- Property 6: a lake at rest (free surface 1) over z_b = 0.3 exp(-((x-16)/4)^2 -
// ((y-12)/5)^2) + 0.05 sin(2 pi x / 32) stays at rest; 32^2, tau = 0.6, 300 steps.
template <typename Real>
void check_lake_at_rest(Edges e, double max_u, double max_eta) {
    const uint32_t n = 32;
    Lattice<Real> lattice(settings(n, n, 0.1, 0.6, e));
    std::vector<Real> bed(n * n), h(n * n);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const double a = (x - 16.0) / 4.0, b = (y - 12.0) / 5.0;
            bed[y * n + x] = Real(0.3 * std::exp(-(a * a + b * b)) + 0.05 * std::sin(2 * kPi * x / n));
            h[y * n + x] = Real(1) - bed[y * n + x];
        }
    lattice.set_bed(bed.data());
    ASSERT_EQ(lattice.set_equilibrium(h.data(), nullptr, nullptr), LatticeStatus::kOk);
    for (int s = 0; s < 300; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
    const double u = max_speed(lattice);
    double eta = 0.0;
    for (uint32_t c = 0; c < n * n; ++c) eta = std::max(eta, std::abs(double(lattice.depth()[c]) + double(bed[c]) - 1.0));
    EXPECT_LT(u, max_u);
    EXPECT_LT(eta, max_eta);
    std::printf("lake at rest (%zu-byte reals): max|u| = %.3e, max|h + z_b - 1| = %.3e\n", sizeof(Real), u, eta);
}

TEST(WaterSim, LakeAtRestDouble) { check_lake_at_rest<double>(Edges{}, 1e-12, 1e-12); }
// Measured 2.4e-7 and 1.3e-6 in float: the rounding of h + z_b, not a drift.
TEST(WaterSim, LakeAtRestFloat) { check_lake_at_rest<float>(Edges{}, 2e-6, 5e-6); }

// Walls and free-slip edges keep the lake at rest too: every population a cell receives at rest
// equals its own equilibrium's, whichever rule brought it.
TEST(WaterSimBoundaries, LakeAtRestWithWalls) {
    check_lake_at_rest<double>(edges(Edge::kWall, Edge::kFreeSlip), 1e-12, 1e-12);
    check_lake_at_rest<double>(Edges{Edge::kFreeSlip, Edge::kWall, Edge::kWall, Edge::kFreeSlip}, 1e-12, 1e-12);
}

// A uniform flow along free-slip walls is unchanged; along no-slip walls it is slowed.
TEST(WaterSimBoundaries, FreeSlipKeepsTangentialFlow) {
    const uint32_t nx = 8, ny = 16;
    std::vector<double> h(nx * ny, 1.0), ux(nx * ny, 0.05);
    Lattice<double> slip(settings(nx, ny, 0.1, 0.6, edges(Edge::kPeriodic, Edge::kFreeSlip)));
    Lattice<double> wall(settings(nx, ny, 0.1, 0.6, edges(Edge::kPeriodic, Edge::kWall)));
    ASSERT_EQ(slip.set_equilibrium(h.data(), ux.data(), nullptr), LatticeStatus::kOk);
    ASSERT_EQ(wall.set_equilibrium(h.data(), ux.data(), nullptr), LatticeStatus::kOk);
    for (int s = 0; s < 200; ++s) {
        ASSERT_EQ(slip.step(), LatticeStatus::kOk);
        ASSERT_EQ(wall.step(), LatticeStatus::kOk);
    }
    for (uint32_t c = 0; c < nx * ny; ++c) {
        EXPECT_NEAR(slip.velocity_x()[c], 0.05, 1e-13);
        EXPECT_NEAR(slip.velocity_y()[c], 0.0, 1e-13);
        EXPECT_NEAR(slip.depth()[c], 1.0, 1e-13);
    }
    EXPECT_LT(wall.velocity_x()[0], 0.04);  // the row next to the wall
    EXPECT_LT(wall.velocity_x()[(ny / 2) * nx], 0.05);
}

// A flow into a bounce-back wall piles up against it and leaves a gap behind the other wall,
// and the wall-normal motion then decays (no flow through a wall).
TEST(WaterSimBoundaries, WallStopsNormalFlow) {
    const uint32_t nx = 16, ny = 4;
    std::vector<double> h(nx * ny, 1.0), ux(nx * ny, 0.05);
    Lattice<double> wall(settings(nx, ny, 0.1, 0.6, edges(Edge::kWall, Edge::kPeriodic)));
    ASSERT_EQ(wall.set_equilibrium(h.data(), ux.data(), nullptr), LatticeStatus::kOk);
    for (int s = 0; s < 20; ++s) ASSERT_EQ(wall.step(), LatticeStatus::kOk);
    EXPECT_GT(wall.depth()[nx - 1], 1.01);
    EXPECT_LT(wall.depth()[0], 0.99);
    for (int s = 20; s < 3000; ++s) ASSERT_EQ(wall.step(), LatticeStatus::kOk);
    EXPECT_LT(max_speed(wall), 5e-3);
}

// --- Property 9: a shear wave u_y = U sin(k x), k = 2 pi / 64, tau = 0.6 decays as
// exp(-nu k^2 t), nu = (2 tau - 1) / 6 = 1/30: 0.725223 after 1000 steps.
TEST(WaterSimWaves, ShearViscosity) {
    const uint32_t nx = 64;
    const double tau = 0.6, U = 0.01, k = 2 * kPi / nx;
    Lattice<double> lattice(settings(nx, 1, 0.1, tau));
    std::vector<double> h(nx, 1.0), uy(nx);
    for (uint32_t x = 0; x < nx; ++x) uy[x] = U * std::sin(k * x);
    ASSERT_EQ(lattice.set_equilibrium(h.data(), nullptr, uy.data()), LatticeStatus::kOk);
    for (int s = 0; s < 1000; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
    double amplitude = 0.0;
    for (uint32_t x = 0; x < nx; ++x) amplitude += lattice.velocity_y()[x] * std::sin(k * x);
    amplitude *= 2.0 / nx;
    const double nu = (2 * tau - 1) / 6, expected = std::exp(-nu * k * k * 1000);
    EXPECT_NEAR(expected, 0.725223, 1e-6);
    EXPECT_NEAR(amplitude / U / expected, 1.0, 0.005);
    std::printf("shear wave: ratio %.6f, expected %.6f\n", amplitude / U, expected);
}

// --- Property 7: a small pulse travels at sqrt(g h) = 0.316228 (1D strip, h = 1, g = 0.1).
TEST(WaterSimWaves, LinearWaveSpeed) {
    const uint32_t nx = 1000;
    const int T = 400;
    Lattice<double> lattice(settings(nx, 1, 0.1, 0.55));
    std::vector<double> h(nx);
    for (uint32_t x = 0; x < nx; ++x) h[x] = 1.0 + 0.001 * std::exp(-std::pow((x - 500.0) / 8.0, 2));
    ASSERT_EQ(lattice.set_equilibrium(h.data(), nullptr, nullptr), LatticeStatus::kOk);
    for (int s = 0; s < T; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
    const double* d = lattice.depth();
    const int peak = int(std::max_element(d + 500, d + nx - 1) - d);
    const double speed = (parabola_peak(d[peak - 1], d[peak], d[peak + 1], peak) - 500.0) / T;
    EXPECT_NEAR(speed / std::sqrt(0.1), 1.0, 0.01);
    std::printf("wave speed %.5f, sqrt(g h) = %.5f\n", speed, std::sqrt(0.1));
}

// --- Property 8: a ring from a Gaussian has the same radius along an axis and a diagonal.
TEST(WaterSimWaves, Isotropy) {
    const uint32_t n = 96;
    const int c = 48;
    Lattice<double> lattice(settings(n, n, 0.1, 0.55, {}, 2));
    std::vector<double> h(n * n);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x)
            {
            const double dx = double(x) - c, dy = double(y) - c;
            h[y * n + x] = 1.0 + 0.002 * std::exp(-(dx * dx + dy * dy) / (2 * 2.5 * 2.5));
        }
    ASSERT_EQ(lattice.set_equilibrium(h.data(), nullptr, nullptr), LatticeStatus::kOk);
    for (int s = 0; s < 100; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
    auto at = [&](int x, int y) { return lattice.depth()[size_t(y) * n + x]; };
    int kx = 5, kd = 4;
    for (int k = 5; k < 45; ++k)
        if (at(c + k, c) > at(c + kx, c)) kx = k;
    for (int k = 4; k < 33; ++k)
        if (at(c + k, c + k) > at(c + kd, c + kd)) kd = k;
    const double axis = parabola_peak(at(c + kx - 1, c), at(c + kx, c), at(c + kx + 1, c), kx);
    const double diagonal =
        parabola_peak(at(c + kd - 1, c + kd - 1), at(c + kd, c + kd), at(c + kd + 1, c + kd + 1), kd) * std::sqrt(2.0);
    EXPECT_NEAR(diagonal / axis, 1.0, 0.01);
    EXPECT_NEAR(axis, 32.961, 0.05);  // the ring's crest, ahead of sqrt(g h) t by the pulse's width
    std::printf("ring radius: axis %.3f, diagonal %.3f\n", axis, diagonal);
}

// --- Property 12: Stoker's wet-bed dam break, h0 = 1, h1 = 0.5: the plateau between the
// rarefaction and the shock has depth h_m = 0.726920 (g = 0.1 lattice units, 400 steps).
TEST(WaterSimWaves, StokerDamBreak) {
    const uint32_t nx = 1200;
    const int T = 400;
    Lattice<double> lattice(settings(nx, 1, 0.1, 0.6));
    std::vector<double> h(nx);
    for (uint32_t x = 0; x < nx; ++x) h[x] = x < 600 ? 1.0 : 0.5;
    ASSERT_EQ(lattice.set_equilibrium(h.data(), nullptr, nullptr), LatticeStatus::kOk);
    for (int s = 0; s < T; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
    const double h_m = 0.726920;
    EXPECT_NEAR(lattice.depth()[660], h_m, 1e-2);
    // The analytic profile (speeds of the g = 9.81 solution scaled by sqrt(0.1 / 9.81)).
    const double g = 0.1, c0 = std::sqrt(g), scale = std::sqrt(0.1 / 9.81);
    const double tail = -1.747046 * scale, shock = 2.957918 * scale;
    double error = 0.0;
    for (int x = 350; x < 900; ++x) {
        const double xi = (x - 599.5) / T;
        const double exact = xi < -c0 ? 1.0 : xi < tail ? (2 * c0 - xi) * (2 * c0 - xi) / (9 * g) : xi < shock ? h_m : 0.5;
        error += std::abs(lattice.depth()[x] - exact);
    }
    error /= 550;
    EXPECT_LT(error, 3e-3);
    std::printf("Stoker: plateau %.6f (h_m %.6f), mean |err| %.3e\n", lattice.depth()[660], h_m, error);
}

// --- Bit-identical results for any thread count.
template <typename Real>
void check_threads(Edges e) {
    std::vector<std::vector<Real>> results;
    for (uint32_t threads : {1u, 2u, 3u}) {
        Lattice<Real> lattice(settings(40, 50, 0.1, 0.57, e, threads));
        disturbed_state(lattice);
        for (int s = 0; s < 60; ++s) ASSERT_EQ(lattice.step(), LatticeStatus::kOk);
        const size_t n = size_t(lattice.nx()) * lattice.ny();
        std::vector<Real> all;
        for (uint32_t i = 0; i < kDirections; ++i) all.insert(all.end(), lattice.population(i), lattice.population(i) + n);
        all.insert(all.end(), lattice.depth(), lattice.depth() + n);
        all.insert(all.end(), lattice.velocity_x(), lattice.velocity_x() + n);
        all.insert(all.end(), lattice.velocity_y(), lattice.velocity_y() + n);
        results.push_back(std::move(all));
    }
    for (size_t r = 1; r < results.size(); ++r) {
        ASSERT_EQ(results[r].size(), results[0].size());
        EXPECT_EQ(std::memcmp(results[r].data(), results[0].data(), results[0].size() * sizeof(Real)), 0) << r + 1;
    }
}

TEST(WaterSimThreads, BitIdenticalDouble) {
    check_threads<double>(Edges{});
    check_threads<double>(Edges{Edge::kWall, Edge::kFreeSlip, Edge::kFreeSlip, Edge::kWall});
}
TEST(WaterSimThreads, BitIdenticalFloat) { check_threads<float>(edges(Edge::kWall, Edge::kPeriodic)); }

// --- Refusals: invalid settings, and a depth that is not positive and finite.
TEST(WaterSimRefusal, Settings) {
    using opal::water::sim::check_settings;
    LatticeSettings s;
    s.nx = 0;
    EXPECT_EQ(check_settings(s), LatticeStatus::kInvalidSize);
    s.nx = 4;
    s.ny = 4;
    s.tau = 0.5;
    EXPECT_EQ(check_settings(s), LatticeStatus::kInvalidRelaxation);
    s.tau = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(check_settings(s), LatticeStatus::kInvalidRelaxation);
    s.tau = 0.6;
    s.gravity = 0.0;
    EXPECT_EQ(check_settings(s), LatticeStatus::kInvalidGravity);
    s.gravity = 0.1;
    s.edges = Edges{Edge::kPeriodic, Edge::kWall, Edge::kWall, Edge::kWall};
    EXPECT_EQ(check_settings(s), LatticeStatus::kInvalidEdges);
    s.edges = Edges{Edge::kWall, Edge::kFreeSlip, Edge::kPeriodic, Edge::kPeriodic};
    EXPECT_EQ(check_settings(s), LatticeStatus::kOk);
}

TEST(WaterSimRefusal, EquilibriumDepth) {
    Lattice<double> lattice(settings(4, 4, 0.1, 0.6));
    for (double bad : {0.0, -0.5, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        std::vector<double> h(16, 1.0);
        h[7] = bad;
        EXPECT_EQ(lattice.set_equilibrium(h.data(), nullptr, nullptr), LatticeStatus::kNonPositiveDepth) << bad;
        EXPECT_EQ(lattice.depth()[7], lattice.depth()[6]);  // unchanged: still the initial rest state
    }
}

// A cell whose populations stream out more water than it holds: the step that would leave a
// negative depth is refused and the state stays as it was.
TEST(WaterSimRefusal, NegativeDepthStep) {
    const uint32_t n = 8;
    Lattice<double> lattice(settings(n, n, 0.1, 10.0, edges(Edge::kWall, Edge::kWall), 2));
    const size_t cell = 3 * n + 4;
    lattice.population(0)[cell] = -3.9;
    for (uint32_t i = 1; i < kDirections; ++i) lattice.population(i)[cell] = 0.5;
    ASSERT_TRUE(lattice.update_fields());  // depth 0.1 > 0 now
    std::vector<double> before;
    for (uint32_t i = 0; i < kDirections; ++i) before.insert(before.end(), lattice.population(i), lattice.population(i) + n * n);
    before.insert(before.end(), lattice.depth(), lattice.depth() + n * n);
    EXPECT_EQ(lattice.step(), LatticeStatus::kNonPositiveDepth);
    std::vector<double> after;
    for (uint32_t i = 0; i < kDirections; ++i) after.insert(after.end(), lattice.population(i), lattice.population(i) + n * n);
    after.insert(after.end(), lattice.depth(), lattice.depth() + n * n);
    EXPECT_EQ(std::memcmp(before.data(), after.data(), before.size() * sizeof(double)), 0);
    EXPECT_EQ(lattice.step(), LatticeStatus::kNonPositiveDepth);  // refused again, not continued

    // A depth driven to zero by populations written directly is caught before any step.
    lattice.population(0)[cell] = -4.0;
    EXPECT_FALSE(lattice.update_fields());
}

}  // namespace
