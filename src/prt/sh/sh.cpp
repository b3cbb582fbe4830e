// Spherical-harmonics basis, zonal harmonics, convolution, windows, phase and projection.
#include "prt/sh/sh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace opal::prt::sh {

namespace {

constexpr double kPi = 3.14159265358979323846;

double factorial(int n) {
    double f = 1.0;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
}

// K_l^m for l < kMaxOrder, 0 <= m <= l, computed once.
const std::array<double, kMaxCoefficients>& normalisation_table() {
    static const std::array<double, kMaxCoefficients> table = [] {
        std::array<double, kMaxCoefficients> t{};
        for (int l = 0; l < kMaxOrder; ++l)
            for (int m = 0; m <= l; ++m)
                t[index(l, m)] = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * factorial(l - m) / factorial(l + m));
        return t;
    }();
    return table;
}

// Legendre polynomials P_0..P_count-1 at t.
void legendre(int count, double t, double* p) {
    p[0] = 1.0;
    if (count > 1) p[1] = t;
    for (int l = 2; l < count; ++l) p[l] = ((2.0 * l - 1.0) * t * p[l - 1] - (l - 1.0) * p[l - 2]) / l;
}

}  // namespace

double normalisation(int l, int m) {
    m = m < 0 ? -m : m;
    return std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * factorial(l - m) / factorial(l + m));
}

// The associated-Legendre recurrence's factors (2l-1)/(l-m) and (l+m-1)/(l-m), and sqrt(2) K_l^m
// for m > 0, computed once so evaluate() (the bakers' inner loop) only multiplies.
struct RecurrenceTable {
    double a[kMaxCoefficients] = {}, b[kMaxCoefficients] = {}, k[kMaxCoefficients] = {};
    RecurrenceTable() {
        const auto& normalisation = normalisation_table();
        for (int l = 0; l < kMaxOrder; ++l)
            for (int m = 0; m <= l; ++m) {
                const int i = index(l, m);
                if (l > m) {
                    a[i] = (2.0 * l - 1.0) / (l - m);
                    b[i] = (l + m - 1.0) / (l - m);
                }
                k[i] = (m == 0 ? 1.0 : std::sqrt(2.0)) * normalisation[i];
            }
    }
};

void evaluate(int order, double x, double y, double z, double* out) {
    static const RecurrenceTable table;  // thread-safe initialisation
    // c[m] + i s[m] = (x + i y)^m = sin^m(theta) (cos m phi + i sin m phi).
    double c[kMaxOrder], s[kMaxOrder];
    c[0] = 1.0;
    s[0] = 0.0;
    for (int m = 1; m < order; ++m) {
        c[m] = x * c[m - 1] - y * s[m - 1];
        s[m] = x * s[m - 1] + y * c[m - 1];
    }
    // p = P_l^m(z) / sin^m(theta) without the Condon-Shortley phase:
    // P_m^m = (2m-1)!!, P_{m+1}^m = (2m+1) z P_m^m,
    // P_l^m = ((2l-1) z P_{l-1}^m - (l+m-1) P_{l-2}^m) / (l-m).
    double pmm = 1.0;
    for (int m = 0; m < order; ++m) {
        if (m > 0) pmm *= 2.0 * m - 1.0;
        double p_prev = 0.0, p = pmm;
        for (int l = m; l < order; ++l) {
            const int i = index(l, m);
            if (l > m) {
                const double next = table.a[i] * z * p - table.b[i] * p_prev;
                p_prev = p;
                p = next;
            }
            const double kp = table.k[i] * p;
            if (m == 0) {
                out[i] = kp;
            } else {
                out[i] = kp * c[m];
                out[index(l, -m)] = kp * s[m];
            }
        }
    }
}

void cap_zonal(int order, double cos_half_angle, double* zonal) {
    double p[kMaxOrder + 1];
    legendre(order + 1, cos_half_angle, p);
    for (int l = 0; l < order; ++l) {
        const double integral = l == 0 ? 1.0 - cos_half_angle : (p[l - 1] - p[l + 1]) / (2.0 * l + 1.0);
        zonal[l] = 2.0 * kPi * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * integral;
    }
}

void rotate_zonal(int order, const double* zonal, const double axis[3], double* out) {
    double y[kMaxCoefficients];
    evaluate(order, axis[0], axis[1], axis[2], y);
    for (int l = 0; l < order; ++l) {
        const double scale = std::sqrt(4.0 * kPi / (2.0 * l + 1.0)) * zonal[l];
        for (int m = -l; m <= l; ++m) out[index(l, m)] = scale * y[index(l, m)];
    }
}

double clamped_cosine_factor(int l) {
    if (l == 0) return kPi;
    if (l == 1) return 2.0 * kPi / 3.0;
    if (l % 2 == 1) return 0.0;
    // Even l >= 2: 2 pi (-1)^(l/2 - 1) / ((l+2)(l-1)) * l! / (2^l ((l/2)!)^2).
    const int h = l / 2;
    const double sign = (h - 1) % 2 == 0 ? 1.0 : -1.0;
    return 2.0 * kPi * sign / ((l + 2.0) * (l - 1.0)) * factorial(l) / (std::ldexp(1.0, l) * factorial(h) * factorial(h));
}

