// The SH toolkit through the C ABI (opal_prt.h): closed-form values of real spherical harmonics
// (the SIGGRAPH 2005 course "Precomputed Radiance Transfer: Theory and Practice"; each test names
// the identity it checks) in float precision, and bad input on every function.
#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
const float kNan = std::numeric_limits<float>::quiet_NaN();

void expect_rejected(opal_result result, uint32_t id, const char* argument) {
    EXPECT_EQ(result, OPAL_ERROR_INVALID_ARGUMENT) << argument;
    EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
    EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
        << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
}

// Diffuse exit radiance (rho = 1) of channel-0 light coefficients at a normal, via the API.
double exit_radiance(uint32_t order, const float* light, const float normal[3]) {
    std::vector<float> e(order * order), y(order * order);
    EXPECT_EQ(opal_sh_convolve_clamped_cosine(order, 1, light, e.data(), order * order), OPAL_OK);
    EXPECT_EQ(opal_sh_evaluate(order, normal, y.data(), order * order), OPAL_OK);
    double sum = 0.0;
    for (uint32_t i = 0; i < order * order; ++i) sum += double(e[i]) * y[i];
    return sum / kPi;
}

// Order n has n^2 coefficients.
TEST(PrtShApi, CoefficientCount) {
    for (uint32_t order = 2; order <= 6; ++order) {
        uint32_t count = 0;
        ASSERT_EQ(opal_sh_coefficient_count(order, &count), OPAL_OK);
        EXPECT_EQ(count, order * order);
    }
}

TEST(PrtShApi, EvaluateUsesPositiveConstantsAndNormalises) {
    const float d[3] = {0.0f, 0.0f, 2.0f};  // normalised to +Z
    float y[4];
    ASSERT_EQ(opal_sh_evaluate(2, d, y, 4), OPAL_OK);
    EXPECT_NEAR(y[0], 0.282095, 1e-6);
    EXPECT_NEAR(y[2], 0.488603, 1e-6);
    const float xy[3] = {0.6f, 0.8f, 0.0f};
    ASSERT_EQ(opal_sh_evaluate(2, xy, y, 4), OPAL_OK);
    EXPECT_NEAR(y[1], 0.488603 * 0.8, 1e-6);
    EXPECT_NEAR(y[3], 0.488603 * 0.6, 1e-6);
}

// A constant map of radiance 1 projects to l_00 = 2 sqrt(pi) through equirect and cube maps, and
// the exact cube texel solid angles sum to 4 pi through the solid-angle query.
TEST(PrtShApi, ConstantMaps) {
    const uint32_t w = 64, h = 32, stride = w * 3 + 5;
    std::vector<float> pixels(size_t(stride) * h, kNan);  // padding stays NaN: never read
    for (uint32_t r = 0; r < h; ++r)
        for (uint32_t i = 0; i < w * 3; ++i) pixels[r * stride + i] = 1.0f;
    opal_sh_equirect_desc desc{};
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = pixels.data();
    desc.width = w;
    desc.height = h;
    desc.row_stride = stride;
    desc.order = 3;
    float out[27];
    ASSERT_EQ(opal_sh_project_equirect(&desc, out, 27), OPAL_OK) << opal_get_last_error_message();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[c * 9], 3.544908, 1e-6);

    const uint32_t size = 16;
    std::vector<float> face(size * size * 3, 1.0f);
    opal_sh_cubemap_desc cube{};
    cube.header.type = OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC;
    cube.header.size = sizeof(cube);
    for (auto& f : cube.faces) f = face.data();
    cube.size = size;
    cube.order = 2;
    float sh[12];
    ASSERT_EQ(opal_sh_project_cubemap(&cube, sh, 12), OPAL_OK) << opal_get_last_error_message();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sh[c * 4], 3.544908, 1e-6);

    for (uint32_t s : {1u, 4u, 32u}) {
        double sum = 0.0;
        for (uint32_t r = 0; r < s; ++r)
            for (uint32_t c = 0; c < s; ++c) {
                float a = 0.0f;
                ASSERT_EQ(opal_sh_cubemap_texel_solid_angle(s, c, r, &a), OPAL_OK);
                sum += a;
            }
        EXPECT_NEAR(6.0 * sum, 4.0 * kPi, 1e-5) << s;
    }
}

