// opal_prt_bake_probes / opal_prt_sample_probes against closed forms: trilinear interpolation
// reproduces node vectors exactly and fields linear in position, and a probe above a floor sees
// the upper hemisphere (the zonal coefficients of the cap of half-angle pi/2). The baked
// quantity is the SH projection of the visibility over the whole sphere, T_i = integral V y_i
// (see opal_prt.h).
//
// Monte-Carlo tolerance: the estimator is (4 pi / N) sum_j V(s_j) y_i(s_j) over N directions,
// each uniform on the sphere (jittered-stratified, which never has more variance than plain
// uniform sampling). With 0 <= V <= 1, Var(4 pi V y_i) <= (4 pi)^2 E[y_i^2] = 4 pi (y_i is
// orthonormal), so the standard deviation of a coefficient is at most sqrt(4 pi / N):
// 0.01385 at N = 65536. The tests allow 5 sigma of that bound.
#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kUnoccludedL00 = 2.0 * std::sqrt(kPi);  // 3.544908
constexpr uint32_t kRays = 65536;
const double kTolerance = 5.0 * std::sqrt(4.0 * kPi / kRays);  // 0.0692

struct Mesh {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
};

// The closed cube [-h, h]^3 (12 triangles).
Mesh box(float h) {
    Mesh m;
    for (int i = 0; i < 8; ++i) {
        m.positions.push_back(i & 1 ? h : -h);
        m.positions.push_back(i & 2 ? h : -h);
        m.positions.push_back(i & 4 ? h : -h);
    }
    const uint32_t quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& q : quads) {
        const uint32_t tri[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};
        m.indices.insert(m.indices.end(), tri, tri + 6);
    }
    return m;
}

// The square z = 0, |x|, |y| <= h (2 triangles).
Mesh floor_quad(float h) {
    Mesh m;
    m.positions = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

opal_prt_probe_bake_desc make_desc(const Mesh* mesh, uint32_t nx, uint32_t ny, uint32_t nz, uint32_t order,
                                   uint32_t rays) {
    opal_prt_probe_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_PROBE_BAKE_DESC;
    d.header.size = sizeof(d);
    if (mesh) {
        d.positions = mesh->positions.data();
        d.indices = mesh->indices.data();
        d.vertex_count = uint32_t(mesh->positions.size() / 3);
        d.triangle_count = uint32_t(mesh->indices.size() / 3);
    }
    d.grid.cell_size[0] = d.grid.cell_size[1] = d.grid.cell_size[2] = 1.0f;
    d.grid.count[0] = nx;
    d.grid.count[1] = ny;
    d.grid.count[2] = nz;
    d.grid.order = order;
    d.rays_per_probe = rays;
    d.seed = 777;
    d.thread_count = 0;
    return d;
}

size_t floats(const opal_prt_probe_bake_desc& d) {
    return size_t(d.grid.count[0]) * d.grid.count[1] * d.grid.count[2] * d.grid.order * d.grid.order;
}

std::vector<float> bake(const opal_prt_probe_bake_desc& d) {
    std::vector<float> out(floats(d), -999.0f);
    const opal_result r = opal_prt_bake_probes(&d, out.data(), out.size());
    EXPECT_EQ(r, OPAL_OK) << opal_get_last_error_message();
    return out;
}

// ---- trilinear interpolation --------------------------------------------------------------

// A synthetic grid (power-of-two spacing so node coordinates are exact) whose node vectors are
// an affine function of position per coefficient: v_i(p) = a_i + b_i . p.
struct LinearField {
    opal_prt_probe_grid_info info;
    std::vector<float> values;
    double a[16], b[16][3];
    double at(int i, const double p[3]) const { return a[i] + b[i][0] * p[0] + b[i][1] * p[1] + b[i][2] * p[2]; }
};

LinearField linear_field() {
    LinearField f;
    std::memset(&f.info, 0, sizeof(f.info));
    const float origin[3] = {-1.0f, 0.5f, 2.0f}, cell[3] = {0.5f, 0.25f, 2.0f};
    const uint32_t count[3] = {4, 3, 5};
    for (int a = 0; a < 3; ++a) {
        f.info.origin[a] = origin[a];
        f.info.cell_size[a] = cell[a];
        f.info.count[a] = count[a];
    }
    f.info.order = 4;
    // Small dyadic coefficients: every node value is exact in float.
    for (int i = 0; i < 16; ++i) {
        f.a[i] = 0.25 * (i - 7);
        f.b[i][0] = 0.5 * ((i % 3) - 1);
        f.b[i][1] = 0.125 * (i % 5);
        f.b[i][2] = -0.25 * (i % 2);
    }
    for (uint32_t z = 0; z < count[2]; ++z)
        for (uint32_t y = 0; y < count[1]; ++y)
            for (uint32_t x = 0; x < count[0]; ++x) {
                const double p[3] = {origin[0] + x * cell[0], origin[1] + y * cell[1], origin[2] + z * cell[2]};
                for (int i = 0; i < 16; ++i) f.values.push_back(float(f.at(i, p)));
            }
    return f;
}

TEST(PrtProbe, InterpolationReproducesNodesExactly) {
    const LinearField f = linear_field();
    // Perturb the values so the node check does not rely on linearity.
    std::vector<float> values = f.values;
    for (size_t e = 0; e < values.size(); ++e) values[e] += float((e * 37) % 11) * 0.0625f;
    float out[16];
    for (uint32_t z = 0; z < f.info.count[2]; ++z)
        for (uint32_t y = 0; y < f.info.count[1]; ++y)
            for (uint32_t x = 0; x < f.info.count[0]; ++x) {
                const float p[3] = {f.info.origin[0] + x * f.info.cell_size[0], f.info.origin[1] + y * f.info.cell_size[1],
                                    f.info.origin[2] + z * f.info.cell_size[2]};
                ASSERT_EQ(opal_prt_sample_probes(values.data(), &f.info, p, out, 16), OPAL_OK)
                    << opal_get_last_error_message();
                const size_t node = x + f.info.count[0] * (y + f.info.count[1] * size_t(z));
                for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], values[node * 16 + i]) << x << y << z << " i " << i;
            }
}

