// Spherical-harmonics toolkit of the PrtLighting module: the CPU core behind opal_prt.h.
// Plain C++17, double precision, no allocation except where noted, no validation (the C ABI
// layer checks every argument before calling in).
//
// Convention: real orthonormal SH, index i = l*l + l + m, "order" n = bands 0..n-1 = n*n
// coefficients, no Condon-Shortley phase (y_1,-1 = +0.488603 y, y_10 = +0.488603 z,
// y_11 = +0.488603 x), right-handed frame, +Z the polar axis, phi measured from +X towards +Y.
// Multi-channel coefficient vectors are channel-major: v[channel * n*n + i].
#pragma once

#include <cstdint>
#include <vector>

namespace opal::prt::sh {

constexpr int kMinOrder = 2;
constexpr int kMaxOrder = 6;
constexpr int kMaxCoefficients = kMaxOrder * kMaxOrder;

constexpr int coefficient_count(int order) { return order * order; }
constexpr int index(int l, int m) { return l * l + l + m; }

// All order*order basis functions at the unit direction (x, y, z), by the Legendre recurrence
// in z times the Cartesian recurrence for sin^m(theta) {cos, sin}(m phi). Valid for any order
// up to kMaxOrder.
void evaluate(int order, double x, double y, double z, double* out);

// Orthonormalisation constant K_l^m = sqrt((2l+1)/(4 pi) (l-|m|)!/(l+|m|)!).
double normalisation(int l, int m);

// ZH coefficients (the l0 coefficients, l < order) of a cap of unit radiance and half-angle
// with cosine `cos_half_angle` about +Z:
//   z_l = 2 pi sqrt((2l+1)/(4 pi)) * integral_c^1 P_l(t) dt, with
//   integral_c^1 P_0 = 1 - c and integral_c^1 P_l = (P_{l-1}(c) - P_{l+1}(c)) / (2l+1).
void cap_zonal(int order, double cos_half_angle, double* zonal);

// Rotated zonal harmonic: out_lm = sqrt(4 pi / (2l+1)) * zonal_l * y_lm(axis), axis unit.
void rotate_zonal(int order, const double* zonal, const double axis[3], double* out);

// Clamped-cosine convolution factor A_l = sqrt(4 pi/(2l+1)) * h_l for max(cos, 0):
// pi, 2 pi/3, pi/4, 0, -pi/24, 0, ... (Ramamoorthi & Hanrahan 2001).
double clamped_cosine_factor(int l);

// Multiplies each band l of `channels` vectors by factors[l] (in may equal out).
void scale_bands(int order, int channels, const double* factors, const double* in, double* out);

// The SH rotation matrix (order^2 x order^2, row-major, zero off the band blocks) for the
// 3x3 rotation `r` (column-major: r[col*3 + row]) by the Ivanic-Ruedenberg recurrence
// (J. Phys. Chem. 1996, with the 1998 errata). It maps the coefficients of f to those of
// g(s) = f(R^T s): a lobe about d becomes the same lobe about R d. Band 1 is P R P^T with the
// (y, z, x) permutation P.
void rotation_matrix(int order, const double r[9], double* matrix);

// out = matrix * in for each of `channels` vectors (in must not alias out).
void apply_matrix(int order, int channels, const double* matrix, const double* in, double* out);

// apply_matrix for a rotation_matrix: only its diagonal blocks (one per band) are read, the
// rest being zero. `out` must not alias `in`.
void apply_rotation(int order, int channels, const double* matrix, const double* in, double* out);

// Converts between this convention and the Condon-Shortley one (Sloan / D3DX): multiplies every
// coefficient with odd |m| by -1. Its own inverse. In may equal out.
void convert_phase(int order, int channels, const double* in, double* out);

enum class Window { None = 0, Hann = 1, Lanczos = 2, Dering = 3 };

// Per-band window factors w_l for Hann / Lanczos of width `width` (> 0):
//   Hann:    w_l = (1 + cos(pi l / width)) / 2 for l < width, else 0
//   Lanczos: w_l = sinc(l / width) = sin(pi l / width) / (pi l / width), w_0 = 1, 0 for l >= width
// and for Dering, w_l = 1 / (1 + lambda (l (l+1))^2) with the given lambda.
void window_factors(int order, Window window, double width, double lambda, double* factors);

// The smallest lambda (to a relative 1e-6 by bisection) for which the reconstruction of every
// channel whose DC coefficient is positive is >= 0 at 2048 Fibonacci-sphere directions (0 if
// it already is). Channels with DC <= 0 cannot be made non-negative and do not constrain it.
double dering_lambda(int order, int channels, const double* coefficients);

// Exact solid angle of the face rectangle [u0,u1] x [v0,v1] (face coordinates in [-1, 1],
// face at distance 1): sum of atan2(u v, sqrt(u^2 + v^2 + 1)) at the corners with signs.
double cube_solid_angle(double u0, double v0, double u1, double v1);

// Unit direction through face coordinates (u, v) in [-1, 1] of cube face `face` (0..5 =
// +X, -X, +Y, -Y, +Z, -Z), the OpenGL / D3D cube-map orientation: u grows with the column,
// v with the row (row 0 first in memory).
void cube_direction(int face, double u, double v, double out[3]);

// Projects an RGB equirectangular map (row 0 at theta = 0, +Z; columns from phi = 0 at +X
// towards +Y), texel centres with exact per-row solid angles
// d_omega = (2 pi / width) (cos theta_top - cos theta_bottom). out: 3 * order^2 doubles.
void project_equirect(int order, const float* pixels, uint32_t width, uint32_t height, uint64_t row_stride,
                      double* out);

// Projects an RGB cube map (faces +X, -X, +Y, -Y, +Z, -Z, each size x size texels, rows
// `row_stride` floats apart) with exact texel solid angles. out: 3 * order^2 doubles.
void project_cubemap(int order, const float* const faces[6], uint32_t size, uint64_t row_stride, double* out);

}  // namespace opal::prt::sh

namespace opal::prt::sh {

// One non-zero of the SH triple-product (Gaunt) tensor C_ijk = integral over S^2 of y_i y_j y_k.
struct TripleEntry {
    uint8_t i, j, k;
    double value;
};

// The non-zeros of C_ijk with i, j, k < order^2 (every index permutation listed separately),
// sorted by (k, i, j). Computed once for all orders (thread-safe) by a Gauss-Legendre (in
// cos theta) times uniform-phi quadrature that is exact for the degree-15 integrands of
// kMaxOrder, and kept where the band triangle |l_i - l_j| <= l_k <= l_i + l_j holds,
// l_i + l_j + l_k is even and |value| > 1e-12 (the remaining ones are zero by the m rules).
const std::vector<TripleEntry>& triple_product_tensor(int order);

// The order-n projection of the product of two order-n SH functions, per channel:
// out_k = sum_ij C_ijk a_i b_j for k < order^2. a, b, out: channels * order^2 (channel-major);
// out may alias a or b.
void product(int order, int channels, const double* a, const double* b, double* out);

}  // namespace opal::prt::sh
