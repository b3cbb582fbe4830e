// opal_prt_bake_diffuse against closed forms of diffuse PRT (Sloan, Kautz & Snyder 2002; the
// SIGGRAPH 2005 course "Precomputed Radiance Transfer: Theory and Practice"); each test states
// the identity it checks.
// Monte-Carlo tolerances are derived in each test from the estimator's variance (documented in
// opal_prt.h: N uniform hemisphere directions, jittered-stratified, whose variance is at most
// that of plain uniform sampling).
#include "common/test_meshes.h"
#include "prt/sh/sh.h"
#include "prt/sh/sh_lanes.h"

#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kConstantEnvL00 = 2.0 * std::sqrt(kPi);  // constant radiance 1

struct Mesh {
    std::vector<float> positions, normals, albedos;
    std::vector<uint32_t> indices;
    uint32_t vertices() const { return uint32_t(positions.size() / 3); }
};

opal_prt_bake_desc make_desc(const Mesh& mesh, uint32_t order, opal_prt_bake_mode mode, uint32_t rays) {
    opal_prt_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    d.header.size = sizeof(d);
    d.positions = mesh.positions.data();
    d.normals = mesh.normals.data();
    d.albedos = mesh.albedos.empty() ? nullptr : mesh.albedos.data();
    d.indices = mesh.indices.data();
    d.vertex_count = mesh.vertices();
    d.triangle_count = uint32_t(mesh.indices.size() / 3);
    d.order = order;
    d.mode = mode;
    d.rays_per_vertex = rays;
    d.seed = 12345;
    d.thread_count = 0;
    d.channels = 1;
    return d;
}

std::vector<float> bake(const opal_prt_bake_desc& d) {
    std::vector<float> out(size_t(d.vertex_count) * d.channels * d.order * d.order, -999.0f);
    const opal_result r = opal_prt_bake_diffuse(&d, out.data(), out.size());
    EXPECT_EQ(r, OPAL_OK) << opal_get_last_error_message();
    return out;
}

// A flat patch of three vertices, all with normal +z (unoccluded: nothing above it).
Mesh flat_triangle() {
    Mesh m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    m.indices = {0, 1, 2};
    return m;
}

// Unit icosphere (convex), normals = positions.
Mesh icosphere(int subdivisions) {
    const opal::tools::TestMesh sphere = opal::tools::icosphere(subdivisions);
    Mesh m;
    m.positions = sphere.positions;
    m.normals = sphere.normals;
    m.indices = sphere.indices;
    return m;
}

// The corner of the corner-furnace test: a floor (z = 0, normal +z) and a wall (x = 0, normal +x)
// crossing along the y axis, each reaching 1024 units out. Vertex rows are graded geometrically
// (0.25, 0.5, 1, ..., 1024) so the transfer is resolved near the corner line; each plane also has
// one row 0.125 beyond the crossing so no vertex lies on the other plane (a "+" cross section: the
// quadrant x > 0, z > 0 sees exactly the L-corner, and by symmetry every vertex sees an L-corner).
// Per-vertex albedo rho.
struct Corner {
    Mesh mesh;
    std::vector<uint32_t> probes;  // vertices at distance 1 and 2 from the corner line, |y| <= 2
};
Corner corner(float rho) {
    std::vector<float> grade;
    for (float g = 0.25f; g <= 1024.0f; g *= 2.0f) grade.push_back(g);
    std::vector<float> out = {-0.125f};
    out.insert(out.end(), grade.begin(), grade.end());
    std::vector<float> across;
    for (auto it = grade.rbegin(); it != grade.rend(); ++it) across.push_back(-*it);
    across.push_back(0.0f);
    across.insert(across.end(), grade.begin(), grade.end());
    Corner c;
    for (int plane = 0; plane < 2; ++plane) {
        const uint32_t base = c.mesh.vertices();
        for (size_t a = 0; a < out.size(); ++a)
            for (size_t b = 0; b < across.size(); ++b) {
                const float d = out[a], y = across[b];
                if (plane == 0) {
                    c.mesh.positions.insert(c.mesh.positions.end(), {d, y, 0.0f});
                    c.mesh.normals.insert(c.mesh.normals.end(), {0.0f, 0.0f, 1.0f});
                } else {
                    c.mesh.positions.insert(c.mesh.positions.end(), {0.0f, y, d});
                    c.mesh.normals.insert(c.mesh.normals.end(), {1.0f, 0.0f, 0.0f});
                }
                c.mesh.albedos.insert(c.mesh.albedos.end(), {rho, rho, rho});
                if ((d == 1.0f || d == 2.0f) && std::fabs(y) <= 2.0f)
                    c.probes.push_back(base + uint32_t(a * across.size() + b));
            }
        const uint32_t w = uint32_t(across.size());
        for (uint32_t a = 0; a + 1 < out.size(); ++a)
            for (uint32_t b = 0; b + 1 < w; ++b) {
                const uint32_t i = base + a * w + b;
                c.mesh.indices.insert(c.mesh.indices.end(), {i, i + 1, i + w, i + 1, i + w + 1, i + w});
            }
    }
    return c;
}

