// C ABI of the PrtLighting SH toolkit (opal_prt.h): argument checks, float <-> double, and the
// CPU core in prt/sh.
#include "capi/guard.h"
#include "core/structs.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

using namespace opal;
namespace sh = opal::prt::sh;

namespace {

constexpr double kPi = 3.14159265358979323846;

core::Result check_order(uint32_t order) {
    if (order >= uint32_t(sh::kMinOrder) && order <= uint32_t(sh::kMaxOrder)) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "order is %u; it must be %d..%d", order, sh::kMinOrder, sh::kMaxOrder);
}

core::Result check_channels(uint32_t channels) {
    if (channels == 1 || channels == 3) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS, "channels is %u; it must be 1 or 3", channels);
}

core::Result check_capacity(uint32_t have, uint32_t need, const char* argument, uint32_t order, uint32_t channels) {
    if (have >= need) return OPAL_OK;
    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "%s is %u but order %u with %u channel(s) needs %u floats", argument,
                   have, order, channels, need);
}

// Checks a float[3] direction and writes it normalised.
core::Result read_direction(const float* direction, const char* argument, double out[3]) {
    OPAL_TRY(core::check_not_null(nullptr, direction, argument));
    OPAL_TRY(core::check_finite(nullptr, direction, 3, argument));
    const double x = direction[0], y = direction[1], z = direction[2];
    const double length = std::sqrt(x * x + y * y + z * z);
    if (!(length > 0.0) || !std::isfinite(length))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "%s is (%g, %g, %g); a direction must be non-zero", argument, x, y, z);
    out[0] = x / length;
    out[1] = y / length;
    out[2] = z / length;
    return OPAL_OK;
}

core::Result read_rgb(const float* rgb, const char* argument, double out[3]) {
    OPAL_TRY(core::check_not_null(nullptr, rgb, argument));
    OPAL_TRY(core::check_finite(nullptr, rgb, 3, argument));
    for (int c = 0; c < 3; ++c) out[c] = rgb[c];
    return OPAL_OK;
}

// Checks the common (order, channels, in, out, count) arguments of the vector operations and
// copies `in` to doubles.
core::Result read_vectors(uint32_t order, uint32_t channels, const float* in, const float* out, uint32_t count,
                          std::vector<double>* values) {
    OPAL_TRY(check_order(order));
    OPAL_TRY(check_channels(channels));
    OPAL_TRY(core::check_not_null(nullptr, in, "in"));
    OPAL_TRY(core::check_not_null(nullptr, out, "out"));
    const uint32_t need = channels * order * order;
    OPAL_TRY(check_capacity(count, need, "count", order, channels));
    OPAL_TRY(core::check_finite(nullptr, in, need, "in"));
    values->assign(in, in + need);
    return OPAL_OK;
}

void store(const double* values, uint32_t count, float* out) {
    for (uint32_t i = 0; i < count; ++i) out[i] = float(values[i]);
}

// The RGB coefficients of a cap of `radiance` about `axis` (unit) with cos(half angle) `c`.
void cap_rgb(int order, const double axis[3], double c, const double radiance[3], double* out) {
    double zonal[sh::kMaxOrder], unit[sh::kMaxCoefficients];
    sh::cap_zonal(order, c, zonal);
    sh::rotate_zonal(order, zonal, axis, unit);
    const int n = sh::coefficient_count(order);
    for (int ch = 0; ch < 3; ++ch)
        for (int i = 0; i < n; ++i) out[ch * n + i] = radiance[ch] * unit[i];
}

core::Result check_light_output(uint32_t order, const float* out, uint32_t out_count) {
    OPAL_TRY(check_order(order));
    OPAL_TRY(core::check_not_null(nullptr, out, "out"));
    return check_capacity(out_count, 3 * order * order, "out_count", order, 3);
}

// Rejects a non-finite texel, naming it.
// True when every float of the rows is finite: an OR of "exponent all ones" over the bit
// patterns, which vectorises (the slow search below runs only when something is wrong).
bool all_finite(const float* pixels, uint32_t width, uint32_t height, uint64_t stride) {
    uint32_t bad = 0;
    for (uint32_t row = 0; row < height; ++row) {
        const float* line = pixels + row * stride;
        for (size_t e = 0; e < size_t(width) * 3; ++e) {
            uint32_t bits;
            std::memcpy(&bits, line + e, sizeof(bits));
            bad |= uint32_t((bits & 0x7F800000u) == 0x7F800000u);
        }
    }
    return bad == 0;
}

