// The SH toolkit's CPU core against closed forms of real spherical harmonics (the SIGGRAPH 2005
// course "Precomputed Radiance Transfer: Theory and Practice"; Ramamoorthi & Hanrahan 2001 for
// the clamped-cosine convolution). Each test states the identity it checks. Quadratures here
// are the tests' own Gauss-Legendre rules, independent of the code under test.
#include "prt/sh/sh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

namespace sh = opal::prt::sh;
constexpr double kPi = 3.14159265358979323846;

// Gauss-Legendre nodes and weights on [a, b], by Newton iteration on P_n.
struct Rule {
    std::vector<double> x, w;
};
Rule gauss_legendre(int n, double a, double b) {
    Rule r;
    for (int i = 0; i < n; ++i) {
        double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = t;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1.0);
            const double step = p1 / dp;
            t -= step;
            if (std::fabs(step) < 1e-16) break;
        }
        r.x.push_back(0.5 * (a + b) + 0.5 * (b - a) * t);
        r.w.push_back((b - a) / ((1.0 - t * t) * dp * dp));
    }
    return r;
}

// Integrates f(direction) over the band cos(theta) in [t0, t1], all phi: Gauss-Legendre in
// cos(theta) times `phis` uniform phi samples (exact for trigonometric degree < phis).
template <typename F>
void integrate(double t0, double t1, int nodes, int phis, F&& f) {
    const Rule rule = gauss_legendre(nodes, t0, t1);
    for (size_t i = 0; i < rule.x.size(); ++i) {
        const double z = rule.x[i], s = std::sqrt(std::max(0.0, 1.0 - z * z));
        for (int j = 0; j < phis; ++j) {
            const double phi = 2.0 * kPi * (j + 0.5) / phis;
            const double d[3] = {s * std::cos(phi), s * std::sin(phi), z};
            f(d, rule.w[i] * 2.0 * kPi / phis);
        }
    }
}

std::vector<double> eval(int order, const double d[3]) {
    std::vector<double> y(sh::coefficient_count(order));
    sh::evaluate(order, d[0], d[1], d[2], y.data());
    return y;
}

// Column-major rotation about a unit axis by an angle (Rodrigues).
std::vector<double> rotation(double ax, double ay, double az, double angle) {
    const double len = std::sqrt(ax * ax + ay * ay + az * az);
    ax /= len, ay /= len, az /= len;
    const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
    const double m[3][3] = {{t * ax * ax + c, t * ax * ay - s * az, t * ax * az + s * ay},
                            {t * ax * ay + s * az, t * ay * ay + c, t * ay * az - s * ax},
                            {t * ax * az - s * ay, t * ay * az + s * ax, t * az * az + c}};
    std::vector<double> r(9);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) r[col * 3 + row] = m[row][col];
    return r;
}

void apply3(const std::vector<double>& r, const double in[3], double out[3]) {
    for (int row = 0; row < 3; ++row) out[row] = r[row] * in[0] + r[3 + row] * in[1] + r[6 + row] * in[2];
}

std::vector<double> sh_matrix(int order, const std::vector<double>& r) {
    const int n = sh::coefficient_count(order);
    std::vector<double> m(size_t(n) * n);
    sh::rotation_matrix(order, r.data(), m.data());
    return m;
}

// Counts and indexing: order n has n^2 coefficients, index(l, m) = l^2 + l + m.
TEST(PrtShCore, CountAndIndex) {
    const int expected[] = {4, 9, 16, 25, 36};
    for (int order = 2; order <= 6; ++order) EXPECT_EQ(sh::coefficient_count(order), expected[order - 2]);
    EXPECT_EQ(sh::index(0, 0), 0);
    EXPECT_EQ(sh::index(1, -1), 1);
    EXPECT_EQ(sh::index(1, 1), 3);
    EXPECT_EQ(sh::index(2, -2), 4);
    EXPECT_EQ(sh::index(5, 5), 35);
}

// Orthonormality of all 36 functions, Gauss-Legendre 40 x 80.
TEST(PrtShCore, Orthonormality) {
    std::vector<double> gram(36 * 36, 0.0);
    integrate(-1.0, 1.0, 40, 80, [&](const double* d, double w) {
        const auto y = eval(6, d);
        for (int i = 0; i < 36; ++i)
            for (int j = 0; j < 36; ++j) gram[i * 36 + j] += w * y[i] * y[j];
    });
    for (int i = 0; i < 36; ++i)
        for (int j = 0; j < 36; ++j) EXPECT_NEAR(gram[i * 36 + j], i == j ? 1.0 : 0.0, 1e-10) << i << "," << j;
}