// Exit radiance under the constant environment of radiance 1: L = l_00 T_00.
double furnace(const std::vector<float>& transfer, uint32_t vertex, uint32_t order, uint32_t channels = 1,
               uint32_t channel = 0) {
    return kConstantEnvL00 * transfer[(size_t(vertex) * channels + channel) * order * order];
}

std::vector<float> sh_at(uint32_t order, const float dir[3]) {
    std::vector<float> y(order * order);
    EXPECT_EQ(opal_sh_evaluate(order, dir, y.data(), uint32_t(y.size())), OPAL_OK);
    return y;
}

// Clamped-cosine factors A_l / pi: the unshadowed transfer is (rho/pi) A_l y_lm(n).
const double kCosineOverPi[6] = {1.0, 2.0 / 3.0, 0.25, 0.0, -1.0 / 24.0, 0.0};

// Standard deviation, for N = 1 sample, of the estimator X_i = 2 rho z y_i(s) with s uniform on
// the hemisphere about +z: E[X^2] = (1/(2 pi)) integral 4 rho^2 z^2 y_i^2 ds, by a midpoint rule.
std::vector<double> per_sample_sigma(uint32_t order, double rho, const std::vector<double>& mean) {
    const int nt = 128, np = 256;
    std::vector<double> second(order * order, 0.0);
    for (int a = 0; a < nt; ++a) {
        const double theta = (a + 0.5) * (kPi / 2) / nt;
        for (int b = 0; b < np; ++b) {
            const double phi = (b + 0.5) * 2 * kPi / np;
            const float dir[3] = {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
                                  float(std::cos(theta))};
            const std::vector<float> y = sh_at(order, dir);
            const double ds = std::sin(theta) * (kPi / 2 / nt) * (2 * kPi / np);
            const double z = std::cos(theta);
            for (uint32_t i = 0; i < order * order; ++i) second[i] += 4 * rho * rho * z * z * y[i] * y[i] * ds;
        }
    }
    std::vector<double> sigma(order * order);
    for (uint32_t i = 0; i < order * order; ++i)
        sigma[i] = std::sqrt(std::max(0.0, second[i] / (2 * kPi) - mean[i] * mean[i]));
    return sigma;
}