void scale_bands(int order, int channels, const double* factors, const double* in, double* out) {
    const int n = coefficient_count(order);
    for (int c = 0; c < channels; ++c)
        for (int l = 0; l < order; ++l)
            for (int m = -l; m <= l; ++m) out[c * n + index(l, m)] = factors[l] * in[c * n + index(l, m)];
}

void apply_matrix(int order, int channels, const double* matrix, const double* in, double* out) {
    const int n = coefficient_count(order);
    for (int c = 0; c < channels; ++c)
        for (int i = 0; i < n; ++i) {
            double sum = 0.0;
            for (int j = 0; j < n; ++j) sum += matrix[i * n + j] * in[c * n + j];
            out[c * n + i] = sum;
        }
}

void convert_phase(int order, int channels, const double* in, double* out) {
    const int n = coefficient_count(order);
    for (int c = 0; c < channels; ++c)
        for (int l = 0; l < order; ++l)
            for (int m = -l; m <= l; ++m) {
                const double sign = (m % 2 != 0) ? -1.0 : 1.0;
                out[c * n + index(l, m)] = sign * in[c * n + index(l, m)];
            }
}

void window_factors(int order, Window window, double width, double lambda, double* factors) {
    for (int l = 0; l < order; ++l) {
        const double x = l / width;
        switch (window) {
            case Window::None: factors[l] = 1.0; break;
            case Window::Hann: factors[l] = x < 1.0 ? 0.5 * (1.0 + std::cos(kPi * x)) : 0.0; break;
            case Window::Lanczos:
                factors[l] = l == 0 ? 1.0 : (x < 1.0 ? std::sin(kPi * x) / (kPi * x) : 0.0);
                break;
            case Window::Dering: {
                const double ll = double(l) * (l + 1.0);
                factors[l] = 1.0 / (1.0 + lambda * ll * ll);
                break;
            }
        }
    }
}

double dering_lambda(int order, int channels, const double* coefficients) {
    const int n = coefficient_count(order);
    constexpr int kSamples = 2048;
    std::vector<double> basis(size_t(kSamples) * n);
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < kSamples; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / kSamples;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        evaluate(order, r * std::cos(golden * i), r * std::sin(golden * i), z, &basis[size_t(i) * n]);
    }
    // Minimum over the constraining channels of the windowed reconstruction.
    auto minimum = [&](double lambda) {
        double factors[kMaxOrder];
        window_factors(order, Window::Dering, 1.0, lambda, factors);
        double lowest = 0.0;
        for (int c = 0; c < channels; ++c) {
            const double* v = coefficients + size_t(c) * n;
            if (!(v[0] > 0.0)) continue;
            for (int i = 0; i < kSamples; ++i) {
                double sum = 0.0;
                for (int l = 0; l < order; ++l)
                    for (int m = -l; m <= l; ++m) sum += factors[l] * v[index(l, m)] * basis[size_t(i) * n + index(l, m)];
                lowest = std::min(lowest, sum);
            }
        }
        return lowest;
    };
    if (minimum(0.0) >= 0.0) return 0.0;
    double hi = 1e-6;
    while (minimum(hi) < 0.0 && hi < 1e12) hi *= 4.0;
    double lo = 0.0;
    while (hi - lo > 1e-6 * hi) {
        const double mid = 0.5 * (lo + hi);
        (minimum(mid) < 0.0 ? lo : hi) = mid;
    }
    return hi;
}

double cube_solid_angle(double u0, double v0, double u1, double v1) {
    auto a = [](double u, double v) { return std::atan2(u * v, std::sqrt(u * u + v * v + 1.0)); };
    return a(u1, v1) - a(u0, v1) - a(u1, v0) + a(u0, v0);
}

void cube_direction(int face, double u, double v, double out[3]) {
    double d[3];
    switch (face) {
        case 0: d[0] = 1.0; d[1] = -v; d[2] = -u; break;
        case 1: d[0] = -1.0; d[1] = -v; d[2] = u; break;
        case 2: d[0] = u; d[1] = 1.0; d[2] = v; break;
        case 3: d[0] = u; d[1] = -1.0; d[2] = -v; break;
        case 4: d[0] = u; d[1] = -v; d[2] = 1.0; break;
        default: d[0] = -u; d[1] = -v; d[2] = -1.0; break;
    }
    const double inv = 1.0 / std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int i = 0; i < 3; ++i) out[i] = d[i] * inv;
}

namespace {

void accumulate(int order, const double dir[3], double weight, const float* rgb, double* out) {
    const int n = coefficient_count(order);
    double y[kMaxCoefficients];
    evaluate(order, dir[0], dir[1], dir[2], y);
    for (int c = 0; c < 3; ++c) {
        const double w = weight * rgb[c];
        for (int i = 0; i < n; ++i) out[c * n + i] += w * y[i];
    }
}

}  // namespace