core::Result check_texels(const float* pixels, uint32_t width, uint32_t height, uint64_t stride, const char* image) {
    if (all_finite(pixels, width, height, stride)) return OPAL_OK;
    for (uint32_t row = 0; row < height; ++row) {
        const float* line = pixels + row * stride;
        for (uint32_t column = 0; column < width; ++column)
            for (uint32_t c = 0; c < 3; ++c)
                if (!std::isfinite(line[size_t(column) * 3 + c]))
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s texel at row %u, column %u, channel %u is not finite (%g)",
                                   image, row, column, c, double(line[size_t(column) * 3 + c]));
    }
    return OPAL_OK;
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_sh_coefficient_count(uint32_t order, uint32_t* count) {
    return capi::guarded("opal_sh_coefficient_count", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, count, "count"));
        OPAL_TRY(check_order(order));
        *count = order * order;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_evaluate(uint32_t order, const float* direction, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_evaluate", [&]() -> opal_result {
        OPAL_TRY(check_order(order));
        double d[3];
        OPAL_TRY(read_direction(direction, "direction", d));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_capacity(out_count, order * order, "out_count", order, 1));
        double y[sh::kMaxCoefficients];
        sh::evaluate(int(order), d[0], d[1], d[2], y);
        store(y, order * order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_equirect(const opal_sh_equirect_desc* desc, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_equirect", [&]() -> opal_result {
        opal_sh_equirect_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC,
                                   sizeof(opal_sh_equirect_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        OPAL_TRY(core::check_not_null(nullptr, d.pixels, "desc->pixels"));
        if (d.width == 0 || d.height == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->width x desc->height is %u x %u; both must be > 0", d.width,
                           d.height);
        const uint64_t stride = d.row_stride == 0 ? uint64_t(d.width) * 3 : d.row_stride;
        if (stride < uint64_t(d.width) * 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ROW_STRIDE, "desc->row_stride is %u but desc->width %u needs at least %llu",
                           d.row_stride, d.width, (unsigned long long)(uint64_t(d.width) * 3));
        if (d.order < uint32_t(sh::kMinOrder) || d.order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "desc->order is %u; it must be %d..%d", d.order, sh::kMinOrder,
                           sh::kMaxOrder);
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_capacity(out_count, 3 * d.order * d.order, "out_count", d.order, 3));
        OPAL_TRY(check_texels(d.pixels, d.width, d.height, stride, "desc->pixels"));
        double result[3 * sh::kMaxCoefficients];
        sh::project_equirect(int(d.order), d.pixels, d.width, d.height, stride, result);
        store(result, 3 * d.order * d.order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_cubemap(const opal_sh_cubemap_desc* desc, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_cubemap", [&]() -> opal_result {
        opal_sh_cubemap_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC,
                                   sizeof(opal_sh_cubemap_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        static const char* const face_names[6] = {"desc->faces[0]", "desc->faces[1]", "desc->faces[2]",
                                                  "desc->faces[3]", "desc->faces[4]", "desc->faces[5]"};
        for (int f = 0; f < 6; ++f) OPAL_TRY(core::check_not_null(nullptr, d.faces[f], face_names[f]));
        if (d.size == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->size is 0; it must be > 0");
        const uint64_t stride = d.row_stride == 0 ? uint64_t(d.size) * 3 : d.row_stride;
        if (stride < uint64_t(d.size) * 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ROW_STRIDE, "desc->row_stride is %u but desc->size %u needs at least %llu",
                           d.row_stride, d.size, (unsigned long long)(uint64_t(d.size) * 3));
        if (d.order < uint32_t(sh::kMinOrder) || d.order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER, "desc->order is %u; it must be %d..%d", d.order, sh::kMinOrder,
                           sh::kMaxOrder);
        if (d.reserved != 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved is %u; it must be 0", d.reserved);
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_capacity(out_count, 3 * d.order * d.order, "out_count", d.order, 3));
        for (int f = 0; f < 6; ++f) OPAL_TRY(check_texels(d.faces[f], d.size, d.size, stride, face_names[f]));
        double result[3 * sh::kMaxCoefficients];
        sh::project_cubemap(int(d.order), d.faces, d.size, stride, result);
        store(result, 3 * d.order * d.order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_cubemap_texel_solid_angle(uint32_t size, uint32_t column, uint32_t row,
                                                       float* solid_angle) {
    return capi::guarded("opal_sh_cubemap_texel_solid_angle", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, solid_angle, "solid_angle"));
        if (size == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "size is 0; it must be > 0");
        if (column >= size) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_TEXEL_OUT_OF_RANGE, "column is %u; it must be < size %u", column, size);
        if (row >= size) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_TEXEL_OUT_OF_RANGE, "row is %u; it must be < size %u", row, size);
        const double step = 2.0 / size;
        const double u0 = -1.0 + step * column, v0 = -1.0 + step * row;
        *solid_angle = float(sh::cube_solid_angle(u0, v0, u0 + step, v0 + step));
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_directional(uint32_t order, const float* direction, const float* intensity,
                                                 float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_directional", [&]() -> opal_result {
        OPAL_TRY(check_light_output(order, out, out_count));
        double d[3], rgb[3];
        OPAL_TRY(read_direction(direction, "direction", d));
        OPAL_TRY(read_rgb(intensity, "intensity", rgb));
        double y[sh::kMaxCoefficients], result[3 * sh::kMaxCoefficients];
        sh::evaluate(int(order), d[0], d[1], d[2], y);
        const uint32_t n = order * order;
        for (uint32_t c = 0; c < 3; ++c)
            for (uint32_t i = 0; i < n; ++i) result[c * n + i] = rgb[c] * y[i];
        store(result, 3 * n, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_cap(uint32_t order, const float* axis, float half_angle,
                                         const float* radiance, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_cap", [&]() -> opal_result {
        OPAL_TRY(check_light_output(order, out, out_count));
        double a[3], rgb[3];
        OPAL_TRY(read_direction(axis, "axis", a));
        OPAL_TRY(core::check_finite(nullptr, &half_angle, 1, "half_angle"));
        if (!(half_angle > 0.0f) || double(half_angle) > kPi + 1e-6)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_HALF_ANGLE, "half_angle is %g; it must be in (0, pi]", double(half_angle));
        OPAL_TRY(read_rgb(radiance, "radiance", rgb));
        double result[3 * sh::kMaxCoefficients];
        cap_rgb(int(order), a, std::cos(std::min(double(half_angle), kPi)), rgb, result);
        store(result, 3 * order * order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_sphere(uint32_t order, const float* center, float radius,
                                            const float* radiance, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_sphere", [&]() -> opal_result {
        OPAL_TRY(check_light_output(order, out, out_count));
        OPAL_TRY(core::check_not_null(nullptr, center, "center"));
        OPAL_TRY(core::check_finite(nullptr, center, 3, "center"));
        OPAL_TRY(core::check_finite(nullptr, &radius, 1, "radius"));
        const double x = center[0], y = center[1], z = center[2];
        const double distance = std::sqrt(x * x + y * y + z * z);
        if (!(radius > 0.0f))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_RADIUS, "radius is %g; it must be > 0", double(radius));
        if (!(double(radius) < distance))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_INSIDE_SPHERE,
                           "radius is %g but |center| is %g; the receiving point must lie outside the sphere",
                           double(radius), distance);
        double rgb[3];
        OPAL_TRY(read_rgb(radiance, "radiance", rgb));
        const double axis[3] = {x / distance, y / distance, z / distance};
        const double sine = double(radius) / distance;
        double result[3 * sh::kMaxCoefficients];
        cap_rgb(int(order), axis, std::sqrt((1.0 - sine) * (1.0 + sine)), rgb, result);
        store(result, 3 * order * order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_project_hemisphere(uint32_t order, const float* up, const float* sky,
                                                const float* ground, float* out, uint32_t out_count) {
    return capi::guarded("opal_sh_project_hemisphere", [&]() -> opal_result {
        OPAL_TRY(check_light_output(order, out, out_count));
        double u[3], sky_rgb[3], ground_rgb[3];
        OPAL_TRY(read_direction(up, "up", u));
        OPAL_TRY(read_rgb(sky, "sky", sky_rgb));
        OPAL_TRY(read_rgb(ground, "ground", ground_rgb));
        const double down[3] = {-u[0], -u[1], -u[2]};
        double upper[3 * sh::kMaxCoefficients], lower[3 * sh::kMaxCoefficients];
        cap_rgb(int(order), u, 0.0, sky_rgb, upper);
        cap_rgb(int(order), down, 0.0, ground_rgb, lower);
        for (uint32_t i = 0; i < 3 * order * order; ++i) upper[i] += lower[i];
        store(upper, 3 * order * order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_rotate(uint32_t order, const float* rotation, uint32_t channels, const float* in,
                                    float* out, uint32_t count) {
    return capi::guarded("opal_sh_rotate", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, rotation, "rotation"));
        OPAL_TRY(core::check_finite(nullptr, rotation, 9, "rotation"));
        std::vector<double> values;
        OPAL_TRY(read_vectors(order, channels, in, out, count, &values));
        double r[9];
        for (int i = 0; i < 9; ++i) r[i] = rotation[i];
        // Columns orthonormal (R^T R = I) and det = +1, each within 1e-3.
        double worst = 0.0;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                double dot = 0.0;
                for (int k = 0; k < 3; ++k) dot += r[a * 3 + k] * r[b * 3 + k];
                worst = std::max(worst, std::fabs(dot - (a == b ? 1.0 : 0.0)));
            }
        const double det = r[0] * (r[4] * r[8] - r[7] * r[5]) - r[3] * (r[1] * r[8] - r[7] * r[2]) +
                           r[6] * (r[1] * r[5] - r[4] * r[2]);
        if (worst > 1e-3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_NOT_ROTATION,
                           "rotation is not orthonormal: R^T R differs from I by %g (at most 1e-3 allowed)", worst);
        if (std::fabs(det - 1.0) > 1e-3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_NOT_ROTATION, "rotation has determinant %g; a rotation has +1 (no mirroring)",
                           det);
        double matrix[sh::kMaxCoefficients * sh::kMaxCoefficients], result[3 * sh::kMaxCoefficients];
        sh::rotation_matrix(int(order), r, matrix);
        sh::apply_rotation(int(order), int(channels), matrix, values.data(), result);
        store(result, uint32_t(values.size()), out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_rotate_zonal(uint32_t order, const float* zonal, const float* axis, float* out,
                                          uint32_t out_count) {
    return capi::guarded("opal_sh_rotate_zonal", [&]() -> opal_result {
        OPAL_TRY(check_order(order));
        OPAL_TRY(core::check_not_null(nullptr, zonal, "zonal"));
        OPAL_TRY(core::check_finite(nullptr, zonal, order, "zonal"));
        double a[3];
        OPAL_TRY(read_direction(axis, "axis", a));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_capacity(out_count, order * order, "out_count", order, 1));
        double z[sh::kMaxOrder], result[sh::kMaxCoefficients];
        for (uint32_t l = 0; l < order; ++l) z[l] = zonal[l];
        sh::rotate_zonal(int(order), z, a, result);
        store(result, order * order, out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_convolve_clamped_cosine(uint32_t order, uint32_t channels, const float* in, float* out,
                                                     uint32_t count) {
    return capi::guarded("opal_sh_convolve_clamped_cosine", [&]() -> opal_result {
        std::vector<double> values;
        OPAL_TRY(read_vectors(order, channels, in, out, count, &values));
        double factors[sh::kMaxOrder];
        for (uint32_t l = 0; l < order; ++l) factors[l] = sh::clamped_cosine_factor(int(l));
        sh::scale_bands(int(order), int(channels), factors, values.data(), values.data());
        store(values.data(), uint32_t(values.size()), out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_apply_window(uint32_t order, uint32_t channels, uint32_t window, float width,
                                          const float* in, float* out, uint32_t count, float* out_lambda) {
    return capi::guarded("opal_sh_apply_window", [&]() -> opal_result {
        std::vector<double> values;
        OPAL_TRY(read_vectors(order, channels, in, out, count, &values));
        OPAL_TRY(core::check_enum(nullptr, window, 4, "window"));
        OPAL_TRY(core::check_finite(nullptr, &width, 1, "width"));
        if (width < 0.0f) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_WINDOW_WIDTH, "width is %g; it must be > 0 or 0", double(width));
        const double w = width == 0.0f ? double(order) : double(width);
        const auto kind = static_cast<sh::Window>(window);
        const double lambda =
            kind == sh::Window::Dering ? sh::dering_lambda(int(order), int(channels), values.data()) : 0.0;
        double factors[sh::kMaxOrder];
        sh::window_factors(int(order), kind, w, lambda, factors);
        sh::scale_bands(int(order), int(channels), factors, values.data(), values.data());
        store(values.data(), uint32_t(values.size()), out);
        if (out_lambda) *out_lambda = float(lambda);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_convert_phase(uint32_t order, uint32_t channels, const float* in, float* out,
                                           uint32_t count) {
    return capi::guarded("opal_sh_convert_phase", [&]() -> opal_result {
        std::vector<double> values;
        OPAL_TRY(read_vectors(order, channels, in, out, count, &values));
        sh::convert_phase(int(order), int(channels), values.data(), values.data());
        store(values.data(), uint32_t(values.size()), out);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_sh_product(uint32_t order, const float* a, const float* b, uint32_t channels, float* out,
                                     uint32_t out_count) {
    return capi::guarded("opal_sh_product", [&]() -> opal_result {
        OPAL_TRY(check_order(order));
        OPAL_TRY(check_channels(channels));
        OPAL_TRY(core::check_not_null(nullptr, a, "a"));
        OPAL_TRY(core::check_not_null(nullptr, b, "b"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint32_t need = channels * order * order;
        OPAL_TRY(check_capacity(out_count, need, "out_count", order, channels));
        OPAL_TRY(core::check_finite(nullptr, a, need, "a"));
        OPAL_TRY(core::check_finite(nullptr, b, need, "b"));
        const std::vector<double> da(a, a + need), db(b, b + need);
        std::vector<double> result(need);
        sh::product(int(order), int(channels), da.data(), db.data(), result.data());
        store(result.data(), need, out);
        return OPAL_OK;
    });
}

}  // extern "C"
