// opal_prt_bake_glossy and opal_prt_glossy_lobe against closed forms and independent quadrature
// (transfer matrices: Sloan, Kautz & Snyder 2002 and the SIGGRAPH 2005 course "Precomputed
// Radiance Transfer: Theory and Practice"; CPCA: Sloan, Hall, Hart & Snyder 2003). Reference
// matrices are integrals of y_j y_i over regions of the sphere, computed here by a fine midpoint
// rule in (z, phi) with this file's own SH evaluation through opal_sh_evaluate (exact to ~1e-6,
// far below the Monte-Carlo tolerances).
#include "common/test_meshes.h"

#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

namespace {

struct Mesh {
    std::vector<float> positions, normals, albedos;
    std::vector<uint32_t> indices;
    uint32_t vertices() const { return uint32_t(positions.size() / 3); }
};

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

constexpr double kPi = 3.14159265358979323846;
const double kConstantL00 = 2.0 * std::sqrt(kPi);

opal_prt_glossy_bake_desc make_desc(const Mesh& mesh, uint32_t n, uint32_t m, opal_prt_bake_mode mode, uint32_t rays) {
    opal_prt_glossy_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC;
    d.header.size = sizeof(d);
    d.positions = mesh.positions.data();
    d.normals = mesh.normals.data();
    d.albedos = mesh.albedos.empty() ? nullptr : mesh.albedos.data();
    d.indices = mesh.indices.data();
    d.vertex_count = mesh.vertices();
    d.triangle_count = uint32_t(mesh.indices.size() / 3);
    d.light_order = n;
    d.transfer_order = m;
    d.mode = mode;
    d.rays_per_vertex = rays;
    d.seed = 99;
    d.thread_count = 0;
    d.channels = 1;
    return d;
}

size_t output_size(const opal_prt_glossy_bake_desc& d) {
    return size_t(d.vertex_count) * d.channels * d.transfer_order * d.transfer_order * d.light_order * d.light_order;
}

std::vector<float> bake(const opal_prt_glossy_bake_desc& d) {
    std::vector<float> out(output_size(d), -999.0f);
    const opal_result r = opal_prt_bake_glossy(&d, out.data(), out.size());
    EXPECT_EQ(r, OPAL_OK) << opal_get_last_error_message();
    return out;
}

// integral over {s : inside(s)} of y_j(s) y_i(s) ds for j < m^2, i < n^2 (row-major m^2 x n^2),
// times weight(s).
std::vector<double> region_matrix(uint32_t n, uint32_t m, const std::function<double(const double*)>& weight) {
    const int Z = 600, P = 600;
    const uint32_t n2 = n * n, m2 = m * m;
    std::vector<double> out(size_t(m2) * n2, 0.0);
    float y[36];
    for (int a = 0; a < Z; ++a) {
        const double z = -1.0 + (a + 0.5) * 2.0 / Z;
        const double r = std::sqrt(1.0 - z * z);
        for (int b = 0; b < P; ++b) {
            const double phi = (b + 0.5) * 2.0 * kPi / P;
            const double s[3] = {r * std::cos(phi), r * std::sin(phi), z};
            const double w = weight(s);
            if (w == 0.0) continue;
            const float dir[3] = {float(s[0]), float(s[1]), float(s[2])};
            opal_sh_evaluate(n, dir, y, 36);
            const double dw = w * (2.0 / Z) * (2.0 * kPi / P);
            for (uint32_t j = 0; j < m2; ++j)
                for (uint32_t i = 0; i < n2; ++i) out[j * n2 + i] += dw * double(y[j]) * double(y[i]);
        }
    }
    return out;
}

double max_abs_difference(const float* baked, const std::vector<double>& reference) {
    double worst = 0.0;
    for (size_t e = 0; e < reference.size(); ++e) worst = std::max(worst, std::fabs(double(baked[e]) - reference[e]));
    return worst;
}

double rms_difference(const float* baked, const std::vector<double>& reference) {
    double sum = 0.0;
    for (size_t e = 0; e < reference.size(); ++e) sum += std::pow(double(baked[e]) - reference[e], 2);
    return std::sqrt(sum / double(reference.size()));
}

// The normalised clamped cosine and the closed forms of the lobe's factors:
// G_0 = 1, G_1 = (e+1)/(e+2), G_2 = e/(e+3); e = 1 gives A_l / pi = 1, 2/3, 1/4, 0, -1/24, 0;
// e = 0 (uniform hemisphere) gives 1, 1/2, 0, -1/8, 0, 1/16; a non-integer exponent matches
// quadrature of (e+1) t^e P_l(t).
TEST(PrtGlossy, LobeFactorsClosedForms) {
    float g[6];
    ASSERT_EQ(opal_prt_glossy_lobe(6, 1.0f, g, 6), OPAL_OK);
    const double cosine[6] = {1.0, 2.0 / 3.0, 0.25, 0.0, -1.0 / 24.0, 0.0};
    for (int l = 0; l < 6; ++l) EXPECT_NEAR(g[l], cosine[l], 1e-7) << "l " << l;
    ASSERT_EQ(opal_prt_glossy_lobe(6, 0.0f, g, 6), OPAL_OK);
    const double uniform[6] = {1.0, 0.5, 0.0, -0.125, 0.0, 0.0625};
    for (int l = 0; l < 6; ++l) EXPECT_NEAR(g[l], uniform[l], 1e-7) << "l " << l;
    for (float e : {2.0f, 8.3f, 50.0f, 1000.0f}) {
        ASSERT_EQ(opal_prt_glossy_lobe(6, e, g, 6), OPAL_OK);
        EXPECT_NEAR(g[0], 1.0, 1e-6);
        EXPECT_NEAR(g[1], (e + 1.0) / (e + 2.0), 1e-6);
        EXPECT_NEAR(g[2], e / (e + 3.0), 1e-6);
        // Quadrature of (e+1) t^e P_l(t) over [0, 1] (Legendre recurrence).
        const int steps = 200000;
        double q[6] = {};
        for (int k = 0; k < steps; ++k) {
            const double t = (k + 0.5) / steps;
            double p0 = 1.0, p1 = t;
            const double w = (e + 1.0) * std::pow(t, double(e)) / steps;
            q[0] += w * p0;
            q[1] += w * p1;
            for (int l = 1; l < 5; ++l) {
                const double p2 = ((2 * l + 1) * t * p1 - l * p0) / (l + 1);
                q[l + 1] += w * p2;
                p0 = p1;
                p1 = p2;
            }
        }
        for (int l = 0; l < 6; ++l) EXPECT_NEAR(g[l], q[l], 2e-4) << "e " << e << " l " << l;
    }
}

// Orthonormality: an unoccluded vertex's direct matrix is the hemisphere matrix
// H(n) = integral_{n.s > 0} y_j y_i, and H(+z) + H(-z) is the identity restricted to the first
// m^2 rows; the Monte-Carlo error shrinks like O(1/sqrt N).
TEST(PrtGlossy, UnoccludedIsHemisphereMatrixAndConverges) {
    Mesh up = flat_triangle();
    Mesh down = up;
    for (size_t v = 0; v < 3; ++v) down.normals[3 * v + 2] = -1.0f;
    const auto upper = region_matrix(4, 3, [](const double* s) { return s[2] > 0.0 ? 1.0 : 0.0; });
    double previous_rms = 0.0;
    for (uint32_t rays : {256u, 16384u}) {
        for (auto mode : {OPAL_PRT_BAKE_MODE_UNSHADOWED, OPAL_PRT_BAKE_MODE_SHADOWED}) {
            const auto t_up = bake(make_desc(up, 4, 3, mode, rays));
            const auto t_down = bake(make_desc(down, 4, 3, mode, rays));
            double rms = 0.0;
            for (uint32_t v = 0; v < 3; ++v) {
                const float* a = t_up.data() + size_t(v) * 9 * 16;
                rms += rms_difference(a, upper) / 3.0;
                EXPECT_LT(max_abs_difference(a, upper), rays < 1000 ? 0.08 : 0.012) << "rays " << rays;
                const float* b = t_down.data() + size_t(v) * 9 * 16;
                for (uint32_t j = 0; j < 9; ++j)
                    for (uint32_t i = 0; i < 16; ++i)
                        EXPECT_NEAR(double(a[j * 16 + i]) + b[j * 16 + i], i == j ? 1.0 : 0.0, rays < 1000 ? 0.1 : 0.015)
                            << "rays " << rays << " (" << j << ", " << i << ")";
            }
            if (rays > 1000 && mode == OPAL_PRT_BAKE_MODE_SHADOWED) {
                EXPECT_LT(rms * 4.0, previous_rms) << "64x the rays must cut the error by well over 4 (expected 8)";
            }
            if (rays < 1000) previous_rms = rms;
        }
    }
}

// Constant environment over an unoccluded vertex viewed along its normal (r = n): the
// transferred radiance is the sky hemisphere and L_out = sum_l G_l z_l sqrt((2l+1)/(4 pi)),
// exactly 1 for e = 1 at every order (a white sky hemisphere through the normalised cosine),
// and the SH-truncated lobe constant for e = 8.
TEST(PrtGlossy, ConstantLightLobeConstant) {
    const Mesh mesh = flat_triangle();
    const double zonal[5] = {std::sqrt(kPi), 1.534990, 0.0, -0.586184, 0.0};
    for (float e : {1.0f, 8.0f}) {
        opal_prt_glossy_bake_desc d = make_desc(mesh, 5, 5, OPAL_PRT_BAKE_MODE_SHADOWED, 4096);
        d.flags = OPAL_PRT_GLOSSY_APPLY_LOBE;
        d.exponent = e;
        const auto t = bake(d);
        float g[5];
        ASSERT_EQ(opal_prt_glossy_lobe(5, e, g, 5), OPAL_OK);
        double expected = 0.0;
        for (int l = 0; l < 5; ++l) expected += g[l] * zonal[l] * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi));
        if (e == 1.0f) {
            EXPECT_NEAR(expected, 1.0, 1e-6);
        }
        const float normal[3] = {0, 0, 1};
        float y[25];
        ASSERT_EQ(opal_sh_evaluate(5, normal, y, 25), OPAL_OK);
        for (uint32_t v = 0; v < 3; ++v) {
            double out = 0.0;
            for (uint32_t j = 0; j < 25; ++j) out += y[j] * t[size_t(v) * 625 + j * 25 + 0] * kConstantL00;
            EXPECT_NEAR(out, expected, 5e-3) << "e " << e << " vertex " << v;
        }
    }
}

