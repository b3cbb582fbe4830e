// The ParticleFX optics core against known answers of spherical billboards (Umenhoffer,
// Szirmay-Kalos & Szijarto, "Spherical Billboards and their Application to Rendering
// Explosions", Graphics Interface 2006): each test names the property it checks. Reference
// quantities (finite-difference slopes, ray marchers, quadratures, planar-billboard models) are
// the tests' own, independent of the code under test.
#include "particles/optics/blackbody.h"
#include "particles/optics/depth.h"
#include "particles/optics/opacity.h"
#include "particles/optics/phase.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

namespace optics = opal::particles::optics;
using optics::DensityProfile;
using optics::RayModel;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A sphere at depth `depth` on the view axis.
optics::Sphere on_axis(double depth, double radius, double density) { return {{0, 0, -depth}, radius, density}; }

// A ray parallel to view z at lateral offset (x, y): in paper mode its d is exactly hypot(x, y).
optics::Ray parallel_ray(double x, double y, double scene_depth = kInf) {
    return {{x, y, 0}, {0, 0, -1}, scene_depth};
}

double alpha(const optics::Sphere& s, const optics::Ray& ray, double near_plane = 0.0,
             DensityProfile profile = DensityProfile::RimFade, RayModel model = RayModel::Paper) {
    return optics::opacity(model, profile, s, ray, near_plane);
}

// Paper-mode alpha of the standard sphere (depth 10, r = tau = 1) at ray distance d.
double radial(double d, DensityProfile profile = DensityProfile::RimFade) {
    return alpha(on_axis(10, 1, 1), parallel_ray(d, 0), 0.0, profile);
}

TEST(ParticleOptics, CentreRayNoGeometry) {
    const struct {
        double density, radius, expected;
    } cases[] = {{1, 1, 0.864665}, {0.4, 1, 0.550671}, {0.4, 2.5, 0.864665}, {0.4, 0.5, 0.329680}};
    for (const auto& c : cases) {
        const optics::Sphere s = on_axis(10, c.radius, c.density);
        for (RayModel model : {RayModel::Paper, RayModel::Perspective})
            EXPECT_NEAR(alpha(s, parallel_ray(0, 0), 0.5, DensityProfile::RimFade, model), c.expected, 1e-6);
        EXPECT_NEAR(c.expected, 1.0 - std::exp(-2.0 * c.density * c.radius), 1e-6);
    }
}

TEST(ParticleOptics, RadialProfile) {
    const double d[] = {0.25, 0.5, 0.75, 0.9, 0.99};
    const double rim_fade[] = {0.765985, 0.579380, 0.281593, 0.083486, 0.002817};
    const double constant[] = {0.855791, 0.823079, 0.733632, 0.581793, 0.245828};
    for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(radial(d[i]), rim_fade[i], 1e-6) << "d = " << d[i];
        EXPECT_NEAR(radial(d[i], DensityProfile::Constant), constant[i], 1e-6) << "d = " << d[i];
    }
}

TEST(ParticleOptics, OutsideSilhouetteIsExactlyZero) {
    for (double d : {1.0, 1.0000001, 1.5, 100.0})
        for (DensityProfile profile : {DensityProfile::RimFade, DensityProfile::Constant, DensityProfile::Linear}) {
            const optics::Segment segment =
                optics::clip_segment(RayModel::Paper, on_axis(10, 1, 1), parallel_ray(d, 0), 0.0);
            EXPECT_FALSE(segment.hit);
            EXPECT_EQ(radial(d, profile), 0.0) << "d = " << d;
        }
}