// Unshadowed transfer at normal +z is rho {0.282095, 0.325735, 0.157696, 0, -0.035262}
// on the zonal coefficients and 0 elsewhere, within 5 sigma / sqrt(N).
TEST(PrtBake, UnshadowedTransferAtPlusZMatchesClosedForm) {
    const Mesh m = [] {
        Mesh t = flat_triangle();
        t.albedos = {0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f, 0.8f};
        return t;
    }();
    const uint32_t order = 5, rays = 4096;
    opal_prt_bake_desc d = make_desc(m, order, OPAL_PRT_BAKE_MODE_UNSHADOWED, rays);
    d.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
    const std::vector<float> t = bake(d);
    const double rho = 0.8;
    std::vector<double> expected(order * order, 0.0);
    const double zonal[5] = {0.282095, 0.325735, 0.157696, 0.0, -0.035262};
    for (int l = 0; l < 5; ++l) expected[l * l + l] = rho * zonal[l];
    const std::vector<double> sigma = per_sample_sigma(order, rho, expected);
    for (uint32_t v = 0; v < 3; ++v)
        for (uint32_t i = 0; i < order * order; ++i) {
            const double tolerance = 5.0 * sigma[i] / std::sqrt(double(rays)) + 1e-6;  // + the table's rounding
            EXPECT_NEAR(t[v * order * order + i], expected[i], tolerance) << "vertex " << v << " coefficient " << i;
        }
    EXPECT_LT(t[20], 0.0f);  // T_40 < 0: negative lobes are kept, nothing is clamped
}

// White furnace: L = l_00 T_00 = 2 rho mean(z): rho within 5 sigma, sigma = 2 rho sqrt(1/12 / N),
// at every order 2..6.
TEST(PrtBake, WhiteFurnaceGivesAlbedoAtEveryOrder) {
    Mesh m = flat_triangle();
    m.albedos.assign(9, 0.6f);
    const uint32_t rays = 1024;
    for (uint32_t order = 2; order <= 6; ++order) {
        opal_prt_bake_desc d = make_desc(m, order, OPAL_PRT_BAKE_MODE_SHADOWED, rays);
        d.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
        const std::vector<float> t = bake(d);
        const double tolerance = 5.0 * 2.0 * 0.6 * std::sqrt(1.0 / 12.0 / rays);
        for (uint32_t v = 0; v < 3; ++v) EXPECT_NEAR(furnace(t, v, order), 0.6, tolerance) << "order " << order;
    }
}

// On a convex mesh nothing is occluded, so shadowed = unshadowed and
// interreflected = shadowed (the same directions are drawn in every mode).
TEST(PrtBake, ConvexMeshShadowedEqualsUnshadowedEqualsInterreflected) {
    const Mesh m = icosphere(2);
    const uint32_t order = 3;
    const std::vector<float> unshadowed = bake(make_desc(m, order, OPAL_PRT_BAKE_MODE_UNSHADOWED, 64));
    const std::vector<float> shadowed = bake(make_desc(m, order, OPAL_PRT_BAKE_MODE_SHADOWED, 64));
    opal_prt_bake_desc d = make_desc(m, order, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 64);
    d.bounces = 2;
    const std::vector<float> inter = bake(d);
    // MC noise at 64 rays is ~0.02; identical samples leave only float rounding.
    for (size_t e = 0; e < unshadowed.size(); ++e) {
        ASSERT_NEAR(shadowed[e], unshadowed[e], 1e-6) << e;
        ASSERT_NEAR(inter[e], shadowed[e], 1e-6) << e;
    }
}

// Monte-Carlo convergence: the error against the analytic (rho/pi) A_l y_lm(n) falls at least as
// fast as 1/sqrt(N): 16x the rays cut the RMS error (over all 642 vertices and 9 coefficients) by
// >= 3 (1/sqrt(N) alone gives 4; stratification only makes it faster). The 16-ray error must also
// be of the size MC predicts (not already zero).
TEST(PrtBake, MonteCarloErrorShrinksAtLeastAsInverseSqrtN) {
    const Mesh m = icosphere(3);
    const uint32_t order = 3;
    auto rms_error = [&](uint32_t rays) {
        const std::vector<float> t = bake(make_desc(m, order, OPAL_PRT_BAKE_MODE_UNSHADOWED, rays));
        double sum = 0.0;
        for (uint32_t v = 0; v < m.vertices(); ++v) {
            const std::vector<float> y = sh_at(order, &m.normals[3 * v]);
            for (uint32_t l = 0; l < order; ++l)
                for (uint32_t i = l * l; i < (l + 1) * (l + 1); ++i) {
                    const double e = t[v * order * order + i] - kCosineOverPi[l] * y[i];
                    sum += e * e;
                }
        }
        return std::sqrt(sum / (m.vertices() * order * order));
    };
    const double coarse = rms_error(16), fine = rms_error(256);
    EXPECT_GT(coarse, 1e-3);
    EXPECT_LT(coarse, 0.1);
    EXPECT_GE(coarse / fine, 3.0) << coarse << " -> " << fine;
    std::printf("RMS error: 16 rays %.5f, 256 rays %.5f (ratio %.2f)\n", coarse, fine, coarse / fine);
}