// On a convex mesh nothing is occluded above the tangent plane, so SHADOWED equals
// UNSHADOWED and INTERREFLECTED equals SHADOWED, bit for bit (the same directions).
TEST(PrtGlossy, ConvexShadowedEqualsUnshadowed) {
    const Mesh sphere = icosphere(2);
    const auto unshadowed = bake(make_desc(sphere, 3, 3, OPAL_PRT_BAKE_MODE_UNSHADOWED, 256));
    const auto shadowed = bake(make_desc(sphere, 3, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 256));
    opal_prt_glossy_bake_desc d = make_desc(sphere, 3, 3, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 256);
    d.bounces = 2;
    const auto bounced = bake(d);
    EXPECT_EQ(std::memcmp(unshadowed.data(), shadowed.data(), shadowed.size() * 4), 0);
    EXPECT_EQ(std::memcmp(bounced.data(), shadowed.data(), shadowed.size() * 4), 0);
}

// A vertex on a tiny wall patch (normal +x) 0.01 above a 200 x 200 floor (normal +z, albedo
// rho): the floor hides the half of its hemisphere below the horizon, so the direct matrix is
// the quarter-sphere matrix integral_{x > 0, z > 0} y_j y_i; with one bounce the floor sends back
// its diffuse exit radiance (rho times the light for an unoccluded floor), so under constant
// light (T l)_j = 2 sqrt(pi) [integral_{x>0,z>0} y_j y_0 + rho integral_{x>0,z<0} y_j y_0].
Mesh wall_over_floor(float rho) {
    Mesh m;
    m.positions = {-100, -100, 0, 100, -100, 0, 100, 100, 0, -100, 100, 0,
                   0, 0, 0.01f, 0, 0.001f, 0.01f, 0, 0, 0.011f};
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1, 0, 0};
    m.indices = {0, 1, 2, 0, 2, 3, 4, 5, 6};
    for (int v = 0; v < 7; ++v) m.albedos.insert(m.albedos.end(), {rho, rho, rho});
    return m;
}