TEST(PrtProbe, InterpolationReproducesLinearFields) {
    const LinearField f = linear_field();
    float out[16];
    int checked = 0;
    for (int s = 0; s < 200; ++s) {
        // Deterministic points spread over the grid's box [-1, 0.5] x [0.5, 1] x [2, 10].
        const double u = std::fmod(0.6180339887 * s, 1.0), v = std::fmod(0.7548776662 * s, 1.0),
                     w = std::fmod(0.5698402910 * s, 1.0);
        const float p[3] = {float(-1.0 + 1.5 * u), float(0.5 + 0.5 * v), float(2.0 + 8.0 * w)};
        ASSERT_EQ(opal_prt_sample_probes(f.values.data(), &f.info, p, out, 16), OPAL_OK);
        const double pd[3] = {p[0], p[1], p[2]};
        for (int i = 0; i < 16; ++i) {
            const double expected = f.at(i, pd);
            EXPECT_NEAR(out[i], expected, 1e-6 * (1.0 + std::fabs(expected))) << "point " << s << " i " << i;
        }
        ++checked;
    }
    EXPECT_EQ(checked, 200);
    // Outside the box the position is clamped: the value at the nearest boundary point.
    const float outside[3] = {-5.0f, 0.75f, 50.0f};
    const double clamped[3] = {-1.0, 0.75, 10.0};
    ASSERT_EQ(opal_prt_sample_probes(f.values.data(), &f.info, outside, out, 16), OPAL_OK);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i], f.at(i, clamped), 1e-6 * (1.0 + std::fabs(f.at(i, clamped))));
}

