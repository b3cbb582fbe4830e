// The WaterSurface surface queries (water/sim/queries.h) against known answers in metres: a
// tilted planar surface eta = a + b x + c z (exact bilinear height, exact normal), a lake at
// rest (zero velocity, normal straight up), the domain flags, the periodic wrap, and rays
// against planar surfaces and a one-cell ridge (analytic hit points within the bisection
// tolerance) and misses.
#include "water/sim/queries.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace {

using opal::water::sim::Edge;
using opal::water::sim::Edges;
using opal::water::sim::intersect_surface;
using opal::water::sim::kWetDepth;
using opal::water::sim::RayHit;
using opal::water::sim::RayResult;
using opal::water::sim::RaySettings;
using opal::water::sim::sample_surface;
using opal::water::sim::Simulation;
using opal::water::sim::SimulationSettings;
using opal::water::sim::SimulationStatus;
using opal::water::sim::SurfaceRay;
using opal::water::sim::SurfaceSample;

constexpr double kPi = 3.14159265358979323846;

SimulationSettings settings(uint32_t nx, uint32_t ny, double dx, Edges edges) {
    SimulationSettings s;
    s.nx = nx;
    s.ny = ny;
    s.cell_size = dx;
    s.depth = 1.0;
    s.edges = edges;
    EXPECT_EQ(opal::water::sim::check_settings(s), SimulationStatus::kOk);
    return s;
}

Edges walls() { return Edges{Edge::kWall, Edge::kWall, Edge::kWall, Edge::kWall}; }

template <typename Real>
SurfaceSample sample_at(const Simulation<Real>& sim, double x, double z) {
    SurfaceSample s;
    sample_surface(sim, &x, &z, 1, &s);
    return s;
}

template <typename Real>
RayHit cast(const Simulation<Real>& sim, SurfaceRay ray, RaySettings rs = {}) {
    RayHit hit;
    intersect_surface(sim, &ray, 1, rs, &hit);
    return hit;
}

SurfaceRay ray(double ox, double oy, double oz, double dx, double dy, double dz) {
    SurfaceRay r;
    r.origin[0] = ox, r.origin[1] = oy, r.origin[2] = oz;
    r.direction[0] = dx, r.direction[1] = dy, r.direction[2] = dz;
    return r;
}

// eta = a + b x + c z over a flat bed (the depth is eta), with a linear velocity field, on a
// 16 x 12 walled grid of dx = 0.25 m.
struct TiltedPlane {
    static constexpr uint32_t kNx = 16, kNy = 12;
    static constexpr double kDx = 0.25, kA = 1.0, kB = 0.02, kC = -0.03;
    static double eta(double x, double z) { return kA + kB * x + kC * z; }
    static double u(double x, double) { return 0.1 + 0.01 * x; }
    static double v(double, double z) { return -0.05 + 0.02 * z; }

    Simulation<double> sim{settings(kNx, kNy, kDx, walls())};
    TiltedPlane() {
        std::vector<double> h(kNx * kNy), ux(h.size()), uy(h.size());
        for (uint32_t j = 0; j < kNy; ++j)
            for (uint32_t i = 0; i < kNx; ++i) {
                const double x = (i + 0.5) * kDx, z = (j + 0.5) * kDx;
                h[j * kNx + i] = eta(x, z);
                ux[j * kNx + i] = u(x, z);
                uy[j * kNx + i] = v(x, z);
            }
        EXPECT_EQ(sim.set_state(h.data(), ux.data(), uy.data()), SimulationStatus::kOk);
    }
};