TEST(ParticleOptics, SoftRim) {
    const double h = 1e-5;
    auto slope = [&](double d, DensityProfile profile) { return (radial(d + h, profile) - radial(d - h, profile)) / (2 * h); };
    EXPECT_NEAR(slope(0.99, DensityProfile::RimFade), -0.421, 1e-3);
    EXPECT_NEAR(slope(0.999, DensityProfile::RimFade), -0.134, 1e-3);
    EXPECT_LT(std::fabs(slope(0.99, DensityProfile::RimFade)), 0.5);
    // The same check catches a visible outline: constant density is steep at the rim.
    EXPECT_NEAR(slope(0.99, DensityProfile::Constant), -10.6, 0.05);
    EXPECT_GT(std::fabs(slope(0.99, DensityProfile::Constant)), 0.5);
}

TEST(ParticleOptics, OpaquePlaneThroughCentre) {
    EXPECT_NEAR(alpha(on_axis(10, 1, 1), parallel_ray(0, 0, 10.0)), 0.632121, 1e-6);
    EXPECT_NEAR(alpha(on_axis(10, 1, 0.4), parallel_ray(0, 0, 10.0)), 0.329680, 1e-6);
    EXPECT_NEAR(alpha(on_axis(10, 1, 1), parallel_ray(0.5, 0, 10.0)), 0.351448, 1e-6);
}

TEST(ParticleOptics, NearPlaneThroughCentre) {
    EXPECT_NEAR(alpha(on_axis(10, 1, 1), parallel_ray(0, 0), 10.0), 0.632121, 1e-6);
    EXPECT_NEAR(alpha(on_axis(10, 1, 0.4), parallel_ray(0, 0), 10.0), 0.329680, 1e-6);
    EXPECT_NEAR(alpha(on_axis(10, 1, 1), parallel_ray(0.5, 0), 10.0), 0.351448, 1e-6);
}

// The largest change of alpha between neighbouring near-plane positions f = k df.
double largest_step(const std::vector<double>& values) {
    double step = 0.0;
    for (size_t i = 1; i < values.size(); ++i) step = std::max(step, std::fabs(values[i] - values[i - 1]));
    return step;
}

TEST(ParticleOptics, FlyThroughContinuity) {
    const optics::Sphere s = on_axis(5, 1, 0.4);
    for (double f : {0.0, 2.0, 4.0}) EXPECT_NEAR(alpha(s, parallel_ray(0, 0), f), 0.550671, 1e-6);
    EXPECT_NEAR(alpha(s, parallel_ray(0, 0), 4.5), 0.451188, 1e-6);
    EXPECT_NEAR(alpha(s, parallel_ray(0, 0), 5.0), 0.329680, 1e-6);
    EXPECT_NEAR(alpha(s, parallel_ray(0, 0), 5.5), 0.181269, 1e-6);
    for (double f : {6.0, 6.5, 10.0}) EXPECT_EQ(alpha(s, parallel_ray(0, 0), f), 0.0);

    const double df = 0.001;
    std::vector<double> spherical, planar;
    for (int k = 0; k <= 7000; ++k) {
        spherical.push_back(alpha(s, parallel_ray(0, 0), k * df));
        // A planar billboard at z_p: full opacity until the near plane passes it, then nothing.
        planar.push_back(k * df < 5.0 ? 0.550671 : 0.0);
    }
    const double lipschitz = 0.4 * df;  // tau (1 - d/r) |df|
    EXPECT_LE(largest_step(spherical), lipschitz + 1e-12);
    EXPECT_NEAR(largest_step(spherical), 0.000400, 1e-6);
    EXPECT_NEAR(largest_step(planar), 0.550671, 1e-6);
    EXPECT_GT(largest_step(planar), 100 * lipschitz);  // popping is detected
}