// One set of corner bakes shared by the corner tests (rho = 0.5, B = 0, 1, 2).
struct CornerBakes {
    Corner scene = corner(0.5f);
    std::vector<float> by_bounces[3];
    CornerBakes() {
        for (uint32_t b = 0; b < 3; ++b) {
            opal_prt_bake_desc d = make_desc(scene.mesh, 2, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 1024);
            d.bounces = b;
            d.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
            by_bounces[b] = bake(d);
        }
    }
};
const CornerBakes& corner_bakes() {
    static const CornerBakes bakes;
    return bakes;
}

// Corner furnace: floor + perpendicular wall, constant env 1, rho = 0.5: after B bounces
// L = sum_{b<=B} (rho/2)^(b+1) = 0.25, 0.3125, 0.328125, within 1 % (mean over the 36 probe
// vertices at distance 1 and 2 from the corner; the finite 1024-unit planes miss < 0.2 %).
TEST(PrtBake, CornerFurnaceFollowsTheBounceSeries) {
    const CornerBakes& c = corner_bakes();
    const double expected[3] = {0.25, 0.3125, 0.328125};
    for (int b = 0; b < 3; ++b) {
        double mean = 0.0;
        for (uint32_t v : c.scene.probes) mean += furnace(c.by_bounces[b], v, 2);
        mean /= double(c.scene.probes.size());
        EXPECT_NEAR(mean, expected[b], 0.01 * expected[b]) << "bounces " << b;
        std::printf("corner furnace, %d bounce(s): %.6f (expected %.6f)\n", b, mean, expected[b]);
    }
    ASSERT_EQ(c.scene.probes.size(), 36u);  // 2 planes x 2 distances x 9 rows with |y| <= 2
}

// Bounce bounds: under constant env 1, shadowed <= interreflected <= unshadowed (= rho), the sum is
// monotone in B, and each bounce term is >= 0 and <= rho * the previous term's maximum (within the
// MC allowance 2 mean(z) <= 1 + 5 sigma, sigma = 2 sqrt(1/12 / N)).
TEST(PrtBake, BounceTermsAreBoundedAndMonotone) {
    const CornerBakes& c = corner_bakes();
    const uint32_t n = c.scene.mesh.vertices();
    const double slack = 1.0 + 5.0 * 2.0 * std::sqrt(1.0 / 12.0 / 1024.0);
    double previous_max = 0.0;
    for (int b = 0; b < 3; ++b) {
        double term_max = 0.0;
        for (uint32_t v = 0; v < n; ++v) {
            const double total = furnace(c.by_bounces[b], v, 2);
            const double term = b == 0 ? total : total - furnace(c.by_bounces[b - 1], v, 2);
            ASSERT_GE(term, 0.0) << "vertex " << v << " bounce " << b;
            ASSERT_LE(total, 0.5 * slack) << "vertex " << v << " bounce " << b;
            if (b > 0) {
                ASSERT_LE(term, 0.5 * previous_max * slack + 1e-6) << "vertex " << v << " bounce " << b;
            }
            term_max = std::max(term_max, term);
        }
        previous_max = term_max;
    }
    const std::vector<float> unshadowed = [&] {
        opal_prt_bake_desc d = make_desc(c.scene.mesh, 2, OPAL_PRT_BAKE_MODE_UNSHADOWED, 1024);
        d.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
        return bake(d);
    }();
    for (uint32_t v = 0; v < n; ++v) EXPECT_NEAR(furnace(unshadowed, v, 2), 0.5, 0.5 * (slack - 1.0));
}