TEST(PrtGlossy, OccludedByFloorMatchesQuarterSphere) {
    const Mesh mesh = wall_over_floor(0.5f);
    const auto quarter = region_matrix(3, 3, [](const double* s) { return s[0] > 0.0 && s[2] > 0.0 ? 1.0 : 0.0; });
    const auto t = bake(make_desc(mesh, 3, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 16384));
    EXPECT_LT(max_abs_difference(t.data() + 4 * 81, quarter), 0.015);
    // The floor's own vertices only see the upper hemisphere.
    const auto upper = region_matrix(3, 3, [](const double* s) { return s[2] > 0.0 ? 1.0 : 0.0; });
    EXPECT_LT(max_abs_difference(t.data() + 0 * 81, upper), 0.015);

    const auto lit = region_matrix(3, 3, [](const double* s) {
        return s[0] <= 0.0 ? 0.0 : s[2] > 0.0 ? 1.0 : 0.5;
    });
    opal_prt_glossy_bake_desc d = make_desc(mesh, 3, 3, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 16384);
    d.bounces = 1;
    for (uint32_t channels : {1u, 3u}) {
        d.channels = channels;
        const auto b = bake(d);
        for (uint32_t c = 0; c < channels; ++c) {
            const float* matrix = b.data() + (size_t(4) * channels + c) * 81;
            for (uint32_t j = 0; j < 9; ++j)
                EXPECT_NEAR(matrix[j * 9 + 0] * kConstantL00, lit[j * 9 + 0] * kConstantL00, 0.03)
                    << "channels " << channels << " row " << j;
        }
    }
}