TEST(ParticleOptics, NoHardEdgeAtIntersectingPlane) {
    const optics::Sphere s = on_axis(10, 1, 1);
    auto largest_jump = [&](int intervals, bool planar) {
        std::vector<double> values;
        for (int i = 0; i <= intervals; ++i) {
            const double x = -1.0 + 2.0 * i / intervals, scene = 10.0 + 0.5 * x;
            // Planar billboard at z_p: the depth test keeps or drops its whole opacity.
            values.push_back(planar ? (10.0 < scene ? 1.0 - std::exp(-2.0) : 0.0)
                                    : alpha(s, parallel_ray(x, 0, scene)));
        }
        return largest_step(values);
    };
    EXPECT_NEAR(largest_jump(100, false), 0.0227, 5e-5);
    EXPECT_NEAR(largest_jump(1000, false), 0.00238, 5e-6);
    EXPECT_NEAR(largest_jump(10000, false), 0.00024, 5e-6);
    EXPECT_NEAR(largest_jump(100, false) / largest_jump(1000, false), 10.0, 0.5);  // linear in the spacing
    for (int intervals : {100, 1000, 10000}) EXPECT_NEAR(largest_jump(intervals, true), 0.8647, 1e-4);
}

TEST(ParticleOptics, FullyOccludedIsZeroNotNegative) {
    const optics::Sphere s = on_axis(5, 1, 0.4);
    // The paper's unclamped code: s = min(Zs, B) - max(f, F) = 3 - 4 = -1.
    EXPECT_NEAR(1.0 - std::exp(-0.4 * (3.0 - 4.0)), -0.4918, 1e-4);
    for (DensityProfile profile : {DensityProfile::RimFade, DensityProfile::Constant, DensityProfile::Linear})
        for (RayModel model : {RayModel::Paper, RayModel::Perspective}) {
            EXPECT_EQ(alpha(s, parallel_ray(0, 0, 3.0), 0.0, profile, model), 0.0);
            EXPECT_EQ(alpha(s, parallel_ray(0.5, 0, 3.0), 0.0, profile, model), 0.0);
        }
}

TEST(ParticleOptics, FullyBehindNearPlane) {
    const optics::Sphere s = on_axis(5, 1, 0.4);
    EXPECT_EQ(alpha(s, parallel_ray(0, 0), 6.0 + 1e-9), 0.0);
    EXPECT_EQ(alpha(s, parallel_ray(0.6, 0), 5.8 + 1e-9), 0.0);  // f > z_p + w at d = 0.6
    // The quad at z_p + r is clipped only once alpha is 0 everywhere: no pop.
    EXPECT_EQ(optics::billboard_bounds(RayModel::Paper, s, 6.0).coverage, optics::Coverage::Hidden);
    EXPECT_EQ(optics::billboard_bounds(RayModel::Paper, s, 5.999).coverage, optics::Coverage::Rectangle);
    EXPECT_NEAR(alpha(s, parallel_ray(0, 0), 5.999), 0.4 * 0.001, 1e-6);
}

TEST(ParticleOptics, ChordSplittingIsConsistent) {
    const optics::Sphere s = on_axis(5, 1, 0.4);
    const double split = 4.0 + 0.7;
    const double front = alpha(s, parallel_ray(0, 0, split)), back = alpha(s, parallel_ray(0, 0), split);
    EXPECT_NEAR(1.0 - (1.0 - front) * (1.0 - back), 0.550671, 1e-6);
    // Every profile and ray model splits consistently, off the centre too.
    for (DensityProfile profile : {DensityProfile::RimFade, DensityProfile::Constant, DensityProfile::Linear})
        for (RayModel model : {RayModel::Paper, RayModel::Perspective}) {
            const optics::Ray ray{{0, 0, 0}, {0.06, 0.02, -1}, kInf};
            optics::Ray front_ray = ray;
            front_ray.scene_depth = split;
            const double full = alpha(s, ray, 0.0, profile, model);
            const double a = alpha(s, front_ray, 0.0, profile, model), b = alpha(s, ray, split, profile, model);
            EXPECT_GT(a, 0.0);
            EXPECT_GT(b, 0.0);
            EXPECT_NEAR((1.0 - a) * (1.0 - b), 1.0 - full, 1e-12);
        }
}