// Exit radiance is linear in the light, negative radiance included: projecting
// M1 + a M2 (an equirect map with negative texels) and dotting with the baked transfer equals
// the same combination of the two separate results.
TEST(PrtBake, ExitRadianceIsLinearInTheLight) {
    const Corner c = corner(0.7f);
    const uint32_t order = 3, n2 = 9;
    opal_prt_bake_desc d = make_desc(c.mesh, order, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 32);
    d.bounces = 1;
    d.channels = 3;
    const std::vector<float> t = bake(d);
    const uint32_t w = 16, h = 8;
    std::vector<float> m1(w * h * 3), m2(w * h * 3), sum(w * h * 3);
    const float a = -0.7f;
    for (uint32_t k = 0; k < w * h * 3; ++k) {
        m1[k] = 1.0f + 0.5f * std::sin(0.37f * float(k));
        m2[k] = 2.0f * std::cos(0.91f * float(k)) - 0.5f;  // negative texels too
        sum[k] = m1[k] + a * m2[k];
    }
    auto project = [&](const std::vector<float>& map) {
        opal_sh_equirect_desc e;
        std::memset(&e, 0, sizeof(e));
        e.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
        e.header.size = sizeof(e);
        e.pixels = map.data();
        e.width = w;
        e.height = h;
        e.order = order;
        std::vector<float> l(3 * n2);
        EXPECT_EQ(opal_sh_project_equirect(&e, l.data(), uint32_t(l.size())), OPAL_OK);
        return l;
    };
    const std::vector<float> l1 = project(m1), l2 = project(m2), ls = project(sum);
    bool saw_negative = false;
    for (uint32_t v : c.probes)
        for (uint32_t ch = 0; ch < 3; ++ch) {
            double r1 = 0, r2 = 0, rs = 0;
            for (uint32_t i = 0; i < n2; ++i) {
                const float ti = t[(v * 3 + ch) * n2 + i];
                r1 += ti * l1[ch * n2 + i];
                r2 += ti * l2[ch * n2 + i];
                rs += ti * ls[ch * n2 + i];
            }
            EXPECT_NEAR(rs, r1 + a * r2, 1e-4 * (std::fabs(r1) + std::fabs(r2)));
            EXPECT_GT(std::fabs(r2), 1e-3);
            saw_negative = saw_negative || r2 < 0.0 || rs < 0.0;
        }
    // the map's mean radiance (-0.5 + small) makes the second light's response negative
    EXPECT_TRUE(saw_negative);
}