// The orthonormal convention (no Condon-Shortley phase): the course's positive Cartesian constants.
TEST(PrtShCore, EvaluateMatchesCourseConstantsWithoutCondonShortley) {
    const double dirs[3][3] = {{0.48, -0.6, 0.64}, {-0.8, 0.36, 0.48}, {0.0, 0.6, -0.8}};
    for (const auto& d : dirs) {
        const double x = d[0], y = d[1], z = d[2];
        const double expected[25] = {
            0.282095, 0.488603 * y, 0.488603 * z, 0.488603 * x, 1.092548 * x * y, 1.092548 * y * z,
            0.315392 * (3 * z * z - 1), 1.092548 * x * z, 0.546274 * (x * x - y * y),
            0.590044 * y * (3 * x * x - y * y), 2.890611 * x * y * z, 0.457046 * y * (5 * z * z - 1),
            0.373176 * z * (5 * z * z - 3), 0.457046 * x * (5 * z * z - 1), 1.445306 * z * (x * x - y * y),
            0.590044 * x * (x * x - 3 * y * y), 2.503343 * x * y * (x * x - y * y), 1.770131 * y * z * (3 * x * x - y * y),
            0.946175 * x * y * (7 * z * z - 1), 0.669047 * y * z * (7 * z * z - 3),
            0.105786 * (35 * z * z * z * z - 30 * z * z + 3), 0.669047 * x * z * (7 * z * z - 3),
            0.473087 * (x * x - y * y) * (7 * z * z - 1), 1.770131 * x * z * (x * x - 3 * y * y),
            0.625836 * (x * x * x * x - 6 * x * x * y * y + y * y * y * y)};
        const auto got = eval(5, d);
        // The constants have 6 decimals: relative error <= 5e-7 / 0.1 on each.
        for (int i = 0; i < 25; ++i) EXPECT_NEAR(got[i], expected[i], 1e-5) << i;
    }
}

// A constant environment of radiance 1 (the cap of half-angle pi): l_00 = 2 sqrt(pi), the rest 0.
TEST(PrtShCore, ConstantEnvironment) {
    double z[6];
    sh::cap_zonal(6, -1.0, z);
    EXPECT_NEAR(z[0], 3.544908, 1e-6);
    EXPECT_NEAR(z[0], 2.0 * std::sqrt(kPi), 1e-14);
    for (int l = 1; l < 6; ++l) EXPECT_NEAR(z[l], 0.0, 1e-14) << l;
}

// The clamped cosine's ZH coefficients, by quadrature, and A_l = sqrt(4pi/(2l+1)) h_l.
TEST(PrtShCore, ClampedCosineZonal) {
    std::vector<double> h(36, 0.0);
    integrate(0.0, 1.0, 30, 64, [&](const double* d, double w) {
        const auto y = eval(6, d);
        for (int i = 0; i < 36; ++i) h[i] += w * d[2] * y[i];
    });
    const double expected[6] = {0.886227, 1.023327, 0.495416, 0.0, -0.110778, 0.0};
    for (int l = 0; l < 6; ++l) {
        EXPECT_NEAR(h[sh::index(l, 0)], expected[l], 1e-6) << l;
        EXPECT_NEAR(sh::clamped_cosine_factor(l), std::sqrt(4.0 * kPi / (2 * l + 1)) * h[sh::index(l, 0)], 1e-12) << l;
        for (int m = -l; m <= l; ++m)
            if (m != 0) {
                EXPECT_NEAR(h[sh::index(l, m)], 0.0, 1e-12);
            }
    }
    const double factors[6] = {kPi, 2 * kPi / 3, kPi / 4, 0.0, -kPi / 24, 0.0};
    for (int l = 0; l < 6; ++l) EXPECT_NEAR(sh::clamped_cosine_factor(l), factors[l], 1e-15) << l;
}

// Unshadowed diffuse transfer T_l0 = (rho/pi) h_l for the normal +Z.
TEST(PrtShCore, UnshadowedTransfer) {
    const double rho = 0.7;
    const double expected[5] = {0.282095, 0.325735, 0.157696, 0.0, -0.035262};
    for (int l = 0; l < 5; ++l) {
        // T_l0 = (rho/pi) h_l with h_l = A_l / sqrt(4 pi/(2l+1)).
        const double t = rho / kPi * sh::clamped_cosine_factor(l) / std::sqrt(4.0 * kPi / (2 * l + 1));
        EXPECT_NEAR(t, expected[l] * rho, 1e-6) << l;
    }
}

// White furnace: under constant env 1 the unshadowed transfer gives L_out = rho exactly.
TEST(PrtShCore, WhiteFurnace) {
    const double rho = 0.55;
    for (int order = 2; order <= 6; ++order) {
        double env[6], transfer[36];
        sh::cap_zonal(order, -1.0, env);
        double zonal[6];
        for (int l = 0; l < order; ++l)
            zonal[l] = rho / kPi * sh::clamped_cosine_factor(l) / std::sqrt(4.0 * kPi / (2 * l + 1));
        const double normal[3] = {0.6, 0.0, -0.8};
        sh::rotate_zonal(order, zonal, normal, transfer);
        double light[36];
        sh::rotate_zonal(order, env, normal, light);  // rotating a constant changes nothing
        double out = 0.0;
        for (int i = 0; i < order * order; ++i) out += light[i] * transfer[i];
        EXPECT_NEAR(out, rho, 1e-14) << order;
    }
}