TEST(ParticleOptics, MonotonicityAndRange) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 2000; ++trial) {
        const double depth = 3 + 5 * unit(rng), r = 0.2 + 1.5 * unit(rng), tau = 2 * unit(rng);
        const double x = 1.6 * r * (unit(rng) - 0.5), y = 1.6 * r * (unit(rng) - 0.5);
        const double scene = depth - 2 * r + 4 * r * unit(rng), f = std::max(0.0, depth - 2 * r + 4 * r * unit(rng));
        const optics::Sphere s{{0.3, -0.2, -depth}, r, tau};
        const DensityProfile profile = DensityProfile(trial % 3);
        const RayModel model = RayModel(trial / 3 % 2);
        // Slightly diverging rays, or parallel ones (tilt 0) whose paper-mode d is exact.
        auto at = [&](const optics::Sphere& sphere, double px, double py, double zs, double near_plane,
                      double tilt = 0.01) {
            const optics::Ray ray{{px, py, 0}, {tilt * px, tilt * py, -1}, zs};
            return alpha(sphere, ray, near_plane, profile, model);
        };
        const double base = at(s, x, y, scene, f);
        ASSERT_GE(base, 0.0);
        ASSERT_LE(base, 1.0);
        optics::Sphere denser = s;
        denser.density += 0.1;
        EXPECT_GE(at(denser, x, y, scene, f), base);
        EXPECT_GE(at(s, x, y, scene + 0.05, f), base);          // more of the chord in front of the scene
        EXPECT_LE(at(s, x, y, scene, f + 0.05), base);          // more clipped by the near plane
        // Farther from the centre (moved radially away from P.xy): never more opaque.
        const double dx = x - 0.3, dy = y + 0.2, length = std::hypot(dx, dy);
        if (length > 0) {
            const double grow = 1.0 + 0.05 / length;
            EXPECT_LE(at(s, 0.3 + dx * grow, -0.2 + dy * grow, scene, f, 0.0), at(s, x, y, scene, f, 0.0) + 1e-15);
        }
    }
}

// A midpoint ray-marcher on the fixed depth grid (k + 1/2) dz along the centre-parallel ray at
// distance d of the standard sphere (depth 10, r = 1), with either the per-ray constant
// density tau (1 - d/r) of eq. 3 or the physical linear density tau (1 - |x - P| / r).
double marched(double d, double scene, double dz, bool physical) {
    double optical = 0.0;
    for (double z = 0.5 * dz; z < 12.0; z += dz) {
        const double u = z - 10.0, radius = std::sqrt(d * d + u * u);
        if (radius >= 1.0 || z >= scene) continue;
        optical += (physical ? 1.0 - radius : 1.0 - d) * dz;
    }
    return 1.0 - std::exp(-optical);
}

TEST(ParticleOptics, RayMarcherAgreement) {
    const double exact = alpha(on_axis(10, 1, 1), parallel_ray(0.3, 0, 10.2));
    EXPECT_NEAR(exact, 0.554143, 1e-6);
    double previous = 1.0;
    for (double dz : {0.1, 0.01, 0.001}) {
        const double error = std::fabs(marched(0.3, 10.2, dz, false) - exact);
        EXPECT_LE(error, 1.0 * dz) << "dz = " << dz;  // tau dz
        EXPECT_LT(error, previous);
        previous = error;
    }
    // The physical linear density does not match eq. 3 (its centre value is tau r, not 2 tau r)...
    EXPECT_NEAR(marched(0.0, kInf, 1e-4, true), 1.0 - std::exp(-1.0), 1e-4);
    EXPECT_GT(std::fabs(marched(0.3, 10.2, 1e-4, true) - exact), 0.05);
    // ...but it is the LINEAR profile, whose unclipped accumulated density is the paper's A(d).
    const double accumulated[][2] = {{0.0, 1.0}, {0.25, 0.839281}, {0.5, 0.536786}, {0.75, 0.214045}};
    for (const auto& a : accumulated)
        EXPECT_NEAR(-std::log(1.0 - radial(a[0], DensityProfile::Linear)), a[1], 1e-6) << "d = " << a[0];
    const double linear = alpha(on_axis(10, 1, 1), parallel_ray(0.3, 0, 10.2), 0.0, DensityProfile::Linear);
    EXPECT_NEAR(marched(0.3, 10.2, 1e-4, true), linear, 2e-4);
}