// Sky hemisphere through the API; ground radiance fills the other half.
TEST(PrtShApi, SkyHemisphere) {
    const float up[3] = {0, 0, 1}, down[3] = {0, 0, -1}, side[3] = {1, 0, 0};
    const float sky[3] = {1, 0.5f, 0}, ground[3] = {0, 0, 0};
    float l[3 * 36];
    for (uint32_t order = 2; order <= 6; ++order) {
        ASSERT_EQ(opal_sh_project_hemisphere(order, up, sky, ground, l, 3 * 36), OPAL_OK);
        EXPECT_NEAR(l[0], std::sqrt(kPi), 1e-6);
        EXPECT_NEAR(exit_radiance(order, l, up), 1.0, 1e-6) << order;
        EXPECT_NEAR(exit_radiance(order, l, down), 0.0, 1e-6) << order;
        EXPECT_NEAR(exit_radiance(order, l, side), 0.5, 1e-6) << order;
        EXPECT_NEAR(l[order * order], 0.5 * std::sqrt(kPi), 1e-6);  // green channel
    }
    const float white[3] = {1, 1, 1};
    ASSERT_EQ(opal_sh_project_hemisphere(4, up, white, white, l, 48), OPAL_OK);
    EXPECT_NEAR(l[0], 2.0 * std::sqrt(kPi), 1e-6);  // sky + ground = constant
    for (int i = 1; i < 16; ++i) EXPECT_NEAR(l[i], 0.0, 1e-6);
}

// Directional light (the ringing values), order 3 and 5.
TEST(PrtShApi, DirectionalLight) {
    const float psi[3] = {0.6f, 0.0f, 0.8f}, minus[3] = {-0.6f, 0.0f, -0.8f}, side[3] = {0, 1, 0};
    const float white[3] = {1, 1, 1};
    float l[3 * 25];
    ASSERT_EQ(opal_sh_project_directional(3, psi, white, l, 27), OPAL_OK);
    EXPECT_NEAR(exit_radiance(3, l, psi), 17.0 / 16.0 / kPi, 1e-6);
    EXPECT_NEAR(exit_radiance(3, l, side), 3.0 / 32.0 / kPi, 1e-6);
    EXPECT_NEAR(exit_radiance(3, l, minus), 1.0 / 16.0 / kPi, 1e-6);
    ASSERT_EQ(opal_sh_project_directional(5, psi, white, l, 75), OPAL_OK);
    EXPECT_NEAR(exit_radiance(5, l, psi), 31.0 / 32.0 / kPi, 1e-6);
}

// Cap closed forms: an axis-aligned cap, and a sphere light (r = 1, d = 3) as a cap.
TEST(PrtShApi, CapAndSphere) {
    const float z[3] = {0, 0, 1}, white[3] = {1, 1, 1};
    float l[3 * 25];
    const float tau = 0.9f;
    ASSERT_EQ(opal_sh_project_cap(5, z, tau, white, l, 75), OPAL_OK);
    const double c = std::cos(double(tau));
    EXPECT_NEAR(l[0], 1.772454 * (1 - c), 1e-5);
    EXPECT_NEAR(l[2], 1.534990 * (1 - c * c), 1e-5);
    EXPECT_NEAR(l[6], -1.981664 * c * c * c + 1.981664 * c, 1e-5);
    for (int i : {1, 3, 4, 5, 7, 8}) EXPECT_NEAR(l[i], 0.0, 1e-7);

    const float center[3] = {0, 0, 3};
    ASSERT_EQ(opal_sh_project_sphere(2, center, 1.0f, white, l, 12), OPAL_OK);
    EXPECT_NEAR(l[0], 0.101368, 1e-6);
    EXPECT_NEAR(l[2], 0.170554, 1e-6);
    // Along +X the same values move to coefficient 3.
    const float cx[3] = {3, 0, 0};
    ASSERT_EQ(opal_sh_project_sphere(2, cx, 1.0f, white, l, 12), OPAL_OK);
    EXPECT_NEAR(l[3], 0.170554, 1e-6);
    EXPECT_NEAR(l[2], 0.0, 1e-7);
}