// Light linearity with negative lights: y(r)^T M (l1 + a l2) =
// y(r)^T M l1 + a y(r)^T M l2 (no clamping anywhere in the transfer).
TEST(PrtGlossy, LightLinearity) {
    const Mesh mesh = wall_over_floor(0.8f);
    opal_prt_glossy_bake_desc d = make_desc(mesh, 4, 3, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 1024);
    d.bounces = 1;
    const auto t = bake(d);
    std::vector<double> l1(16), l2(16);
    for (int i = 0; i < 16; ++i) {
        l1[i] = std::sin(1.7 * i + 0.3);
        l2[i] = -std::cos(0.9 * i);
    }
    const double a = -2.5;
    const float dir[3] = {0.2f, 0.4f, 0.89f};
    float y[9];
    ASSERT_EQ(opal_sh_evaluate(3, dir, y, 9), OPAL_OK);
    for (uint32_t v = 0; v < 7; ++v) {
        auto render = [&](const std::vector<double>& l) {
            double out = 0.0;
            for (int j = 0; j < 9; ++j)
                for (int i = 0; i < 16; ++i) out += y[j] * double(t[size_t(v) * 144 + j * 16 + i]) * l[i];
            return out;
        };
        std::vector<double> sum(16);
        for (int i = 0; i < 16; ++i) sum[i] = l1[i] + a * l2[i];
        EXPECT_NEAR(render(sum), render(l1) + a * render(l2), 1e-9);
    }
}

// Determinism: 1, 2 and 3 threads give bit-identical matrices (RGB, two bounces).
TEST(PrtGlossy, DeterministicAcrossThreadCounts) {
    Mesh mesh = icosphere(2);
    for (float& p : mesh.positions) p *= 0.5f;
    const Mesh floor = wall_over_floor(0.6f);
    const uint32_t base = mesh.vertices();
    for (int v = 0; v < 4; ++v) {
        mesh.positions.insert(mesh.positions.end(), {floor.positions[3 * v] * 0.05f, floor.positions[3 * v + 1] * 0.05f, -0.6f});
        mesh.normals.insert(mesh.normals.end(), {0, 0, 1});
    }
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    mesh.albedos.clear();
    for (uint32_t v = 0; v < mesh.vertices(); ++v) mesh.albedos.insert(mesh.albedos.end(), {0.9f, 0.5f, 0.2f});
    opal_prt_glossy_bake_desc d = make_desc(mesh, 3, 2, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 64);
    d.bounces = 2;
    d.channels = 3;
    d.thread_count = 1;
    const auto one = bake(d);
    for (uint32_t threads : {2u, 3u}) {
        d.thread_count = threads;
        const auto many = bake(d);
        EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * 4), 0) << threads << " threads";
    }
}