// Exit radiance rho/pi * E(n) from light coefficients.
double diffuse_exit(int order, const double* light, const double n[3], double rho) {
    double y[36], e = 0.0;
    sh::evaluate(order, n[0], n[1], n[2], y);
    for (int l = 0; l < order; ++l)
        for (int m = -l; m <= l; ++m) e += sh::clamped_cosine_factor(l) * light[sh::index(l, m)] * y[sh::index(l, m)];
    return rho / kPi * e;
}

// Sky hemisphere (cap pi/2 about +Z).
TEST(PrtShCore, SkyHemisphere) {
    double z[6];
    sh::cap_zonal(6, 0.0, z);
    const double expected[5] = {std::sqrt(kPi), 1.534990, 0.0, -0.586184, 0.0};
    for (int l = 0; l < 5; ++l) EXPECT_NEAR(z[l], expected[l], 1e-6) << l;
    const double up[3] = {0, 0, 1}, down[3] = {0, 0, -1}, side[3] = {0.6, 0.8, 0};
    const double rho = 0.8;
    for (int order = 2; order <= 6; ++order) {
        double light[36];
        sh::rotate_zonal(order, z, up, light);
        EXPECT_NEAR(diffuse_exit(order, light, up, rho), rho, 1e-12) << order;
        EXPECT_NEAR(diffuse_exit(order, light, down, rho), 0.0, 1e-12) << order;
        EXPECT_NEAR(diffuse_exit(order, light, side, rho), rho / 2, 1e-12) << order;
    }
}

// A unit directional light, unshadowed unit albedo: ringing values.
TEST(PrtShCore, DirectionalLightRinging) {
    const double psi[3] = {0.0, 0.6, 0.8};
    double light[36];
    sh::evaluate(6, psi[0], psi[1], psi[2], light);
    const double minus[3] = {-psi[0], -psi[1], -psi[2]}, perpendicular[3] = {1.0, 0.0, 0.0};
    EXPECT_NEAR(diffuse_exit(3, light, psi, 1.0), 17.0 / 16.0 / kPi, 1e-14);
    EXPECT_NEAR(diffuse_exit(3, light, psi, 1.0), 0.338, 5e-4);
    EXPECT_NEAR(diffuse_exit(3, light, perpendicular, 1.0), 3.0 / 32.0 / kPi, 1e-14);
    EXPECT_NEAR(diffuse_exit(3, light, minus, 1.0), 1.0 / 16.0 / kPi, 1e-14);
    EXPECT_NEAR(diffuse_exit(5, light, psi, 1.0), 31.0 / 32.0 / kPi, 1e-14);
}

// Cap closed forms against numeric projection (1e-8) and the course's polynomials.
TEST(PrtShCore, CapClosedForms) {
    for (double tau : {0.2, 0.9, 1.5707963267948966, 2.4}) {
        const double c = std::cos(tau), s = std::sin(tau);
        std::vector<double> numeric(36, 0.0);
        integrate(c, 1.0, 30, 64, [&](const double* d, double w) {
            const auto y = eval(6, d);
            for (int i = 0; i < 36; ++i) numeric[i] += w * y[i];
        });
        double z[6];
        sh::cap_zonal(6, c, z);
        for (int l = 0; l < 6; ++l)
            for (int m = -l; m <= l; ++m)
                EXPECT_NEAR(numeric[sh::index(l, m)], m == 0 ? z[l] : 0.0, 1e-8) << tau << " " << l << " " << m;
        EXPECT_NEAR(z[0], -1.772454 * c + 1.772454, 1e-5);
        EXPECT_NEAR(z[1], 1.534990 * s * s, 1e-5);
        EXPECT_NEAR(z[2], -1.981664 * c * c * c + 1.981664 * c, 1e-5);
        EXPECT_NEAR(z[3], -2.930920 * std::pow(c, 4) + 3.517104 * c * c - 0.586184, 1e-5);
        EXPECT_NEAR(z[4], -4.652691 * std::pow(c, 5) + 6.646702 * c * c * c - 1.994011 * c, 1e-5);
    }
    double previous = -1.0;
    for (double tau = 0.05; tau < kPi; tau += 0.05) {
        double z[2];
        sh::cap_zonal(2, std::cos(tau), z);
        EXPECT_GT(z[0], previous);
        previous = z[0];
    }
}

// Small caps tend to y_l0(+Z) times their solid angle.
TEST(PrtShCore, SmallCapLimit) {
    const double c = std::cos(1e-3);
    double z[5];
    sh::cap_zonal(5, c, z);
    const double expected[5] = {0.282095, 0.488603, 0.630783, 0.746353, 0.846284};
    for (int l = 0; l < 5; ++l) EXPECT_NEAR(z[l] / (2 * kPi * (1 - c)), expected[l], 2e-6) << l;
}

// A sphere light (r = 1, d = 3) is the cap with sin(tau) = r/d.
TEST(PrtShCore, SphereLightIsCap) {
    double z[2];
    sh::cap_zonal(2, std::sqrt(1.0 - 1.0 / 9.0), z);
    EXPECT_NEAR(z[0], 0.101368, 1e-6);
    EXPECT_NEAR(z[1], 0.170554, 1e-6);
}