TEST(PrtProbe, SingleNodeAxisIsConstant) {
    opal_prt_probe_grid_info info;
    std::memset(&info, 0, sizeof(info));
    info.cell_size[0] = info.cell_size[1] = info.cell_size[2] = 1.0f;
    info.count[0] = 2;
    info.count[1] = 1;
    info.count[2] = 1;
    info.order = 2;
    const float values[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    const float p[3] = {0.25f, 3.0f, -2.0f};
    float out[4];
    ASSERT_EQ(opal_prt_sample_probes(values, &info, p, out, 4), OPAL_OK);
    for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(out[i], 0.75f * float(i) + 0.25f * float(4 + i));
}

// ---- baking ---------------------------------------------------------------------------------

TEST(PrtProbe, EmptySceneIsUnoccluded) {
    const Mesh far_box = box(1.0f);
    Mesh moved = far_box;
    for (size_t e = 0; e < moved.positions.size(); e += 3) moved.positions[e] += 1e4f;  // far away, behind +x
    for (const Mesh* mesh : {static_cast<const Mesh*>(nullptr), static_cast<const Mesh*>(&moved)}) {
        opal_prt_probe_bake_desc d = make_desc(mesh, 2, 2, 2, 5, kRays);
        const std::vector<float> out = bake(d);
        for (size_t node = 0; node < 8; ++node) {
            EXPECT_NEAR(out[node * 25], kUnoccludedL00, mesh ? 1e-3 : 1e-5) << "node " << node;
            for (int i = 1; i < 25; ++i) EXPECT_NEAR(out[node * 25 + i], 0.0, kTolerance) << "node " << node << " i " << i;
        }
    }
}

TEST(PrtProbe, InsideClosedBoxIsFullyOccluded) {
    const Mesh cube = box(1.0f);
    opal_prt_probe_bake_desc d = make_desc(&cube, 3, 3, 3, 3, 256);
    for (int a = 0; a < 3; ++a) {
        d.grid.origin[a] = -0.5f;
        d.grid.cell_size[a] = 0.5f;  // nodes at -0.5, 0, 0.5: all inside
    }
    const std::vector<float> out = bake(d);
    for (size_t e = 0; e < out.size(); ++e) EXPECT_EQ(out[e], 0.0f) << e;
    // A node outside sees the box as a partial occluder: 0 < T_00 < 2 sqrt(pi).
    d.grid.count[0] = d.grid.count[1] = d.grid.count[2] = 1;
    d.grid.origin[0] = 3.0f;
    const std::vector<float> outside = bake(d);
    EXPECT_GT(outside[0], 0.0f);
    EXPECT_LT(outside[0], kUnoccludedL00 - 0.1);
}

TEST(PrtProbe, AboveFloorSeesUpperHemisphere) {
    const Mesh floor = floor_quad(1e4f);
    opal_prt_probe_bake_desc d = make_desc(&floor, 2, 2, 2, 5, kRays);
    d.grid.origin[0] = d.grid.origin[1] = -0.5f;
    d.grid.origin[2] = 0.01f;
    d.grid.cell_size[2] = 0.02f;
    const std::vector<float> out = bake(d);
    const double zonal[5] = {std::sqrt(kPi), 1.534990, 0.0, -0.586184, 0.0};  // cap of pi/2 about +z
    for (size_t node = 0; node < 8; ++node)
        for (int l = 0; l < 5; ++l)
            for (int m = -l; m <= l; ++m) {
                const double expected = m == 0 ? zonal[l] : 0.0;
                EXPECT_NEAR(out[node * 25 + l * l + l + m], expected, kTolerance)
                    << "node " << node << " l " << l << " m " << m;
            }
}

TEST(PrtProbe, DeterministicForAnyThreadCount) {
    const Mesh cube = box(1.0f);
    opal_prt_probe_bake_desc d = make_desc(&cube, 5, 4, 3, 4, 200);
    for (int a = 0; a < 3; ++a) {
        d.grid.origin[a] = -2.0f;
        d.grid.cell_size[a] = 0.9f;
    }
    d.thread_count = 1;
    const std::vector<float> one = bake(d);
    d.thread_count = 2;
    const std::vector<float> two = bake(d);
    d.thread_count = 7;
    const std::vector<float> seven = bake(d);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(one.data(), seven.data(), one.size() * sizeof(float)), 0);
    d.seed = 778;
    const std::vector<float> other = bake(d);
    EXPECT_NE(std::memcmp(one.data(), other.data(), one.size() * sizeof(float)), 0);
}