// Albedo factoring: the factored transfer times the vertex's rho equals the transfer baked with rho
// (0 bounces: exact, and independent of the albedos given; with bounces the gather-time albedo
// makes one multiply by the local rho correct, also with per-channel albedo).
TEST(PrtBake, FactoredAlbedoTimesRhoEqualsBakedAlbedo) {
    Corner c = corner(0.5f);
    for (size_t v = 0; v < c.mesh.vertices(); ++v) {  // coloured: floor (0.9, 0.5, 0.2), wall (0.3, 0.6, 1)
        const bool floor = c.mesh.normals[3 * v + 2] > 0.5f;
        const float rgb[3] = {floor ? 0.9f : 0.3f, floor ? 0.5f : 0.6f, floor ? 0.2f : 1.0f};
        for (int ch = 0; ch < 3; ++ch) c.mesh.albedos[3 * v + ch] = rgb[ch];
    }
    const uint32_t order = 3, n2 = 9;
    for (uint32_t bounces : {0u, 2u}) {
        opal_prt_bake_desc d = make_desc(c.mesh, order, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 32);
        d.bounces = bounces;
        d.channels = 3;
        const std::vector<float> factored = bake(d);
        d.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
        const std::vector<float> included = bake(d);
        for (uint32_t v = 0; v < c.mesh.vertices(); ++v)
            for (uint32_t ch = 0; ch < 3; ++ch)
                for (uint32_t i = 0; i < n2; ++i) {
                    const size_t e = (v * 3 + ch) * n2 + i;
                    ASSERT_NEAR(factored[e] * c.mesh.albedos[3 * v + ch], included[e], 1e-6f * (1 + std::fabs(included[e])))
                        << "bounces " << bounces << " vertex " << v;
                }
        if (bounces == 0) {
            d.flags = 0;
            d.albedos = nullptr;
            EXPECT_EQ(bake(d), factored);  // with no bounces the albedo is fully factored out
        } else {
            // Colour bleeding: the floor's factored blue (gathering the blue wall) exceeds its red.
            const uint32_t v = c.probes[0];
            EXPECT_GT(factored[(v * 3 + 2) * n2], factored[(v * 3 + 0) * n2] + 0.01f);
        }
    }
}

// The baker's float basis (four directions per call, the weight folded into the recurrence)
// against the double sh::evaluate, at every order: within a few float roundings of w y_i(s).
template <int kOrder>
void expect_lanes_match_double_basis() {
    namespace sh = opal::prt::sh;
    const sh::LaneTable table;
    for (int group = 0; group < 16; ++group) {
        sh::Float4 x, y, z, w;
        double dirs[4][3], weights[4];
        for (int lane = 0; lane < 4; ++lane) {
            // Spread over the whole sphere, poles included (group 0, lane 0 is +z).
            const int k = group * 4 + lane;
            const double cos_theta = 1.0 - 2.0 * k / 63.0, phi = 2.399963229728653 * k;
            const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
            const float d[3] = {float(sin_theta * std::cos(phi)), float(sin_theta * std::sin(phi)), float(cos_theta)};
            x[lane] = d[0];
            y[lane] = d[1];
            z[lane] = d[2];
            w[lane] = float(1.75 - 0.0625 * k);  // positive, zero and negative weights
            for (int a = 0; a < 3; ++a) dirs[lane][a] = d[a];
            weights[lane] = w[lane];
        }
        sh::Float4 sums[kOrder * kOrder] = {};
        sh::add_weighted_basis<kOrder>(table, x, y, z, w, sums);
        for (int lane = 0; lane < 4; ++lane) {
            double expected[sh::kMaxCoefficients];
            sh::evaluate(kOrder, dirs[lane][0], dirs[lane][1], dirs[lane][2], expected);
            for (int i = 0; i < kOrder * kOrder; ++i)
                ASSERT_NEAR(sums[i][lane], weights[lane] * expected[i], 5e-7 * (1.0 + std::fabs(weights[lane])))
                    << "order " << kOrder << " coefficient " << i << " direction " << group * 4 + lane;
        }
    }
}

TEST(PrtBake, FloatLaneBasisMatchesTheDoubleBasis) {
    expect_lanes_match_double_basis<2>();
    expect_lanes_match_double_basis<3>();
    expect_lanes_match_double_basis<4>();
    expect_lanes_match_double_basis<5>();
    expect_lanes_match_double_basis<6>();
}

TEST(PrtBake, OutputIsBitIdenticalForAnyThreadCount) {
    const Corner c = corner(0.8f);
    opal_prt_bake_desc d = make_desc(c.mesh, 4, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 24);
    d.bounces = 2;
    d.channels = 3;
    d.thread_count = 1;
    const std::vector<float> one = bake(d);
    d.thread_count = 2;
    const std::vector<float> two = bake(d);
    d.thread_count = 5;
    const std::vector<float> five = bake(d);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(one.data(), five.data(), one.size() * sizeof(float)), 0);
    d.seed = 777;  // and the seed matters
    EXPECT_NE(bake(d), one);
}