// Rotation matrices are block diagonal, orthogonal, compose, and band 1 = P R P^T.
TEST(PrtShCore, RotationMatrix) {
    const auto r1 = rotation(0.3, -0.5, 0.8, 1.1), r2 = rotation(-0.7, 0.2, 0.4, 2.5);
    std::vector<double> r12(9);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) {
            double v = 0.0;
            for (int k = 0; k < 3; ++k) v += r1[k * 3 + row] * r2[col * 3 + k];
            r12[col * 3 + row] = v;
        }
    const int n = 36;
    const auto m1 = sh_matrix(6, r1), m2 = sh_matrix(6, r2), m12 = sh_matrix(6, r12);
    auto band = [](int i) { return int(std::sqrt(double(i) + 0.5)); };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            if (band(i) != band(j)) {
                EXPECT_LE(std::fabs(m1[i * n + j]), 1e-12);
            }
            double gram = 0.0, product = 0.0;
            for (int k = 0; k < n; ++k) {
                gram += m1[k * n + i] * m1[k * n + j];
                product += m1[i * n + k] * m2[k * n + j];
            }
            EXPECT_NEAR(gram, i == j ? 1.0 : 0.0, 1e-12) << i << "," << j;
            EXPECT_NEAR(product, m12[i * n + j], 1e-12) << i << "," << j;
        }
    const int axis[3] = {1, 2, 0};  // (y, z, x)
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(m1[(1 + a) * n + 1 + b], r1[axis[b] * 3 + axis[a]], 1e-15);
    // Per-band energy and dot products are preserved.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> l(n), t(n), rl(n), rt(n);
    for (int i = 0; i < n; ++i) l[i] = u(rng), t[i] = u(rng);
    sh::apply_matrix(6, 1, m1.data(), l.data(), rl.data());
    sh::apply_matrix(6, 1, m1.data(), t.data(), rt.data());
    double dot = 0.0, rdot = 0.0;
    for (int i = 0; i < n; ++i) dot += l[i] * t[i], rdot += rl[i] * rt[i];
    EXPECT_NEAR(dot, rdot, 1e-12);
    for (int b = 0; b < 6; ++b) {
        double e = 0.0, re = 0.0;
        for (int m = -b; m <= b; ++m) e += l[sh::index(b, m)] * l[sh::index(b, m)], re += rl[sh::index(b, m)] * rl[sh::index(b, m)];
        EXPECT_NEAR(e, re, 1e-12) << b;
    }
}

// Rotating coefficients equals projecting the rotated function, g(s) = f(R^T s).
TEST(PrtShCore, RotationIsReprojection) {
    const auto r = rotation(0.9, 0.1, -0.4, 0.8);
    std::vector<double> rt(9);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) rt[col * 3 + row] = r[row * 3 + col];
    const auto m = sh_matrix(6, r);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> f(36), rotated(36), projected(36, 0.0);
    for (auto& v : f) v = u(rng);
    sh::apply_matrix(6, 1, m.data(), f.data(), rotated.data());
    integrate(-1.0, 1.0, 40, 80, [&](const double* d, double w) {
        double back[3];
        apply3(rt, d, back);
        const auto yb = eval(6, back), y = eval(6, d);
        double g = 0.0;
        for (int i = 0; i < 36; ++i) g += f[i] * yb[i];
        for (int i = 0; i < 36; ++i) projected[i] += w * g * y[i];
    });
    for (int i = 0; i < 36; ++i) EXPECT_NEAR(rotated[i], projected[i], 1e-10) << i;
    // A ZH lobe about +Z rotated by the matrix equals the rotated-ZH formula about R z.
    double zonal[6], lobe[36] = {}, expected[36], moved[36];
    sh::cap_zonal(6, std::cos(0.7), zonal);
    for (int l = 0; l < 6; ++l) lobe[sh::index(l, 0)] = zonal[l];
    const double up[3] = {0, 0, 1};
    double axis[3];
    apply3(r, up, axis);
    sh::rotate_zonal(6, zonal, axis, expected);
    sh::apply_matrix(6, 1, m.data(), lobe, moved);
    for (int i = 0; i < 36; ++i) EXPECT_NEAR(moved[i], expected[i], 1e-12) << i;
}

// Convolution with the clamped cosine gives irradiance (Ramamoorthi & Hanrahan 2001).
TEST(PrtShCore, IrradianceConvolution) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> env(36);
    for (auto& v : env) v = u(rng);
    // E(+Z) = integral L(s) max(s.z, 0) ds by quadrature over the upper hemisphere.
    double numeric = 0.0;
    integrate(0.0, 1.0, 40, 80, [&](const double* d, double w) {
        const auto y = eval(6, d);
        double l = 0.0;
        for (int i = 0; i < 36; ++i) l += env[i] * y[i];
        numeric += w * l * d[2];
    });
    const double up[3] = {0, 0, 1};
    EXPECT_NEAR(diffuse_exit(6, env.data(), up, kPi), numeric, 1e-10);
    // Constant env 1 gives E = pi at every normal.
    double constant[36] = {2.0 * std::sqrt(kPi)};
    for (const auto& n : {std::vector<double>{0, 0, 1}, {0.6, -0.8, 0}, {0.48, 0.6, -0.64}})
        EXPECT_NEAR(diffuse_exit(6, constant, n.data(), kPi), kPi, 1e-14);
}