struct Progress {
    int calls = 0;
    int cancel_at = -1;  // cancel on this call (0-based); -1 = never
    bool cancel_at_end = false;  // cancel on the final report (fraction 1)
    float first = -1.0f, last = -1.0f;
};

uint32_t on_progress(float fraction, void* user) {
    Progress* p = static_cast<Progress*>(user);
    if (p->calls == 0) p->first = fraction;
    p->last = fraction;
    if (p->cancel_at_end && fraction == 1.0f) return 1u;
    return p->calls++ == p->cancel_at ? 1u : 0u;
}

TEST(PrtProbe, ProgressAndCancellation) {
    const Mesh cube = box(1.0f);
    opal_prt_probe_bake_desc d = make_desc(&cube, 8, 8, 8, 3, 16);
    d.thread_count = 2;
    Progress done;
    d.progress = on_progress;
    d.progress_user_data = &done;
    std::vector<float> out(floats(d), -999.0f);
    ASSERT_EQ(opal_prt_bake_probes(&d, out.data(), out.size()), OPAL_OK);
    EXPECT_EQ(done.first, 0.0f);
    EXPECT_EQ(done.last, 1.0f);
    EXPECT_GE(done.calls, 3);
    for (int cancel_at : {0, 1, -1}) {
        Progress p;
        p.cancel_at = cancel_at;
        p.cancel_at_end = cancel_at == -1;
        d.progress_user_data = &p;
        std::vector<float> untouched(floats(d), -999.0f);
        EXPECT_EQ(opal_prt_bake_probes(&d, untouched.data(), untouched.size()), OPAL_ERROR_CANCELLED) << cancel_at;
        for (float v : untouched) ASSERT_EQ(v, -999.0f) << "cancelled at call " << cancel_at;
    }
}

// ---- bad input --------------------------------------------------------------------------------

void expect_invalid(opal_result r, const char* needle, uint32_t id) {
    EXPECT_EQ(r, OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), id) << needle << ": " << opal_get_last_error_message();
    EXPECT_NE(std::string(opal_get_last_error_message()).find(needle), std::string::npos)
        << "message: " << opal_get_last_error_message() << " (expected " << needle << ")";
}