// One row's Fourier sums (project_equirect below): each texel is read once and the 3 * kBands
// sums are independent chains the compiler keeps in registers.
template <int kBands>
void fourier_sums(const float* line, uint32_t width, const double* trig, double (*fourier)[3]) {
    double f[kBands][3] = {};
    for (uint32_t column = 0; column < width; ++column) {
        const double r = line[size_t(column) * 3], g = line[size_t(column) * 3 + 1], b = line[size_t(column) * 3 + 2];
        const double* t = trig + size_t(column) * kBands;
        for (int k = 0; k < kBands; ++k) {
            f[k][0] += t[k] * r;
            f[k][1] += t[k] * g;
            f[k][2] += t[k] * b;
        }
    }
    for (int k = 0; k < kBands; ++k)
        for (int c = 0; c < 3; ++c) fourier[k][c] = f[k][c];
}

// Separable: on a row every y_lm(theta, phi) = A_lm(theta) B_m(phi) with B_m = cos(m phi) for
// m >= 0 and sin(|m| phi) for m < 0, so a row contributes weight * A_lm * F_m with the row's
// Fourier sums F_m = sum over columns of B_m(phi) * texel: 2 order - 1 products per texel and
// channel instead of a full basis evaluation. A_lm is y_lm at a phi where B_m = 1 (phi = 0 for
// m >= 0, pi / (2 |m|) for m < 0), evaluated once per row by the general evaluate().
void project_equirect(int order, const float* pixels, uint32_t width, uint32_t height, uint64_t row_stride,
                      double* out) {
    const int n = coefficient_count(order), bands = 2 * order - 1;
    std::fill(out, out + 3 * n, 0.0);
    const double dphi = 2.0 * kPi / width;
    // trig[column * bands + k] = B_m(phi of the column), m = k - (order - 1).
    std::vector<double> trig(size_t(bands) * width);
    for (uint32_t column = 0; column < width; ++column) {
        const double phi = dphi * (column + 0.5);
        for (int k = 0; k < bands; ++k) {
            const int m = k - (order - 1);
            trig[size_t(column) * bands + k] = m >= 0 ? std::cos(m * phi) : std::sin(-m * phi);
        }
    }
    for (uint32_t row = 0; row < height; ++row) {
        const double top = kPi * row / height, bottom = kPi * (row + 1.0) / height;
        const double centre = 0.5 * (top + bottom);
        const double weight = dphi * (std::cos(top) - std::cos(bottom));
        const double st = std::sin(centre), ct = std::cos(centre);
        const float* line = pixels + row * row_stride;
        double fourier[2 * kMaxOrder - 1][3] = {};
        switch (order) {
            case 2: fourier_sums<3>(line, width, trig.data(), fourier); break;
            case 3: fourier_sums<5>(line, width, trig.data(), fourier); break;
            case 4: fourier_sums<7>(line, width, trig.data(), fourier); break;
            case 5: fourier_sums<9>(line, width, trig.data(), fourier); break;
            default: fourier_sums<11>(line, width, trig.data(), fourier); break;
        }
        double y[kMaxCoefficients], a[kMaxCoefficients];
        evaluate(order, st, 0.0, ct, y);  // phi = 0: A_lm for m >= 0
        for (int l = 0; l < order; ++l)
            for (int m = 0; m <= l; ++m) a[index(l, m)] = y[index(l, m)];
        for (int m = 1; m < order; ++m) {
            const double phi = kPi / (2.0 * m);
            evaluate(order, st * std::cos(phi), st * std::sin(phi), ct, y);
            for (int l = m; l < order; ++l) a[index(l, -m)] = y[index(l, -m)];
        }
        for (int l = 0; l < order; ++l)
            for (int m = -l; m <= l; ++m)
                for (int c = 0; c < 3; ++c)
                    out[c * n + index(l, m)] += weight * a[index(l, m)] * fourier[m + order - 1][c];
    }
}

void project_cubemap(int order, const float* const faces[6], uint32_t size, uint64_t row_stride, double* out) {
    std::fill(out, out + 3 * coefficient_count(order), 0.0);
    const double step = 2.0 / size;
    for (int face = 0; face < 6; ++face)
        for (uint32_t row = 0; row < size; ++row) {
            const double v0 = -1.0 + step * row, v1 = v0 + step;
            const float* line = faces[face] + row * row_stride;
            for (uint32_t column = 0; column < size; ++column) {
                const double u0 = -1.0 + step * column, u1 = u0 + step;
                double dir[3];
                cube_direction(face, 0.5 * (u0 + u1), 0.5 * (v0 + v1), dir);
                accumulate(order, dir, cube_solid_angle(u0, v0, u1, v1), line + size_t(column) * 3, out);
            }
        }
}

}  // namespace opal::prt::sh