// Exact cube texel solid angles sum to 4 pi at any resolution.
TEST(PrtShCore, CubeSolidAngles) {
    for (uint32_t size : {1u, 2u, 3u, 4u, 17u, 64u, 256u}) {
        double sum = 0.0;
        const double step = 2.0 / size;
        for (uint32_t i = 0; i < size; ++i)
            for (uint32_t j = 0; j < size; ++j)
                sum += sh::cube_solid_angle(-1 + step * i, -1 + step * j, -1 + step * (i + 1), -1 + step * (j + 1));
        EXPECT_NEAR(6.0 * sum, 4.0 * kPi, 1e-10) << size;
    }
    // One whole face is a sixth of the sphere.
    EXPECT_NEAR(sh::cube_solid_angle(-1, -1, 1, 1), 4.0 * kPi / 6.0, 1e-15);
}

// Cube face orientation: the OpenGL / D3D table.
TEST(PrtShCore, CubeFaceOrientation) {
    const double expected[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int f = 0; f < 6; ++f) {
        double d[3];
        sh::cube_direction(f, 0, 0, d);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(d[k], expected[f][k]);
    }
    // +X face: s grows towards -Z, t towards -Y. +Y face: t grows towards +Z.
    double d[3];
    sh::cube_direction(0, 1, 0, d);
    EXPECT_NEAR(d[2], -std::sqrt(0.5), 1e-15);
    sh::cube_direction(0, 0, 1, d);
    EXPECT_NEAR(d[1], -std::sqrt(0.5), 1e-15);
    sh::cube_direction(2, 0, 1, d);
    EXPECT_NEAR(d[2], std::sqrt(0.5), 1e-15);
}

// Constant maps (equirect and cube, exact texel solid angles) project to 2 sqrt(pi).
TEST(PrtShCore, ConstantMapsProject) {
    const uint32_t w = 32, h = 16;
    std::vector<float> equirect(w * h * 3, 1.0f);
    double out[3 * 36];
    sh::project_equirect(6, equirect.data(), w, h, w * 3, out);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(out[c * 36], 3.544908, 1e-6);
        EXPECT_NEAR(out[c * 36], 2.0 * std::sqrt(kPi), 1e-12);
        // m != 0 vanish (phi midpoint rule exact), odd l vanish (north/south symmetry); even l
        // m = 0 carry the theta midpoint error, bounded as in EquirectReproducesLowOrderFunction
        // with F = 2 pi y_00 K_l P_l(cos theta): |F'| <= a P_l'(1), |F''| <= a (P_l''(1) + P_l'(1)),
        // a = 2 pi y_00 K_l, P_l'(1) = l(l+1)/2, P_l''(1) = (l-1)l(l+1)(l+2)/8.
        const double step = kPi / h;
        for (int l = 1; l < 6; ++l)
            for (int m = -l; m <= l; ++m) {
                const double a = 2.0 * kPi * 0.28209479177387814 * sh::normalisation(l, 0);
                const double d1 = l * (l + 1) / 2.0, d2 = (l - 1.0) * l * (l + 1) * (l + 2) / 8.0;
                const double bound = (m != 0 || l % 2 == 1) ? 1e-12 : a * step * step * (kPi * d1 / 12 + (d2 + d1) / 4);
                EXPECT_NEAR(out[c * 36 + sh::index(l, m)], 0.0, bound) << l << " " << m;
            }
    }
    for (uint32_t size : {1u, 8u}) {
        std::vector<float> face(size * size * 3, 1.0f);
        const float* faces[6] = {face.data(), face.data(), face.data(), face.data(), face.data(), face.data()};
        sh::project_cubemap(4, faces, size, size * 3, out);
        EXPECT_NEAR(out[0], 2.0 * std::sqrt(kPi), 1e-12) << size;
        // Opposite faces cancel every odd band exactly.
        for (int i = 1; i < 4; ++i) EXPECT_NEAR(out[i], 0.0, 1e-12) << size;
    }
}