TEST(PrtProbe, BakeBadInputIsNamed) {
    const Mesh cube = box(1.0f);
    const opal_prt_probe_bake_desc good = make_desc(&cube, 2, 2, 2, 3, 16);
    std::vector<float> out(floats(good), -999.0f);
    const uint64_t n = out.size();
    auto run = [&](const opal_prt_probe_bake_desc& d) { return opal_prt_bake_probes(&d, out.data(), n); };
    opal_prt_probe_bake_desc d;

    expect_invalid(opal_prt_bake_probes(nullptr, out.data(), n), "desc", OPAL_MESSAGE_NULL_ARGUMENT);
    d = good; d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    expect_invalid(run(d), "desc", OPAL_MESSAGE_WRONG_STRUCT_TYPE);
    d = good; d.header.next = &good; expect_invalid(run(d), "desc->header.next", OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT);
    d = good; d.positions = nullptr; expect_invalid(run(d), "desc->positions", OPAL_MESSAGE_NULL_ARGUMENT);
    d = good; d.indices = nullptr; expect_invalid(run(d), "desc->indices", OPAL_MESSAGE_NULL_ARGUMENT);
    d = good; d.vertex_count = 0; expect_invalid(run(d), "desc->vertex_count", OPAL_MESSAGE_ZERO_SIZE);
    d = good; d.vertex_count = 7; expect_invalid(run(d), "triangle", OPAL_MESSAGE_PRT_TRIANGLE_INDEX);
    d = good; d.grid.order = 1; expect_invalid(run(d), "desc->grid.order", OPAL_MESSAGE_PRT_SH_ORDER);
    d = good; d.grid.order = 7; expect_invalid(run(d), "desc->grid.order", OPAL_MESSAGE_PRT_SH_ORDER);
    d = good; d.grid.count[1] = 0; expect_invalid(run(d), "desc->grid.count[1]", OPAL_MESSAGE_ZERO_SIZE);
    d = good; d.grid.count[0] = d.grid.count[1] = d.grid.count[2] = 1024;
    expect_invalid(run(d), "desc->grid.count", OPAL_MESSAGE_PRT_PROBE_GRID_TOO_LARGE);
    d = good; d.grid.cell_size[2] = 0.0f;
    expect_invalid(run(d), "desc->grid.cell_size[2]", OPAL_MESSAGE_PRT_PROBE_CELL_SIZE);
    d = good; d.grid.cell_size[0] = -1.0f;
    expect_invalid(run(d), "desc->grid.cell_size[0]", OPAL_MESSAGE_PRT_PROBE_CELL_SIZE);
    d = good; d.grid.cell_size[1] = NAN; expect_invalid(run(d), "desc->grid.cell_size[1]", OPAL_MESSAGE_NOT_FINITE);
    d = good; d.grid.origin[2] = INFINITY; expect_invalid(run(d), "desc->grid.origin[2]", OPAL_MESSAGE_NOT_FINITE);
    d = good; d.rays_per_probe = 0; expect_invalid(run(d), "desc->rays_per_probe", OPAL_MESSAGE_ZERO_SIZE);
    d = good; d.reserved = 1; expect_invalid(run(d), "desc->reserved", OPAL_MESSAGE_RESERVED_NOT_ZERO);
    expect_invalid(opal_prt_bake_probes(&good, nullptr, n), "out", OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(opal_prt_bake_probes(&good, out.data(), n - 1), "out_count", OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL);
    Mesh bad = cube;
    bad.positions[4] = NAN;
    d = make_desc(&bad, 2, 2, 2, 3, 16); expect_invalid(run(d), "desc->positions[4]", OPAL_MESSAGE_NOT_FINITE);
    for (float v : out) ASSERT_EQ(v, -999.0f);  // failures write nothing
    // An empty scene needs no mesh pointers at all.
    d = make_desc(nullptr, 2, 2, 2, 3, 16);
    EXPECT_EQ(run(d), OPAL_OK) << opal_get_last_error_message();
}

TEST(PrtProbe, SampleBadInputIsNamed) {
    const LinearField f = linear_field();
    const float p[3] = {0, 0.75f, 3};
    float out[16];
    expect_invalid(opal_prt_sample_probes(nullptr, &f.info, p, out, 16), "grid", OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(opal_prt_sample_probes(f.values.data(), nullptr, p, out, 16), "info", OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(opal_prt_sample_probes(f.values.data(), &f.info, nullptr, out, 16),
                   "position", OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(opal_prt_sample_probes(f.values.data(), &f.info, p, nullptr, 16), "out", OPAL_MESSAGE_NULL_ARGUMENT);
    expect_invalid(opal_prt_sample_probes(f.values.data(), &f.info, p, out, 15),
                   "out_count", OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL);
    const float nan_p[3] = {0, NAN, 3};
    expect_invalid(opal_prt_sample_probes(f.values.data(), &f.info, nan_p, out, 16),
                   "position[1]", OPAL_MESSAGE_NOT_FINITE);
    opal_prt_probe_grid_info info = f.info;
    info.order = 9;
    expect_invalid(opal_prt_sample_probes(f.values.data(), &info, p, out, 16), "info.order", OPAL_MESSAGE_PRT_SH_ORDER);
    info = f.info;
    info.count[2] = 0;
    expect_invalid(opal_prt_sample_probes(f.values.data(), &info, p, out, 16), "info.count[2]", OPAL_MESSAGE_ZERO_SIZE);
    info = f.info;
    info.cell_size[0] = 0.0f;
    expect_invalid(opal_prt_sample_probes(f.values.data(), &info, p, out, 16),
                   "info.cell_size[0]", OPAL_MESSAGE_PRT_PROBE_CELL_SIZE);
}

}  // namespace