// Rotation through the API: band 1 is the permuted matrix, zonal rotation agrees.
TEST(PrtShApi, Rotation) {
    // 90 degrees about +Z: x -> y, y -> -x. Column-major.
    const float r[9] = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    const float d[3] = {1, 0, 0}, rd[3] = {0, 1, 0};
    float in[3 * 25], out[3 * 25], expected[25];
    for (int c = 0; c < 3; ++c) ASSERT_EQ(opal_sh_evaluate(5, d, in + c * 25, 25), OPAL_OK);
    ASSERT_EQ(opal_sh_rotate(5, r, 3, in, out, 75), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_sh_evaluate(5, rd, expected, 25), OPAL_OK);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 25; ++i) EXPECT_NEAR(out[c * 25 + i], expected[i], 1e-6) << i;
    // In place.
    ASSERT_EQ(opal_sh_rotate(5, r, 3, in, in, 75), OPAL_OK);
    for (int i = 0; i < 75; ++i) EXPECT_EQ(in[i], out[i]);

    const float zonal[4] = {0.886227f, 1.023327f, 0.495416f, 0.0f};
    const float axis[3] = {0, 3, 4};
    float rotated[16], lobe[16] = {}, moved[16];
    ASSERT_EQ(opal_sh_rotate_zonal(4, zonal, axis, rotated, 16), OPAL_OK);
    for (int l = 0; l < 4; ++l) lobe[l * l + l] = zonal[l];
    // Rotation taking +Z to (0, 0.6, 0.8): about +X by -asin(0.6).
    const double a = -std::asin(0.6);
    const float rx[9] = {1, 0, 0, 0, float(std::cos(a)), float(std::sin(a)), 0, float(-std::sin(a)), float(std::cos(a))};
    ASSERT_EQ(opal_sh_rotate(4, rx, 1, lobe, moved, 16), OPAL_OK) << opal_get_last_error_message();
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(moved[i], rotated[i], 1e-6) << i;
}

// Irradiance convolution through the API: constant env 1 gives E = pi at any normal.
TEST(PrtShApi, ConstantIrradiance) {
    float l[36] = {float(2.0 * std::sqrt(kPi))};
    const float normals[3][3] = {{0, 0, 1}, {0.6f, -0.8f, 0}, {-0.48f, 0.6f, -0.64f}};
    for (const auto& n : normals) EXPECT_NEAR(exit_radiance(6, l, n) * kPi, kPi, 1e-5);
}