// Cancellation at any progress call returns CANCELLED with out untouched; progress runs from 0
// to 1 and never decreases, including through the bounce's diffuse pre-pass.
TEST(PrtGlossy, CancelLeavesOutputUntouched) {
    const Mesh mesh = icosphere(2);
    struct State {
        int calls = 0, cancel_at = -1;
        std::vector<float> fractions;
    };
    auto callback = [](float fraction, void* user) -> uint32_t {
        auto* st = static_cast<State*>(user);
        st->fractions.push_back(fraction);
        return st->calls++ == st->cancel_at ? 1u : 0u;
    };
    opal_prt_glossy_bake_desc d = make_desc(mesh, 3, 3, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 16);
    d.bounces = 2;
    d.thread_count = 1;
    d.progress = callback;
    State full;
    d.progress_user_data = &full;
    bake(d);
    ASSERT_GE(full.calls, 4);
    EXPECT_EQ(full.fractions.front(), 0.0f);
    EXPECT_EQ(full.fractions.back(), 1.0f);
    for (size_t i = 1; i < full.fractions.size(); ++i) EXPECT_LE(full.fractions[i - 1], full.fractions[i]) << i;
    for (int at : {0, 2, full.calls / 2, full.calls - 1}) {
        State st;
        st.cancel_at = at;
        d.progress_user_data = &st;
        std::vector<float> out(output_size(d), -5.0f);
        EXPECT_EQ(opal_prt_bake_glossy(&d, out.data(), out.size()), OPAL_ERROR_CANCELLED) << at;
        for (float x : out) ASSERT_EQ(x, -5.0f);
    }
}