struct Progress {
    std::vector<float> seen;
    float cancel_at = 2.0f;  // cancel once fraction >= this
};
uint32_t on_progress(float fraction, void* user) {
    auto* p = static_cast<Progress*>(user);
    p->seen.push_back(fraction);
    return fraction >= p->cancel_at ? 1u : 0u;
}

TEST(PrtBake, ProgressReportsAndCancellationLeavesOutputUntouched) {
    const Corner c = corner(0.5f);
    opal_prt_bake_desc d = make_desc(c.mesh, 3, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 8);
    d.bounces = 2;
    d.progress = on_progress;
    d.thread_count = 1;  // the caller then reports after every chunk: a fixed number of calls
    Progress full;
    d.progress_user_data = &full;
    bake(d);
    ASSERT_GE(full.seen.size(), 3u);
    EXPECT_EQ(full.seen.front(), 0.0f);
    EXPECT_EQ(full.seen.back(), 1.0f);
    EXPECT_TRUE(std::is_sorted(full.seen.begin(), full.seen.end()));
    for (uint32_t threads : {1u, 2u})
        for (float cancel_at : {0.0f, 0.5f, 1.0f}) {
            Progress p;
            p.cancel_at = cancel_at;
            d.progress_user_data = &p;
            d.thread_count = threads;
            std::vector<float> out(size_t(d.vertex_count) * 9, 42.0f);
            EXPECT_EQ(opal_prt_bake_diffuse(&d, out.data(), out.size()), OPAL_ERROR_CANCELLED) << cancel_at;
            EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_CANCELLED)) << cancel_at;
            EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](float x) { return x == 42.0f; })) << cancel_at;
            if (threads != 1) continue;
            if (cancel_at == 0.0f) {
                EXPECT_EQ(p.seen.size(), 1u);  // stopped before any ray
            } else if (cancel_at < 1.0f) {
                EXPECT_LT(p.seen.size(), full.seen.size());
            } else {
                // stopped by the last chunk's 1.0, so the closing 1.0 is never sent
                EXPECT_EQ(p.seen.size(), full.seen.size() - 1);
            }
        }
}