// An off-axis particle at angle theta: the paper's disc is displaced from the projection of P.
TEST(ParticleOptics, PerspectiveAgainstPaperMode) {
    // On the axis the centre ray is the same in both models.
    const optics::Sphere axis = on_axis(10, 1, 0.7);
    const optics::Ray centre{{0, 0, 0}, {0, 0, -1}, kInf};
    EXPECT_EQ(alpha(axis, centre, 0.0, DensityProfile::RimFade, RayModel::Paper),
              alpha(axis, centre, 0.0, DensityProfile::RimFade, RayModel::Perspective));

    const double theta = 30.0 * kPi / 180.0, depth = 10.0, r = 1.0;
    const optics::Sphere s{{depth * std::tan(theta), 0, -depth}, r, 1.0};
    const double centre_alpha = 1.0 - std::exp(-2.0);
    const optics::Ray towards_p{{0, 0, 0}, s.center, kInf};
    EXPECT_NEAR(alpha(s, towards_p, 0.0, DensityProfile::RimFade, RayModel::Perspective), centre_alpha, 1e-12);
    // Paper mode sees that ray at d = r tan(theta) = 0.577 r from the centre...
    const optics::Segment paper = optics::clip_segment(RayModel::Paper, s, towards_p, 0.0);
    EXPECT_NEAR(paper.distance, 0.577350 * r, 1e-6);
    // ...and has its disc centre where the pixel ray meets the quad plane at P.xy.
    const optics::Ray to_quad_centre{{0, 0, 0}, {s.center.x, 0, -(depth + r)}, kInf};
    EXPECT_NEAR(alpha(s, to_quad_centre, 0.0, DensityProfile::RimFade, RayModel::Paper), centre_alpha, 1e-12);

    // The quad: paper half-size r covers 0.905 of the silhouette's angular size at D = 10 r;
    // perspective bounds are (D + r) tan(asin(r/D)) = 1.1055 r.
    const optics::Billboard paper_quad = optics::billboard_bounds(RayModel::Paper, axis, 0.0);
    const optics::Billboard true_quad = optics::billboard_bounds(RayModel::Perspective, axis, 0.0);
    ASSERT_EQ(true_quad.coverage, optics::Coverage::Rectangle);
    EXPECT_NEAR(paper_quad.x_max, 1.0, 1e-12);
    EXPECT_NEAR(true_quad.depth, 11.0, 1e-12);
    EXPECT_NEAR(true_quad.x_max, 1.1055, 1e-4);
    EXPECT_NEAR(-true_quad.y_min, 1.1055, 1e-4);
    EXPECT_NEAR(std::atan(paper_quad.x_max / paper_quad.depth) / std::asin(r / 10.0), 0.905, 5e-4);

    // Every pixel ray that meets the sphere passes through the perspective rectangle, on and
    // off the axis; the paper-sized square misses some at D = 2 r.
    for (const optics::Sphere& sphere : {axis, s, optics::Sphere{{1.5, -0.8, -2.0}, 1.0, 1.0}}) {
        const optics::Billboard quad = optics::billboard_bounds(RayModel::Perspective, sphere, 0.0);
        ASSERT_EQ(quad.coverage, optics::Coverage::Rectangle);
        int touched = 0, outside_paper = 0;
        for (int i = 0; i <= 400; ++i)
            for (int j = 0; j <= 400; ++j) {
                const double px = -3.0 + 6.0 * i / 400, py = -3.0 + 6.0 * j / 400;  // slope of the ray
                const optics::Ray ray{{0, 0, 0}, {px, py, -1}, kInf};
                if (alpha(sphere, ray, 0.0, DensityProfile::Constant, RayModel::Perspective) == 0.0) continue;
                ++touched;
                const double x = px * quad.depth, y = py * quad.depth;  // where the ray meets the quad plane
                EXPECT_TRUE(x >= quad.x_min && x <= quad.x_max && y >= quad.y_min && y <= quad.y_max);
                const double cx = sphere.center.x, cy = sphere.center.y, rr = sphere.radius;
                if (std::fabs(x - cx) > rr || std::fabs(y - cy) > rr) ++outside_paper;
            }
        EXPECT_GT(touched, 100);
        if (sphere.center.z == -2.0) {
            EXPECT_GT(outside_paper, 0);
        }
    }
    EXPECT_EQ(optics::billboard_bounds(RayModel::Perspective, optics::Sphere{{0, 0, -0.5}, 1.0, 1.0}, 0.0).coverage,
              optics::Coverage::FullView);
}