// Bad input: each case names the argument and writes nothing.
TEST(PrtGlossy, BadInputIsRejected) {
    Mesh mesh = flat_triangle();
    const opal_prt_glossy_bake_desc good = make_desc(mesh, 3, 2, OPAL_PRT_BAKE_MODE_SHADOWED, 16);
    std::vector<float> out(output_size(good), -5.0f);
    auto expect_error = [&](const opal_prt_glossy_bake_desc& d, const char* needle, uint32_t id,
                            uint64_t count = 0) {
        EXPECT_EQ(opal_prt_bake_glossy(&d, out.data(), count ? count : out.size()), OPAL_ERROR_INVALID_ARGUMENT)
            << needle;
        EXPECT_EQ(opal_get_last_message_id(), id) << needle << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), needle), nullptr) << opal_get_last_error_message();
        for (float x : out) ASSERT_EQ(x, -5.0f);
    };
    EXPECT_EQ(opal_prt_bake_glossy(nullptr, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    opal_prt_glossy_bake_desc d = good;
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    expect_error(d, "desc", OPAL_MESSAGE_WRONG_STRUCT_TYPE);
    d = good;
    d.positions = nullptr;
    expect_error(d, "desc->positions", OPAL_MESSAGE_NULL_ARGUMENT);
    d = good;
    d.vertex_count = 0;
    expect_error(d, "desc->vertex_count", OPAL_MESSAGE_ZERO_SIZE);
    d = good;
    d.light_order = 7;
    expect_error(d, "desc->light_order", OPAL_MESSAGE_PRT_SH_ORDER);
    d = good;
    d.transfer_order = 4;
    expect_error(d, "desc->transfer_order", OPAL_MESSAGE_PRT_GLOSSY_TRANSFER_ORDER);
    d = good;
    d.transfer_order = 1;
    expect_error(d, "desc->transfer_order", OPAL_MESSAGE_PRT_GLOSSY_TRANSFER_ORDER);
    d = good;
    d.mode = 3;
    expect_error(d, "desc->mode", OPAL_MESSAGE_ENUM_OUT_OF_RANGE);
    d = good;
    d.rays_per_vertex = 0;
    expect_error(d, "desc->rays_per_vertex", OPAL_MESSAGE_ZERO_SIZE);
    d = good;
    d.bounces = 1;
    expect_error(d, "desc->bounces", OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED);
    d = good;
    d.mode = OPAL_PRT_BAKE_MODE_INTERREFLECTED;
    d.bounces = OPAL_PRT_BAKE_MAX_BOUNCES + 1;
    expect_error(d, "desc->bounces", OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES);
    d = good;
    d.flags = 2;
    expect_error(d, "desc->flags", OPAL_MESSAGE_PRT_UNKNOWN_FLAGS);
    d = good;
    d.exponent = 3.0f;
    expect_error(d, "desc->exponent", OPAL_MESSAGE_PRT_GLOSSY_EXPONENT_WITHOUT_LOBE);
    d = good;
    d.flags = OPAL_PRT_GLOSSY_APPLY_LOBE;
    d.exponent = -1.0f;
    expect_error(d, "desc->exponent", OPAL_MESSAGE_PRT_GLOSSY_EXPONENT);
    d.exponent = NAN;
    expect_error(d, "desc->exponent", OPAL_MESSAGE_NOT_FINITE);
    d = good;
    d.channels = 2;
    expect_error(d, "desc->channels", OPAL_MESSAGE_PRT_CHANNELS);
    d = good;
    d.reserved = 1;
    expect_error(d, "desc->reserved", OPAL_MESSAGE_RESERVED_NOT_ZERO);
    Mesh bad = mesh;
    bad.positions[4] = INFINITY;
    d = good;
    d.positions = bad.positions.data();
    expect_error(d, "desc->positions[4]", OPAL_MESSAGE_NOT_FINITE);
    bad = mesh;
    bad.normals[3] = bad.normals[4] = bad.normals[5] = 0.0f;
    d = good;
    d.normals = bad.normals.data();
    expect_error(d, "vertex 1 has a zero normal", OPAL_MESSAGE_ZERO_SIZE);
    bad = mesh;
    bad.albedos = {0.5f, 0.5f, 0.5f, 0.5f, 1.5f, 0.5f, 0.5f, 0.5f, 0.5f};
    d = good;
    d.albedos = bad.albedos.data();
    expect_error(d, "desc->albedos", OPAL_MESSAGE_PRT_ALBEDO);
    bad = mesh;
    bad.indices[2] = 3;
    d = good;
    d.indices = bad.indices.data();
    expect_error(d, "triangle 0 corner 2", OPAL_MESSAGE_PRT_TRIANGLE_INDEX);
    expect_error(good, "out_count", OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, out.size() - 1);
    EXPECT_EQ(opal_prt_bake_glossy(&good, nullptr, out.size()), OPAL_ERROR_INVALID_ARGUMENT);

    float g[6] = {-5, -5, -5, -5, -5, -5};
    EXPECT_EQ(opal_prt_glossy_lobe(1, 1.0f, g, 6), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_SH_ORDER));
    EXPECT_EQ(opal_prt_glossy_lobe(7, 1.0f, g, 6), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_glossy_lobe(4, INFINITY, g, 6), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_glossy_lobe(4, 2e5f, g, 6), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_GLOSSY_EXPONENT));
    EXPECT_EQ(opal_prt_glossy_lobe(4, 1.0f, g, 3), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "out_count"), nullptr);
    EXPECT_EQ(opal_prt_glossy_lobe(4, 1.0f, nullptr, 4), OPAL_ERROR_INVALID_ARGUMENT);
    for (float x : g) EXPECT_EQ(x, -5.0f);
}