TEST(PrtBake, RejectsBadInputNamingTheArgument) {
    Mesh m = flat_triangle();
    m.albedos.assign(9, 0.5f);
    std::vector<float> out(3 * 9, 42.0f);
    auto expect_invalid = [&](const opal_prt_bake_desc* desc, uint64_t count, const char* name, float* dst,
                              uint32_t id) {
        EXPECT_EQ(opal_prt_bake_diffuse(desc, dst, count), OPAL_ERROR_INVALID_ARGUMENT) << name;
        EXPECT_EQ(opal_get_last_message_id(), id) << name << ": " << opal_get_last_error_message();
        EXPECT_NE(std::string(opal_get_last_error_message()).find(name), std::string::npos)
            << name << ": " << opal_get_last_error_message();
        EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](float x) { return x == 42.0f; })) << name;
    };
    const opal_prt_bake_desc good = make_desc(m, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4);
    expect_invalid(nullptr, out.size(), "desc", out.data(), OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(&good, out.size(), "transfer_out", nullptr, OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(&good, out.size() - 1, "transfer_count", out.data(), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL);
    auto with = [&](auto&& change, const char* name, uint32_t id) {
        opal_prt_bake_desc d = good;
        change(d);
        expect_invalid(&d, out.size(), name, out.data(), id);
    };
    with([](opal_prt_bake_desc& d) { d.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC; },
         "desc", OPAL_MESSAGE_WRONG_STRUCT_TYPE);
    with([](opal_prt_bake_desc& d) { d.positions = nullptr; }, "desc->positions", OPAL_MESSAGE_NULL_ARGUMENT);
    with([](opal_prt_bake_desc& d) { d.normals = nullptr; }, "desc->normals", OPAL_MESSAGE_NULL_ARGUMENT);
    with([](opal_prt_bake_desc& d) { d.indices = nullptr; }, "desc->indices", OPAL_MESSAGE_NULL_ARGUMENT);
    with([](opal_prt_bake_desc& d) { d.vertex_count = 0; }, "desc->vertex_count", OPAL_MESSAGE_ZERO_SIZE);
    with([](opal_prt_bake_desc& d) { d.triangle_count = 0; }, "desc->triangle_count", OPAL_MESSAGE_ZERO_SIZE);
    with([](opal_prt_bake_desc& d) { d.order = 1; }, "desc->order", OPAL_MESSAGE_PRT_SH_ORDER);
    with([](opal_prt_bake_desc& d) { d.order = 7; }, "desc->order", OPAL_MESSAGE_PRT_SH_ORDER);
    with([](opal_prt_bake_desc& d) { d.mode = 3; }, "desc->mode", OPAL_MESSAGE_ENUM_OUT_OF_RANGE);
    with([](opal_prt_bake_desc& d) { d.rays_per_vertex = 0; }, "desc->rays_per_vertex", OPAL_MESSAGE_ZERO_SIZE);
    // SHADOWED takes no bounces.
    with([](opal_prt_bake_desc& d) { d.bounces = 1; },
         "desc->bounces", OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED);
    with([](opal_prt_bake_desc& d) { d.mode = OPAL_PRT_BAKE_MODE_INTERREFLECTED; d.bounces = 65; },
         "desc->bounces", OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES);
    with([](opal_prt_bake_desc& d) { d.channels = 2; }, "desc->channels", OPAL_MESSAGE_PRT_CHANNELS);
    with([](opal_prt_bake_desc& d) { d.flags = 2; }, "desc->flags", OPAL_MESSAGE_PRT_UNKNOWN_FLAGS);
    with([](opal_prt_bake_desc& d) { d.reserved = 1; }, "desc->reserved", OPAL_MESSAGE_RESERVED_NOT_ZERO);
    // Index 2 is now out of range.
    with([](opal_prt_bake_desc& d) { d.vertex_count = 2; },
         "desc->indices", OPAL_MESSAGE_PRT_TRIANGLE_INDEX);
    // Values inside the arrays.
    Mesh bad = m;
    bad.positions[4] = std::nanf("");
    expect_invalid([&] { static opal_prt_bake_desc d; d = make_desc(bad, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4); return &d; }(),
                   out.size(), "desc->positions", out.data(), OPAL_MESSAGE_NOT_FINITE);
    bad = m;
    bad.normals[3] = INFINITY;
    expect_invalid([&] { static opal_prt_bake_desc d; d = make_desc(bad, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4); return &d; }(),
                   out.size(), "desc->normals", out.data(), OPAL_MESSAGE_NOT_FINITE);
    bad = m;
    bad.normals[6] = bad.normals[7] = bad.normals[8] = 0.0f;
    expect_invalid([&] { static opal_prt_bake_desc d; d = make_desc(bad, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4); return &d; }(),
                   out.size(), "desc->normals", out.data(), OPAL_MESSAGE_ZERO_SIZE);
    bad = m;
    bad.albedos[2] = 1.5f;
    expect_invalid([&] { static opal_prt_bake_desc d; d = make_desc(bad, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4); return &d; }(),
                   out.size(), "desc->albedos", out.data(), OPAL_MESSAGE_PRT_ALBEDO);
    bad = m;
    bad.indices[1] = 3;
    expect_invalid([&] { static opal_prt_bake_desc d; d = make_desc(bad, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 4); return &d; }(),
                   out.size(), "desc->indices", out.data(), OPAL_MESSAGE_PRT_TRIANGLE_INDEX);
    // And the good desc works.
    EXPECT_EQ(opal_prt_bake_diffuse(&good, out.data(), out.size()), OPAL_OK);
}

}  // namespace