// Equirect projection of f = y_10 reproduces l_10 = 1 within the midpoint-rule bound derived
// here. phi: the uniform midpoint rule is exact for the trigonometric degrees involved, so only
// theta errs. Per row of height h centred at c, with F(theta) = 2 pi y_10 y_10 / sin-weight
// part F = (3/2) cos^2 theta (|F'| <= 3/2, |F''| <= 3): the error of F(c) int w against
// int F w (w = sin theta) is at most |F'(c)| |int (t-c) w| + max|F''|/2 int (t-c)^2 w, and
// |int (t-c) sin t| <= h^3/12, int (t-c)^2 w <= (h/2)^2 int w. Summed over pi/h rows and
// int w = 2: error <= (3/2)(pi/h) h^3/12 + (3/2)(h^2/4) 2 = h^2 (pi/8 + 3/4) < 1.15 h^2.
TEST(PrtShCore, EquirectReproducesLowOrderFunction) {
    for (uint32_t h : {32u, 128u}) {
        const uint32_t w = 2 * h;
        std::vector<float> map(size_t(w) * h * 3);
        for (uint32_t row = 0; row < h; ++row)
            for (uint32_t col = 0; col < w; ++col) {
                const double theta = kPi * (row + 0.5) / h;
                const float v = float(0.488602511902919921 * std::cos(theta));
                for (int c = 0; c < 3; ++c) map[(size_t(row) * w + col) * 3 + c] = v;
            }
        double out[3 * 9];
        sh::project_equirect(3, map.data(), w, h, w * 3, out);
        const double step = kPi / h, bound = 1.15 * step * step;
        EXPECT_NEAR(out[2], 1.0, bound) << h;
        EXPECT_GT(std::fabs(out[2] - 1.0), 0.0);
        for (int i : {1, 3, 4, 5, 7, 8}) EXPECT_NEAR(out[i], 0.0, 1e-6) << i;  // phi-exact
    }
}

// The separable projection (per-row Fourier sums) equals its definition, the texel-by-texel
// sum of y_i(centre) * solid angle * radiance, on a map with structure in every direction and
// an odd width, at every order, to double rounding.
TEST(PrtShCore, EquirectProjectionEqualsTheTexelSum) {
    const uint32_t w = 37, h = 19;
    std::vector<float> map(size_t(w) * h * 3);
    for (size_t e = 0; e < map.size(); ++e) map[e] = float(std::sin(0.37 * double(e)) + 0.1 * double(e % 7));
    for (int order = 2; order <= 6; ++order) {
        const int n = order * order;
        double out[3 * 36], expected[3 * 36] = {};
        sh::project_equirect(order, map.data(), w, h, w * 3, out);
        for (uint32_t row = 0; row < h; ++row)
            for (uint32_t col = 0; col < w; ++col) {
                const double t0 = kPi * row / h, t1 = kPi * (row + 1) / h, theta = 0.5 * (t0 + t1);
                const double phi = 2.0 * kPi * (col + 0.5) / w;
                const double omega = (2.0 * kPi / w) * (std::cos(t0) - std::cos(t1));
                double y[36];
                sh::evaluate(order, std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta), y);
                for (int c = 0; c < 3; ++c)
                    for (int i = 0; i < n; ++i) expected[c * n + i] += omega * map[(size_t(row) * w + col) * 3 + c] * y[i];
            }
        for (int e = 0; e < 3 * n; ++e) EXPECT_NEAR(out[e], expected[e], 1e-12) << "order " << order << " element " << e;
    }
}

// A cube map of f = y_11 (the x lobe) lands on coefficient 3 only: checks the face orientation.
TEST(PrtShCore, CubemapReproducesLowOrderFunction) {
    const uint32_t size = 64;
    std::vector<std::vector<float>> data(6, std::vector<float>(size * size * 3));
    for (int f = 0; f < 6; ++f)
        for (uint32_t row = 0; row < size; ++row)
            for (uint32_t col = 0; col < size; ++col) {
                double d[3];
                sh::cube_direction(f, 2.0 * (col + 0.5) / size - 1.0, 2.0 * (row + 0.5) / size - 1.0, d);
                for (int c = 0; c < 3; ++c) data[f][(row * size + col) * 3 + c] = float(0.488602511902919921 * d[0]);
            }
    const float* faces[6];
    for (int f = 0; f < 6; ++f) faces[f] = data[f].data();
    double out[3 * 9];
    sh::project_cubemap(3, faces, size, size * 3, out);
    EXPECT_NEAR(out[3], 1.0, 1e-3);
    for (int i : {0, 1, 2, 4, 5, 6, 7, 8}) EXPECT_NEAR(out[i], 0.0, 1e-3) << i;
}

// With the Condon-Shortley phase, odd |m| are negated: Y_1,-1 = -0.488603 y, Y_11 = -0.488603 x.
TEST(PrtShCore, CondonShortleyConversion) {
    const double d[3] = {0.48, -0.6, 0.64};
    const auto y = eval(3, d);
    std::vector<double> cs(9), back(9);
    sh::convert_phase(3, 1, y.data(), cs.data());
    EXPECT_NEAR(cs[1], -0.488603 * d[1], 1e-6);
    EXPECT_NEAR(cs[3], -0.488603 * d[0], 1e-6);
    EXPECT_EQ(cs[2], y[2]);
    EXPECT_EQ(cs[4], y[4]);
    EXPECT_EQ(cs[5], -y[5]);
    EXPECT_EQ(cs[7], -y[7]);
    EXPECT_EQ(cs[8], y[8]);
    sh::convert_phase(3, 1, cs.data(), back.data());
    for (int i = 0; i < 9; ++i) EXPECT_EQ(back[i], y[i]);
}