// CPCA error identities on real baked data: glossy matrices of a sphere above a floor
// (order 3 -> 3, mono, 81 floats per vertex) compressed by CPCA. With the clustering fixed (that
// of the N = 0 run) the error is non-increasing in N and 0 at N = 81; the numbers are printed
// for the record (relative error = E / sum |x - global mean|^2).
TEST(PrtGlossy, CpcaOfBakedGlossyMesh) {
    Mesh mesh = icosphere(2);
    for (size_t v = 0; v < mesh.vertices(); ++v) mesh.positions[3 * v + 2] += 1.25f;
    const uint32_t base = mesh.vertices();
    const int grid = 9;
    for (int a = 0; a < grid; ++a)
        for (int b = 0; b < grid; ++b) {
            mesh.positions.insert(mesh.positions.end(), {-4.0f + 8.0f * a / (grid - 1), -4.0f + 8.0f * b / (grid - 1), 0.0f});
            mesh.normals.insert(mesh.normals.end(), {0, 0, 1});
        }
    for (int a = 0; a + 1 < grid; ++a)
        for (int b = 0; b + 1 < grid; ++b) {
            const uint32_t i = base + uint32_t(a * grid + b);
            mesh.indices.insert(mesh.indices.end(), {i, i + grid, i + grid + 1, i, i + grid + 1, i + 1});
        }
    const auto t = bake(make_desc(mesh, 3, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 1024));
    const uint32_t S = mesh.vertices(), D = 81;
    double mean[81] = {}, energy = 0.0;
    for (uint32_t s = 0; s < S; ++s)
        for (uint32_t e = 0; e < D; ++e) mean[e] += t[s * D + e] / double(S);
    for (uint32_t s = 0; s < S; ++s)
        for (uint32_t e = 0; e < D; ++e) energy += std::pow(t[s * D + e] - mean[e], 2);

    auto compress = [&](uint32_t K, uint32_t N, uint32_t iterations, const uint32_t* ids, std::vector<uint32_t>* ids_out) {
        opal_prt_cpca_desc d;
        std::memset(&d, 0, sizeof(d));
        d.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC;
        d.header.size = sizeof(d);
        d.vectors = t.data();
        d.initial_cluster_ids = ids;
        d.sample_count = S;
        d.dimension = D;
        d.cluster_count = K;
        d.pca_count = N;
        d.iterations = iterations;
        d.seed = 3;
        std::vector<float> means(size_t(K) * D), bases(size_t(K) * N * D + 1), weights(size_t(S) * N + 1);
        std::vector<uint32_t> cluster_ids(S);
        opal_prt_cpca_output o;
        std::memset(&o, 0, sizeof(o));
        o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
        o.header.size = sizeof(o);
        o.means = means.data();
        o.means_count = means.size();
        o.bases = bases.data();
        o.bases_count = bases.size();
        o.cluster_ids = cluster_ids.data();
        o.cluster_ids_count = S;
        o.weights = weights.data();
        o.weights_count = weights.size();
        EXPECT_EQ(opal_prt_cpca_compress(&d, &o), OPAL_OK) << opal_get_last_error_message();
        if (ids_out) *ids_out = cluster_ids;
        return o.total_error;
    };
    std::printf("CPCA of %u baked glossy matrices (order 3 -> 3, 81 floats), total energy %.4f\n", S, energy);
    for (uint32_t K : {1u, 8u}) {
        std::vector<uint32_t> vq;
        compress(K, 0, 10, nullptr, &vq);
        double previous = 1e300;
        for (uint32_t N : {0u, 1u, 2u, 4u, 8u, 81u}) {
            const double fixed = compress(K, N, 0, vq.data(), nullptr);
            const double iterated = compress(K, N, K == 1 ? 0 : 4, nullptr, nullptr);
            std::printf("  K=%2u N=%2u  fixed VQ clusters E=%10.5f (%.5f)  iterative CPCA E=%10.5f (%.5f)\n", K, N,
                        fixed, fixed / energy, iterated, iterated / energy);
            EXPECT_LE(fixed, previous * (1.0 + 1e-9) + 1e-12) << "K " << K << " N " << N;
            previous = fixed;
            if (N == 81) {
                EXPECT_NEAR(fixed, 0.0, 1e-9 * energy);
            }
        }
    }
}

}  // namespace