// --- Height, depth and velocity of a planar field are exactly bilinear between the centres.
TEST(WaterQueriesPoints, TiltedPlaneHeightIsExactBilinear) {
    TiltedPlane plane;
    const double w = TiltedPlane::kNx * TiltedPlane::kDx, d = TiltedPlane::kNy * TiltedPlane::kDx;
    std::vector<double> xs, zs;
    for (int a = 0; a <= 37; ++a)
        for (int b = 0; b <= 29; ++b) {
            xs.push_back(0.5 * TiltedPlane::kDx + (w - TiltedPlane::kDx) * a / 37.0);
            zs.push_back(0.5 * TiltedPlane::kDx + (d - TiltedPlane::kDx) * b / 29.0);
        }
    std::vector<SurfaceSample> out(xs.size());
    sample_surface(plane.sim, xs.data(), zs.data(), xs.size(), out.data());
    double worst_eta = 0.0, worst_u = 0.0;
    for (size_t k = 0; k < xs.size(); ++k) {
        const double eta = TiltedPlane::eta(xs[k], zs[k]);
        worst_eta = std::max({worst_eta, std::abs(out[k].height - eta), std::abs(out[k].depth - eta)});
        worst_u = std::max({worst_u, std::abs(out[k].velocity_x - TiltedPlane::u(xs[k], zs[k])),
                            std::abs(out[k].velocity_z - TiltedPlane::v(xs[k], zs[k]))});
        EXPECT_FALSE(out[k].outside);
        EXPECT_TRUE(out[k].wet);
    }
    std::printf("tilted plane: max |eta - (a + b x + c z)| = %.3e m, max |u - u_exact| = %.3e m/s\n", worst_eta,
                worst_u);
    EXPECT_LT(worst_eta, 1e-12);
    EXPECT_LT(worst_u, 1e-12);
    // Between the domain edge and the first centre a walled axis clamps to the edge cell.
    EXPECT_NEAR(sample_at(plane.sim, 0.05, 1.3).height, TiltedPlane::eta(0.125, 1.3), 1e-12);
    EXPECT_NEAR(sample_at(plane.sim, 2.0, 2.99).height, TiltedPlane::eta(2.0, 2.875), 1e-12);
}

// --- The normal of eta = a + b x + c z is (-b, 1, -c) / |(-b, 1, -c)|.
TEST(WaterQueriesPoints, TiltedPlaneNormal) {
    TiltedPlane plane;
    const double n = std::sqrt(TiltedPlane::kB * TiltedPlane::kB + 1.0 + TiltedPlane::kC * TiltedPlane::kC);
    const double expected[3] = {-TiltedPlane::kB / n, 1.0 / n, -TiltedPlane::kC / n};
    double worst = 0.0;
    for (double x = 0.4; x < 3.7; x += 0.173)
        for (double z = 0.4; z < 2.7; z += 0.131) {
            const SurfaceSample s = sample_at(plane.sim, x, z);
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(s.normal[k] - expected[k]));
            EXPECT_NEAR(std::hypot(s.normal[0], s.normal[1], s.normal[2]), 1.0, 1e-14);
        }
    std::printf("tilted plane: max |normal - (-b, 1, -c)/|..|| = %.3e\n", worst);
    EXPECT_LT(worst, 1e-12);
}

// --- A lake at rest over a bump, stepped: no velocity, a level surface, the normal straight up.
TEST(WaterQueriesPoints, LakeAtRestIsStillAndLevel) {
    const uint32_t n = 24;
    const double dx = 0.1;
    Simulation<double> sim(settings(n, n, dx, walls()));
    std::vector<double> bed(n * n), h(n * n);
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const double x = (i + 0.5) * dx - 1.2, z = (j + 0.5) * dx - 1.2;
            bed[j * n + i] = 0.4 * std::exp(-(x * x + z * z) / 0.2);
            h[j * n + i] = 1.0 - bed[j * n + i];
        }
    ASSERT_EQ(sim.set_bed(bed.data()), SimulationStatus::kOk);
    ASSERT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    for (int k = 0; k < 30; ++k) ASSERT_EQ(sim.step(1.0 / 60.0), SimulationStatus::kOk);
    double worst_u = 0.0, worst_n = 0.0, worst_eta = 0.0;
    for (double x = 0.0; x <= 2.4; x += 0.07)
        for (double z = 0.0; z <= 2.4; z += 0.09) {
            const SurfaceSample s = sample_at(sim, x, z);
            worst_u = std::max({worst_u, std::abs(s.velocity_x), std::abs(s.velocity_z)});
            worst_n = std::max({worst_n, std::abs(s.normal[0]), std::abs(s.normal[1] - 1.0), std::abs(s.normal[2])});
            worst_eta = std::max(worst_eta, std::abs(s.height - 1.0));
        }
    std::printf("lake at rest: max |u| = %.3e m/s, max |n - (0,1,0)| = %.3e, max |eta - 1| = %.3e m\n", worst_u,
                worst_n, worst_eta);
    EXPECT_LT(worst_u, 1e-12);
    EXPECT_LT(worst_n, 1e-12);
    EXPECT_LT(worst_eta, 1e-12);
}