TEST(PrtShApi, ConvertPhaseAndWindows) {
    const float d[3] = {0.48f, -0.6f, 0.64f};
    float y[9], cs[9];
    ASSERT_EQ(opal_sh_evaluate(3, d, y, 9), OPAL_OK);
    ASSERT_EQ(opal_sh_convert_phase(3, 1, y, cs, 9), OPAL_OK);
    EXPECT_NEAR(cs[1], -0.488603 * d[1], 1e-6);
    EXPECT_NEAR(cs[3], -0.488603 * d[0], 1e-6);
    EXPECT_EQ(cs[2], y[2]);

    const float ones[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    float out[9], lambda = -1.0f;
    ASSERT_EQ(opal_sh_apply_window(3, 1, OPAL_SH_WINDOW_HANN, 0.0f, ones, out, 9, &lambda), OPAL_OK);
    EXPECT_FLOAT_EQ(out[0], 1.0f);
    EXPECT_FLOAT_EQ(out[2], 0.75f);
    EXPECT_FLOAT_EQ(out[8], 0.25f);
    EXPECT_EQ(lambda, 0.0f);
    ASSERT_EQ(opal_sh_apply_window(3, 1, OPAL_SH_WINDOW_LANCZOS, 3.0f, ones, out, 9, nullptr), OPAL_OK);
    EXPECT_NEAR(out[1], 3.0 * std::sin(kPi / 3) / kPi, 1e-6);
    // Deringing a directional light at +Z: lambda > 0, no more negative lobe at -Z's ring.
    const float z[3] = {0, 0, 1};
    float light[9], dering[9];
    ASSERT_EQ(opal_sh_evaluate(3, z, light, 9), OPAL_OK);
    ASSERT_EQ(opal_sh_apply_window(3, 1, OPAL_SH_WINDOW_DERING, 0.0f, light, dering, 9, &lambda), OPAL_OK);
    EXPECT_GT(lambda, 0.0f);
    const float ring[3] = {0.979796f, 0.0f, -0.2f};  // t = -0.2, the undamped minimum
    float yr[9];
    ASSERT_EQ(opal_sh_evaluate(3, ring, yr, 9), OPAL_OK);
    double before = 0.0, after = 0.0;
    for (int i = 0; i < 9; ++i) before += double(light[i]) * yr[i], after += double(dering[i]) * yr[i];
    EXPECT_LT(before, -0.1);
    EXPECT_GE(after, -1e-4);
}

TEST(PrtShApi, BadInput) {
    float out[3 * 36];
    uint32_t count = 0;
    const float z[3] = {0, 0, 1}, zero[3] = {0, 0, 0}, nan3[3] = {kNan, 0, 1}, white[3] = {1, 1, 1};
    expect_rejected(opal_sh_coefficient_count(7, &count), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_sh_coefficient_count(1, &count), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_sh_coefficient_count(3, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "count");
    expect_rejected(opal_sh_evaluate(3, nullptr, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "direction");
    expect_rejected(opal_sh_evaluate(3, zero, out, 9), OPAL_MESSAGE_ZERO_SIZE, "direction");
    expect_rejected(opal_sh_evaluate(3, nan3, out, 9), OPAL_MESSAGE_NOT_FINITE, "direction");
    expect_rejected(opal_sh_evaluate(3, z, nullptr, 9), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_sh_evaluate(3, z, out, 8), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count");
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "needs 9"), nullptr) << opal_get_last_error_message();

    expect_rejected(opal_sh_project_directional(3, z, white, out, 26), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count");
    expect_rejected(opal_sh_project_directional(3, z, nan3, out, 27), OPAL_MESSAGE_NOT_FINITE, "intensity");
    expect_rejected(opal_sh_project_cap(3, zero, 0.5f, white, out, 27), OPAL_MESSAGE_ZERO_SIZE, "axis");
    expect_rejected(opal_sh_project_cap(3, z, 0.0f, white, out, 27), OPAL_MESSAGE_PRT_SH_HALF_ANGLE, "half_angle");
    expect_rejected(opal_sh_project_cap(3, z, 4.0f, white, out, 27), OPAL_MESSAGE_PRT_SH_HALF_ANGLE, "half_angle");
    expect_rejected(opal_sh_project_cap(3, z, kNan, white, out, 27), OPAL_MESSAGE_NOT_FINITE, "half_angle");
    const float near_center[3] = {0, 0, 0.5f};
    expect_rejected(opal_sh_project_sphere(3, near_center, 1.0f, white, out, 27), OPAL_MESSAGE_PRT_SH_INSIDE_SPHERE, "radius");
    expect_rejected(opal_sh_project_sphere(3, z, -1.0f, white, out, 27), OPAL_MESSAGE_PRT_SH_RADIUS, "radius");
    expect_rejected(opal_sh_project_sphere(3, nullptr, 1.0f, white, out, 27), OPAL_MESSAGE_NULL_ARGUMENT, "center");
    expect_rejected(opal_sh_project_hemisphere(3, z, white, nullptr, out, 27), OPAL_MESSAGE_NULL_ARGUMENT, "ground");
    expect_rejected(opal_sh_project_hemisphere(0, z, white, white, out, 27), OPAL_MESSAGE_PRT_SH_ORDER, "order");

    const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const float scaled[9] = {1.01f, 0, 0, 0, 1, 0, 0, 0, 1};
    const float mirror[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
    float in[27] = {};
    expect_rejected(opal_sh_rotate(3, scaled, 1, in, out, 9), OPAL_MESSAGE_PRT_SH_NOT_ROTATION, "rotation");
    expect_rejected(opal_sh_rotate(3, mirror, 1, in, out, 9), OPAL_MESSAGE_PRT_SH_NOT_ROTATION, "rotation");
    expect_rejected(opal_sh_rotate(3, nullptr, 1, in, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "rotation");
    expect_rejected(opal_sh_rotate(3, identity, 2, in, out, 18), OPAL_MESSAGE_PRT_CHANNELS, "channels");
    expect_rejected(opal_sh_rotate(3, identity, 3, in, out, 26), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "count");
    expect_rejected(opal_sh_rotate(3, identity, 1, nullptr, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "in");
    in[4] = kNan;
    expect_rejected(opal_sh_rotate(3, identity, 1, in, out, 9), OPAL_MESSAGE_NOT_FINITE, "in[4]");
    expect_rejected(opal_sh_convolve_clamped_cosine(3, 1, in, out, 9), OPAL_MESSAGE_NOT_FINITE, "in[4]");
    in[4] = 0.0f;
    expect_rejected(opal_sh_convolve_clamped_cosine(3, 1, in, nullptr, 9), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_sh_apply_window(3, 1, 4, 0.0f, in, out, 9, nullptr), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "window");
    expect_rejected(opal_sh_apply_window(3, 1, 1, -1.0f, in, out, 9, nullptr), OPAL_MESSAGE_PRT_SH_WINDOW_WIDTH, "width");
    expect_rejected(opal_sh_convert_phase(7, 1, in, out, 49), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_sh_rotate_zonal(3, nullptr, z, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "zonal");
    expect_rejected(opal_sh_cubemap_texel_solid_angle(0, 0, 0, out), OPAL_MESSAGE_ZERO_SIZE, "size");
    expect_rejected(opal_sh_cubemap_texel_solid_angle(4, 4, 0, out), OPAL_MESSAGE_PRT_SH_TEXEL_OUT_OF_RANGE, "column");

    // Images.
    std::vector<float> pixels(4 * 2 * 3, 1.0f);
    opal_sh_equirect_desc e{};
    e.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    e.header.size = sizeof(e);
    e.pixels = pixels.data();
    e.width = 4;
    e.height = 2;
    e.order = 3;
    expect_rejected(opal_sh_project_equirect(nullptr, out, 27), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_sh_equirect_desc bad = e;
    bad.header.type = OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC;
    expect_rejected(opal_sh_project_equirect(&bad, out, 27), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    bad = e;
    bad.width = 0;
    expect_rejected(opal_sh_project_equirect(&bad, out, 27), OPAL_MESSAGE_ZERO_SIZE, "desc->width");
    bad = e;
    bad.row_stride = 11;
    expect_rejected(opal_sh_project_equirect(&bad, out, 27), OPAL_MESSAGE_PRT_SH_ROW_STRIDE, "desc->row_stride");
    bad = e;
    bad.order = 9;
    expect_rejected(opal_sh_project_equirect(&bad, out, 27), OPAL_MESSAGE_PRT_SH_ORDER, "desc->order");
    bad = e;
    bad.pixels = nullptr;
    expect_rejected(opal_sh_project_equirect(&bad, out, 27), OPAL_MESSAGE_NULL_ARGUMENT, "desc->pixels");
    expect_rejected(opal_sh_project_equirect(&e, out, 20), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count");
    pixels[(1 * 4 + 2) * 3 + 1] = kNan;
    expect_rejected(opal_sh_project_equirect(&e, out, 27), OPAL_MESSAGE_NOT_FINITE, "row 1, column 2, channel 1");

    std::vector<float> face(2 * 2 * 3, 1.0f);
    opal_sh_cubemap_desc c{};
    c.header.type = OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC;
    c.header.size = sizeof(c);
    for (auto& f : c.faces) f = face.data();
    c.size = 2;
    c.order = 2;
    ASSERT_EQ(opal_sh_project_cubemap(&c, out, 12), OPAL_OK);
    opal_sh_cubemap_desc cb = c;
    cb.faces[3] = nullptr;
    expect_rejected(opal_sh_project_cubemap(&cb, out, 12), OPAL_MESSAGE_NULL_ARGUMENT, "desc->faces[3]");
    cb = c;
    cb.reserved = 1;
    expect_rejected(opal_sh_project_cubemap(&cb, out, 12), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    cb = c;
    cb.size = 0;
    expect_rejected(opal_sh_project_cubemap(&cb, out, 12), OPAL_MESSAGE_ZERO_SIZE, "desc->size");
    cb = c;
    opal_struct_header chained{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_struct_header), nullptr};
    cb.header.next = &chained;
    expect_rejected(opal_sh_project_cubemap(&cb, out, 12), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    std::vector<float> nan_face = face;
    nan_face[5] = std::numeric_limits<float>::infinity();
    cb = c;
    cb.faces[4] = nan_face.data();
    expect_rejected(opal_sh_project_cubemap(&cb, out, 12), OPAL_MESSAGE_NOT_FINITE, "desc->faces[4] texel at row 0, column 1, channel 2");
}


// SH products through the C ABI: the constant 1 is the identity, the product commutes, the
// known Gaunt value integral y_10^2 y_20 = 1/sqrt(5 pi), and bad input names the argument.
TEST(PrtShApi, Product) {
    const float one[27] = {float(2.0 * std::sqrt(kPi)), 0, 0, 0, 0, 0, 0, 0, 0,
                           float(2.0 * std::sqrt(kPi)), 0, 0, 0, 0, 0, 0, 0, 0,
                           float(2.0 * std::sqrt(kPi)), 0, 0, 0, 0, 0, 0, 0, 0};
    float b[27], a[27], ab[27], ba[27], out[27];
    for (int i = 0; i < 27; ++i) {
        b[i] = float(std::sin(1.0 + i));
        a[i] = float(std::cos(0.5 * i));
    }
    ASSERT_EQ(opal_sh_product(3, one, b, 3, out, 27), OPAL_OK) << opal_get_last_error_message();
    for (int i = 0; i < 27; ++i) EXPECT_NEAR(out[i], b[i], 1e-6) << i;
    ASSERT_EQ(opal_sh_product(3, a, b, 3, ab, 27), OPAL_OK);
    ASSERT_EQ(opal_sh_product(3, b, a, 3, ba, 27), OPAL_OK);
    for (int i = 0; i < 27; ++i) EXPECT_NEAR(ab[i], ba[i], 1e-6) << i;
    // (y_10)(y_10) projects onto y_20 with 1/sqrt(5 pi) and onto y_00 with 1/(2 sqrt(pi)).
    float z[9] = {0, 0, 1, 0, 0, 0, 0, 0, 0}, zz[9];
    ASSERT_EQ(opal_sh_product(3, z, z, 1, zz, 9), OPAL_OK);
    EXPECT_NEAR(zz[6], 1.0 / std::sqrt(5.0 * kPi), 1e-6);
    EXPECT_NEAR(zz[0], 1.0 / (2.0 * std::sqrt(kPi)), 1e-6);
    for (int i : {1, 2, 3, 4, 5, 7, 8}) EXPECT_EQ(zz[i], 0.0f) << i;
    // out may equal a.
    std::memcpy(out, a, sizeof a);
    ASSERT_EQ(opal_sh_product(3, out, b, 3, out, 27), OPAL_OK);
    for (int i = 0; i < 27; ++i) EXPECT_EQ(out[i], ab[i]) << i;

    float before[27];
    std::memcpy(out, b, sizeof b);
    std::memcpy(before, b, sizeof b);
    expect_rejected(opal_sh_product(1, a, b, 1, out, 27), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_sh_product(7, a, b, 1, out, 27), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_sh_product(3, a, b, 2, out, 27), OPAL_MESSAGE_PRT_CHANNELS, "channels");
    expect_rejected(opal_sh_product(3, nullptr, b, 1, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "a");
    expect_rejected(opal_sh_product(3, a, nullptr, 1, out, 9), OPAL_MESSAGE_NULL_ARGUMENT, "b");
    expect_rejected(opal_sh_product(3, a, b, 1, nullptr, 9), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_sh_product(3, a, b, 3, out, 26), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "out_count");
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "needs 27"), nullptr) << opal_get_last_error_message();
    a[5] = kNan;
    expect_rejected(opal_sh_product(3, a, b, 1, out, 9), OPAL_MESSAGE_NOT_FINITE, "a[5]");
    a[5] = 0.0f;
    b[20] = std::numeric_limits<float>::infinity();
    expect_rejected(opal_sh_product(3, a, b, 3, out, 27), OPAL_MESSAGE_NOT_FINITE, "b[20]");
    // Failed calls write nothing.
    for (int i = 0; i < 27; ++i) EXPECT_EQ(std::memcmp(&out[i], &before[i], sizeof(float)), 0) << i;
}

}  // namespace