// Windows: Hann and Lanczos factors at width 3; deringing removes the negative lobe of a
// directional light with the smallest sufficient lambda.
TEST(PrtShCore, WindowsAndDeringing) {
    double f[3];
    sh::window_factors(3, sh::Window::Hann, 3.0, 0.0, f);
    EXPECT_NEAR(f[0], 1.0, 1e-15);
    EXPECT_NEAR(f[1], 0.75, 1e-15);
    EXPECT_NEAR(f[2], 0.25, 1e-15);
    sh::window_factors(3, sh::Window::Lanczos, 3.0, 0.0, f);
    EXPECT_NEAR(f[1], 3.0 * std::sin(kPi / 3) / kPi, 1e-15);
    EXPECT_NEAR(f[2], 1.5 * std::sin(2 * kPi / 3) / kPi, 1e-15);

    // Order 3 delta at +Z: f(t) = sum (2l+1)/(4 pi) P_l(t) has minimum -1.8/(4 pi) at t = -0.2.
    double light[9];
    sh::evaluate(3, 0, 0, 1, light);
    auto lowest = [&](double lambda) {
        double w[3];
        sh::window_factors(3, sh::Window::Dering, 1.0, lambda, w);
        double low = 1e9;
        for (int i = 0; i <= 2000; ++i) {
            const double t = -1.0 + i / 1000.0, s = std::sqrt(std::max(0.0, 1 - t * t));
            double y[9], v = 0.0;
            sh::evaluate(3, s, 0, t, y);
            for (int l = 0; l < 3; ++l)
                for (int m = -l; m <= l; ++m) v += w[l] * light[sh::index(l, m)] * y[sh::index(l, m)];
            low = std::min(low, v);
        }
        return low;
    };
    EXPECT_NEAR(lowest(0.0), -1.8 / (4 * kPi), 1e-9);
    const double lambda = sh::dering_lambda(3, 1, light);
    EXPECT_GT(lambda, 0.0);
    EXPECT_GE(lowest(lambda), -1e-4 * light[0]);
    EXPECT_LT(lowest(0.9 * lambda), 0.0);
    // An already non-negative signal is left alone.
    double positive[9] = {1.0, 0.1};
    EXPECT_EQ(sh::dering_lambda(3, 1, positive), 0.0);
}


// The triple-product tensor C_ijk = integral y_i y_j y_k against the tests' own
// finer quadrature (exact too: the integrands have degree <= 15), symmetry, selection rules.
TEST(PrtShCore, TripleProductTensor) {
    constexpr int n = 36;
    auto band = [](int i) { return int(std::floor(std::sqrt(double(i)) + 1e-9)); };
    std::vector<double> reference(size_t(n) * n * n, 0.0);
    auto at = [n](std::vector<double>& t, int i, int j, int k) -> double& { return t[(size_t(i) * n + j) * n + k]; };
    integrate(-1.0, 1.0, 40, 64, [&](const double* d, double w) {
        const std::vector<double> y = eval(6, d);
        for (int i = 0; i < n; ++i)
            for (int j = i; j < n; ++j)
                for (int k = j; k < n; ++k) at(reference, i, j, k) += w * y[i] * y[j] * y[k];
    });
    const std::vector<sh::TripleEntry>& tensor = sh::triple_product_tensor(6);
    std::vector<double> dense(size_t(n) * n * n, 0.0);
    for (size_t e = 0; e < tensor.size(); ++e) {
        const sh::TripleEntry& t = tensor[e];
        EXPECT_EQ(at(dense, t.i, t.j, t.k), 0.0) << "duplicate entry";
        at(dense, t.i, t.j, t.k) = t.value;
        if (e > 0) {
            const sh::TripleEntry& p = tensor[e - 1];
            EXPECT_TRUE(p.k < t.k || (p.k == t.k && (p.i < t.i || (p.i == t.i && p.j < t.j)))) << "not sorted";
        }
    }
    int nonzero = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                int s3[3] = {i, j, k};
                std::sort(s3, s3 + 3);
                const double c = at(dense, i, j, k);
                EXPECT_NEAR(c, at(reference, s3[0], s3[1], s3[2]), 1e-10) << i << " " << j << " " << k;
                // Fully symmetric.
                EXPECT_EQ(c, at(dense, j, i, k));
                EXPECT_EQ(c, at(dense, i, k, j));
                EXPECT_EQ(c, at(dense, k, j, i));
                EXPECT_EQ(c, at(dense, j, k, i));
                EXPECT_EQ(c, at(dense, k, i, j));
                const int li = band(i), lj = band(j), lk = band(k);
                if (std::abs(li - lj) > lk || lk > li + lj || (li + lj + lk) % 2 != 0) {
                    EXPECT_EQ(c, 0.0);
                }
                if (c != 0.0) ++nonzero;
                if (i == 0) {
                    EXPECT_NEAR(c, j == k ? 1.0 / (2.0 * std::sqrt(kPi)) : 0.0, 1e-14);
                }
            }
    EXPECT_EQ(nonzero, int(tensor.size()));
    // integral y_10^2 y_20 = 1 / sqrt(5 pi) = 0.252313.
    EXPECT_NEAR(at(dense, 2, 2, 6), 1.0 / std::sqrt(5.0 * kPi), 1e-14);
    EXPECT_NEAR(at(dense, 2, 2, 6), 0.252313, 1e-6);
    // Lower orders list exactly the entries with every index below order^2.
    for (int order = 2; order <= 6; ++order) {
        const int count = order * order;
        size_t expected = 0;
        for (const sh::TripleEntry& t : tensor) expected += (t.i < count && t.j < count && t.k < count);
        const std::vector<sh::TripleEntry>& low = sh::triple_product_tensor(order);
        EXPECT_EQ(low.size(), expected) << order;
        for (const sh::TripleEntry& t : low) {
            EXPECT_LT(int(std::max({t.i, t.j, t.k})), count);
            EXPECT_EQ(t.value, at(dense, t.i, t.j, t.k));
        }
    }
}