// --- Wet is depth above kWetDepth: a shelf with 5e-5 m of water over it is dry.
TEST(WaterQueriesPoints, WetFlagFollowsThreshold) {
    const uint32_t n = 8;
    const double dx = 0.5;
    Simulation<double> sim(settings(n, n, dx, walls()));
    std::vector<double> bed(n * n, 0.0), h(n * n, 1.0);
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < 3; ++i) {
            bed[j * n + i] = 1.0 - 5e-5;
            h[j * n + i] = 5e-5;
        }
    ASSERT_EQ(sim.set_bed(bed.data()), SimulationStatus::kOk);
    ASSERT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    const SurfaceSample dry = sample_at(sim, 0.6, 2.0), wet = sample_at(sim, 3.0, 2.0);
    EXPECT_NEAR(dry.depth, 5e-5, 1e-15);
    EXPECT_LT(dry.depth, kWetDepth);
    EXPECT_FALSE(dry.wet);
    EXPECT_TRUE(wet.wet);
    EXPECT_NEAR(dry.height, 1.0, 1e-12);
}

// --- Points outside a non-periodic axis are flagged; a periodic axis has no outside.
TEST(WaterQueriesPoints, OutsideFlags) {
    Simulation<double> sim(settings(10, 8, 0.5, walls()));  // 5 m x 4 m
    const double xs[] = {-0.01, 5.01, 1.0, 1.0, 0.0, 5.0, 2.5, 0.0};
    const double zs[] = {1.0, 1.0, -0.01, 4.01, 0.0, 4.0, 2.0, 4.0};
    const bool outside[] = {true, true, true, true, false, false, false, false};
    SurfaceSample out[8];
    sample_surface(sim, xs, zs, 8, out);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(out[k].outside, outside[k]) << "point " << k;
    EXPECT_NEAR(out[0].height, 1.0, 1e-12);  // clamped, still sampled

    Simulation<double> strip(settings(10, 8, 0.5, Edges{Edge::kPeriodic, Edge::kPeriodic, Edge::kWall, Edge::kWall}));
    EXPECT_FALSE(sample_at(strip, -7.3, 1.0).outside);
    EXPECT_FALSE(sample_at(strip, 123.0, 1.0).outside);
    EXPECT_TRUE(sample_at(strip, 1.0, 4.5).outside);
    const SurfaceSample bad = sample_at(strip, std::numeric_limits<double>::quiet_NaN(), 1.0);
    EXPECT_TRUE(bad.outside);
    EXPECT_FALSE(bad.wet);
    EXPECT_TRUE(std::isnan(bad.height));
}