// Composite Simpson on [-1, 1] with n (even) intervals.
template <typename F>
double simpson(F f, int n) {
    const double h = 2.0 / n;
    double sum = f(-1.0) + f(1.0);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(-1.0 + i * h);
    return sum * h / 3.0;
}

TEST(ParticleOptics, PhaseNormalisationAndMeanCosine) {
    for (double g = -0.9; g <= 0.9001; g += 0.1)
        for (auto function : {optics::PhaseFunction::HenyeyGreenstein, optics::PhaseFunction::CornetteShanks}) {
            const double total = 2 * kPi * simpson([&](double mu) { return optics::phase(function, mu, g); }, 200000);
            EXPECT_NEAR(total, 1.0, 1e-6) << "g = " << g;
            const double mean = 2 * kPi * simpson([&](double mu) { return mu * optics::phase(function, mu, g); }, 200000);
            const double expected = function == optics::PhaseFunction::HenyeyGreenstein
                                        ? g
                                        : 3 * g * (4 + g * g) / (5 * (2 + g * g));
            EXPECT_NEAR(mean, expected, 1e-6) << "g = " << g;
        }
    EXPECT_NEAR(optics::cornette_shanks(1.0, 0.5), 2.0 / kPi, 1e-12);
    EXPECT_NEAR(optics::cornette_shanks(1.0, 0.5), 0.636620, 1e-6);
    EXPECT_NEAR(optics::cornette_shanks(-1.0, 0.0), 0.119366, 1e-6);
    EXPECT_NEAR(optics::cornette_shanks(0.0, 0.0), 0.059683, 1e-6);
    EXPECT_NEAR(optics::henyey_greenstein(1.0, 0.5), 0.477465, 1e-6);
    for (double mu : {-1.0, -0.3, 0.0, 0.8}) EXPECT_NEAR(optics::henyey_greenstein(mu, 0.0), 0.079577, 1e-6);
    EXPECT_NEAR(3 * 0.5 * (4 + 0.25) / (5 * (2 + 0.25)), 0.5667, 1e-4);
}