// The constant function 1 (a_00 = 2 sqrt(pi)) is the identity of the product; the product is
// commutative; a constant visibility c gives the transfer matrix T_ji = sum_k v_k C_ijk = c I.
TEST(PrtShCore, ProductIdentityCommutativityAndConstantVisibility) {
    std::mt19937 rng(20);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int order = 2; order <= 6; ++order) {
        const int n = order * order;
        std::vector<double> one(3 * n, 0.0), a(3 * n), b(3 * n), ab(3 * n), ba(3 * n), out(3 * n);
        for (int c = 0; c < 3; ++c) one[c * n] = 2.0 * std::sqrt(kPi);
        for (auto& v : a) v = u(rng);
        for (auto& v : b) v = u(rng);
        sh::product(order, 3, one.data(), b.data(), out.data());
        for (int i = 0; i < 3 * n; ++i) EXPECT_NEAR(out[i], b[i], 1e-14) << order << " " << i;
        sh::product(order, 3, b.data(), one.data(), out.data());
        for (int i = 0; i < 3 * n; ++i) EXPECT_NEAR(out[i], b[i], 1e-14) << order << " " << i;
        sh::product(order, 3, a.data(), b.data(), ab.data());
        sh::product(order, 3, b.data(), a.data(), ba.data());
        for (int i = 0; i < 3 * n; ++i) EXPECT_NEAR(ab[i], ba[i], 1e-14) << order << " " << i;
        // out may alias an input.
        out = a;
        sh::product(order, 3, out.data(), b.data(), out.data());
        for (int i = 0; i < 3 * n; ++i) EXPECT_EQ(out[i], ab[i]);

        const double c = 0.37, v0 = c * 2.0 * std::sqrt(kPi);
        std::vector<double> transfer(size_t(n) * n, 0.0);
        for (const sh::TripleEntry& t : sh::triple_product_tensor(order))
            if (t.k == 0) transfer[size_t(t.j) * n + t.i] += v0 * t.value;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) EXPECT_NEAR(transfer[size_t(j) * n + i], i == j ? c : 0.0, 1e-14);
    }
}

// The product equals the quadrature projection of the pointwise product of the reconstructed
// functions; when the true product fits in the order (bands 0..1 times bands 0..3 inside order
// 6) it also reproduces f g pointwise.
TEST(PrtShCore, ProductIsProjectionOfPointwiseProduct) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto reconstruct = [](int order, const std::vector<double>& c, const double* d) {
        const std::vector<double> y = eval(order, d);
        double sum = 0.0;
        for (size_t i = 0; i < y.size(); ++i) sum += c[i] * y[i];
        return sum;
    };
    for (int order = 2; order <= 6; ++order) {
        const int n = order * order;
        std::vector<double> a(n), b(n), ab(n), reference(n, 0.0);
        for (auto& v : a) v = u(rng);
        for (auto& v : b) v = u(rng);
        sh::product(order, 1, a.data(), b.data(), ab.data());
        integrate(-1.0, 1.0, 24, 48, [&](const double* d, double w) {
            const double fg = reconstruct(order, a, d) * reconstruct(order, b, d);
            const std::vector<double> y = eval(order, d);
            for (int k = 0; k < n; ++k) reference[k] += w * fg * y[k];
        });
        for (int k = 0; k < n; ++k) EXPECT_NEAR(ab[k], reference[k], 1e-12) << order << " " << k;
    }
    std::vector<double> a(36, 0.0), b(36, 0.0), ab(36);
    for (int i = 0; i < 4; ++i) a[i] = u(rng);
    for (int i = 0; i < 16; ++i) b[i] = u(rng);
    sh::product(6, 1, a.data(), b.data(), ab.data());
    for (int s = 0; s < 200; ++s) {
        double d[3] = {u(rng), u(rng), u(rng)};
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (len < 0.1) continue;
        for (double& x : d) x /= len;
        EXPECT_NEAR(reconstruct(6, ab, d), reconstruct(6, a, d) * reconstruct(6, b, d), 1e-12) << s;
    }
}

}  // namespace