// --- A periodic grid gives the same sample at x and x + k * width, and interpolates across
// the seam between the last and the first cell.
TEST(WaterQueriesPoints, PeriodicWrap) {
    const uint32_t nx = 12, ny = 10;
    const double dx = 0.2, w = nx * dx, d = ny * dx;
    Simulation<double> sim(settings(nx, ny, dx, Edges{}));
    std::vector<double> h(nx * ny), u(h.size());
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            const double x = (i + 0.5) * dx, z = (j + 0.5) * dx;
            h[j * nx + i] = 1.0 + 0.1 * std::sin(2 * kPi * x / w) + 0.05 * std::cos(2 * kPi * z / d) + 0.01 * ((i * 7 + j * 3) % 5);
            u[j * nx + i] = 0.2 * std::cos(2 * kPi * x / w);
        }
    ASSERT_EQ(sim.set_state(h.data(), u.data(), nullptr), SimulationStatus::kOk);
    double worst = 0.0;
    for (double x : {0.03, 0.77, 1.31, 2.38})
        for (double z : {0.05, 0.9, 1.97}) {
            const SurfaceSample a = sample_at(sim, x, z), b = sample_at(sim, x + w, z), c = sample_at(sim, x - 3 * w, z + d);
            for (const SurfaceSample* s : {&b, &c}) {
                EXPECT_FALSE(s->outside);
                worst = std::max({worst, std::abs(s->height - a.height), std::abs(s->velocity_x - a.velocity_x),
                                  std::abs(s->normal[0] - a.normal[0]), std::abs(s->normal[2] - a.normal[2])});
            }
        }
    std::printf("periodic wrap: max difference between x and x + k width = %.3e\n", worst);
    EXPECT_LT(worst, 1e-12);
    // x = 0.05 m is a quarter cell before the first centre: 1/4 of cell nx - 1 and 3/4 of cell 0.
    const uint32_t j = 4;
    const double z = (j + 0.5) * dx;
    const double seam = 0.25 * sim.surface()[j * nx + nx - 1] + 0.75 * sim.surface()[j * nx];
    EXPECT_NEAR(sample_at(sim, 0.05, z).height, seam, 1e-12);
    EXPECT_GT(std::abs(seam - sim.surface()[j * nx]), 1e-3);  // a clamp would give cell 0
}

// --- The float simulation samples to float rounding.
TEST(WaterQueriesPoints, FloatSimulation) {
    SimulationSettings s = settings(8, 8, 0.25, walls());
    Simulation<float> sim(s);
    const SurfaceSample p = sample_at(sim, 1.1, 0.7);
    EXPECT_NEAR(p.height, 1.0, 1e-6);
    EXPECT_NEAR(p.normal[1], 1.0, 1e-6);
    const RayHit hit = cast(sim, ray(1.1, 3.0, 0.7, 0.0, -1.0, 0.0));
    ASSERT_EQ(hit.result, RayResult::kHit);
    EXPECT_NEAR(hit.t, 2.0, 1e-5);
}

// --- Straight down over the tilted plane: t = y0 - eta(x0, z0).
TEST(WaterQueriesRays, StraightDownHitsAtHeightDifference) {
    TiltedPlane plane;
    RaySettings rs;
    rs.tolerance = 1e-9;
    double worst = 0.0;
    for (double x : {0.6, 1.37, 3.1})
        for (double z : {0.4, 1.55, 2.6}) {
            const double y0 = 3.0;
            const RayHit hit = cast(plane.sim, ray(x, y0, z, 0.0, -2.5, 0.0), rs);
            ASSERT_EQ(hit.result, RayResult::kHit);
            const double expected = y0 - TiltedPlane::eta(x, z);
            worst = std::max(worst, std::abs(hit.t - expected));
            EXPECT_EQ(hit.point[0], x);
            EXPECT_EQ(hit.point[2], z);
            EXPECT_NEAR(hit.point[1], TiltedPlane::eta(x, z), 0.5 * rs.tolerance + 1e-12);
        }
    std::printf("straight down: max |t - (y0 - eta)| = %.3e m (tolerance %.0e m)\n", worst, rs.tolerance);
    EXPECT_LE(worst, 0.5 * rs.tolerance + 1e-12);
}

// --- An oblique ray against the flat surface at 1 m meets it at the analytic point.
TEST(WaterQueriesRays, ObliqueRayHitsFlatSurface) {
    Simulation<double> sim(settings(40, 40, 0.1, walls()));  // 4 m x 4 m, eta = 1 m
    RaySettings rs;  // tolerance 1e-6 m
    const double o[3] = {0.3, 2.0, 0.4}, d[3] = {0.6, -0.5, 0.35};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double t = (o[1] - 1.0) / (-d[1] / len);
    const RayHit hit = cast(sim, ray(o[0], o[1], o[2], d[0], d[1], d[2]), rs);
    ASSERT_EQ(hit.result, RayResult::kHit);
    double worst = std::abs(hit.t - t);
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(hit.point[k] - (o[k] + t * d[k] / len)));
    std::printf("oblique ray: t = %.9f m (analytic %.9f), max error %.3e m (tolerance %.0e m)\n", hit.t, t, worst,
                rs.tolerance);
    EXPECT_LE(worst, 0.5 * rs.tolerance);

    // From under the surface going up: the ray leaves the water at y = 1.
    const RayHit up = cast(sim, ray(2.0, 0.25, 2.0, 0.1, 1.0, -0.2), rs);
    ASSERT_EQ(up.result, RayResult::kHit);
    EXPECT_NEAR(up.point[1], 1.0, rs.tolerance);
}