TEST(ParticleOptics, BlackbodyChromaticityAndLuminance) {
    auto xy = [](double temperature, double* x, double* y) {
        double xyz[3];
        optics::blackbody_xyz(temperature, xyz);
        *x = xyz[0] / (xyz[0] + xyz[1] + xyz[2]);
        *y = xyz[1] / (xyz[0] + xyz[1] + xyz[2]);
        return xyz[1];
    };
    double x, y;
    const double y2500 = xy(2500, &x, &y);
    EXPECT_NEAR(x, 0.476, 0.005);
    EXPECT_NEAR(y, 0.414, 0.005);
    EXPECT_NEAR(x, 0.4755, 1e-4);  // with the Wyman, Sloan & Shirley 2013 colour-matching fits
    EXPECT_NEAR(y, 0.4151, 1e-4);
    const double y3200 = xy(3200, &x, &y);
    EXPECT_NEAR(x, 0.423, 0.005);
    EXPECT_NEAR(y, 0.399, 0.005);
    EXPECT_NEAR(x, 0.4225, 1e-4);
    EXPECT_NEAR(y, 0.3998, 1e-4);
    EXPECT_NEAR(y3200 / y2500, 9.11, 0.01);
    // Absolute scale: 60 cd/cm^2 at platinum's freezing point (the 1948 candela).
    double xyz[3];
    optics::blackbody_xyz(2042, xyz);
    EXPECT_NEAR(xyz[1] / 1e4, 60.0, 0.6);

    const double reference_rgb[][4] = {{2500, 1, 0.380, 0.068}, {3000, 1, 0.484, 0.155}, {3200, 1, 0.522, 0.195}};
    for (const auto& row : reference_rgb) {
        double rgb[3];
        optics::blackbody_rgb(row[0], optics::BlackbodyScale::MaxChannel, 0.0, rgb);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], row[1 + c], 1.5e-3) << row[0] << " K channel " << c;
    }
    // The derived Rec. 709 matrix: white (D65, Y = 1) is RGB (1, 1, 1).
    const double white[3] = {0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290};
    double rgb[3];
    optics::xyz_to_linear_srgb(white, rgb);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], 1.0, 1e-12);
    EXPECT_NEAR(optics::linear_srgb_luminance(rgb), 1.0, 1e-12);
}

TEST(ParticleOptics, DepthLinearisation) {
    optics::DepthConvention d3d;
    d3d.near_plane = 0.1;
    d3d.far_plane = 100;
    d3d.zero_to_one = true;
    EXPECT_NEAR(optics::encode_depth(d3d, 7.0), 0.986701, 1e-6);
    EXPECT_NEAR(optics::linearize_depth(d3d, optics::encode_depth(d3d, 7.0)), 7.0, 1e-9);
    // The printed 6 digits carry dz/dd = z^2 (f - n) / (f n) = 489 view units per unit of d.
    EXPECT_NEAR(optics::linearize_depth(d3d, 0.986701), 7.0, 1e-4);

    optics::DepthConvention gl = d3d;
    gl.zero_to_one = false;
    gl.ndc_values = true;
    EXPECT_NEAR(optics::encode_depth(gl, 7.0), 0.973402, 1e-6);
    EXPECT_NEAR(optics::linearize_depth(gl, 0.973402), 7.0, 1e-4);
    gl.ndc_values = false;  // the same depth as stored in a GL depth buffer
    EXPECT_NEAR(optics::encode_depth(gl, 7.0), 0.986701, 1e-6);

    optics::DepthConvention reversed = d3d;
    reversed.reversed_z = true;
    reversed.infinite_far = true;
    EXPECT_NEAR(optics::encode_depth(reversed, 7.0), 0.0142857, 1e-7);
    EXPECT_NEAR(optics::linearize_depth(reversed, 0.0142857), 7.0, 1e-4);
    EXPECT_EQ(optics::linearize_depth(reversed, 0.0), kInf);
    EXPECT_EQ(optics::encode_depth(reversed, kInf), 0.0);

    // Every convention maps near and far to the ends of its range and round-trips.
    for (int bits = 0; bits < 16; ++bits) {
        optics::DepthConvention c;
        c.near_plane = 0.1;
        c.far_plane = 100;
        c.zero_to_one = bits & 1;
        c.reversed_z = bits & 2;
        c.infinite_far = bits & 4;
        c.ndc_values = bits & 8;
        double lowest, highest;
        optics::stored_range(c, &lowest, &highest);
        const double near_end = c.reversed_z ? highest : lowest, far_end = c.reversed_z ? lowest : highest;
        EXPECT_NEAR(optics::encode_depth(c, 0.1), near_end, 1e-12) << bits;
        EXPECT_NEAR(optics::encode_depth(c, c.infinite_far ? kInf : 100.0), far_end, 1e-12) << bits;
        for (double z : {0.1, 0.5, 7.0, 99.0}) EXPECT_NEAR(optics::linearize_depth(c, optics::encode_depth(c, z)), z, 1e-9 * z);
    }
}

}  // namespace