// --- A ridge one cell wide (a bilinear tent 0.08 m wide above y = 1.3 m) is found by a
// horizontal ray marched in half-cell steps; it enters at x_22 + 0.6 dx = 2.31 m.
TEST(WaterQueriesRays, ThinRidgeIsFound) {
    const uint32_t nx = 40, ny = 10, ridge = 23;
    const double dx = 0.1;
    Simulation<double> sim(settings(nx, ny, dx, walls()));
    std::vector<double> h(nx * ny, 1.0);
    for (uint32_t j = 0; j < ny; ++j) h[j * nx + ridge] = 1.5;
    ASSERT_EQ(sim.set_state(h.data(), nullptr, nullptr), SimulationStatus::kOk);
    RaySettings rs;
    const RayHit hit = cast(sim, ray(0.05, 1.3, 0.5, 1.0, 0.0, 0.0), rs);
    ASSERT_EQ(hit.result, RayResult::kHit);
    std::printf("thin ridge: hit at x = %.9f m (analytic 2.31)\n", hit.point[0]);
    EXPECT_NEAR(hit.point[0], (ridge - 0.5) * dx + 0.6 * dx, rs.tolerance);
    EXPECT_NEAR(hit.t, 2.26, rs.tolerance);
}

// --- Misses: parallel above the surface, outside the domain, beyond max_distance, invalid.
TEST(WaterQueriesRays, Misses) {
    Simulation<double> sim(settings(40, 40, 0.1, walls()));
    EXPECT_EQ(cast(sim, ray(0.5, 2.0, 0.5, 1.0, 0.0, 0.5)).result, RayResult::kNoCrossing);
    EXPECT_EQ(cast(sim, ray(-1.0, 2.0, 1.0, -1.0, -1.0, 0.0)).result, RayResult::kOutside);
    EXPECT_EQ(cast(sim, ray(5.0, 2.0, 1.0, 0.0, -1.0, 0.0)).result, RayResult::kOutside);
    // Enters the domain from outside and hits.
    EXPECT_EQ(cast(sim, ray(-1.0, 2.0, 1.0, 1.0, -0.5, 0.0)).result, RayResult::kHit);
    // Would hit at t = 1 m, but max_distance is 0.9 m.
    RaySettings near;
    near.max_distance = 0.9;
    EXPECT_EQ(cast(sim, ray(2.0, 2.0, 2.0, 0.0, -1.0, 0.0), near).result, RayResult::kNoCrossing);
    const RayHit zero = cast(sim, ray(2.0, 2.0, 2.0, 0.0, 0.0, 0.0));
    EXPECT_EQ(zero.result, RayResult::kInvalid);
    EXPECT_TRUE(std::isnan(zero.t));
    RaySettings bad;
    bad.tolerance = 0.0;
    EXPECT_EQ(cast(sim, ray(2.0, 2.0, 2.0, 0.0, -1.0, 0.0), bad).result, RayResult::kInvalid);

    // Parallel over a periodic domain: marches to max_distance and misses.
    Simulation<double> torus(settings(20, 20, 0.1, Edges{}));
    RaySettings far;
    far.max_distance = 50.0;
    const RayHit parallel = cast(torus, ray(0.5, 1.01, 0.5, 1.0, 0.0, 0.3), far);
    EXPECT_EQ(parallel.result, RayResult::kNoCrossing);
    EXPECT_TRUE(std::isnan(parallel.point[1]));
}

}  // namespace
