// SH products: the triple-product (Gaunt) tensor C_ijk = integral y_i y_j y_k and the
// projection of the product of two SH functions (Lehtinen, in the SIGGRAPH 2005 course
// "Precomputed Radiance Transfer: Theory and Practice").
#include "prt/sh/sh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace opal::prt::sh {

namespace {

constexpr double kPi = 3.14159265358979323846;

// y_i y_j y_k with bands < kMaxOrder is sin^(m_i+m_j+m_k)(theta) times a polynomial in
// cos theta times a trigonometric polynomial in phi of degree <= 3 (kMaxOrder - 1) = 15. After
// the phi integral only even m sums survive, leaving a polynomial of degree <= 15 in cos theta:
// 8 Gauss-Legendre nodes are exact (degree 2*8 - 1); 12 leave a margin. The midpoint rule with
// kPhis samples is exact for every frequency below kPhis.
constexpr int kThetaNodes = 12;
constexpr int kPhis = 32;

// Gauss-Legendre nodes and weights on [-1, 1] by Newton iteration on P_n.
void gauss_legendre(int n, double* x, double* w) {
    for (int i = 0; i < n; ++i) {
        double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int iteration = 0; iteration < 100; ++iteration) {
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
        x[i] = t;
        w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
}

int band(int i) {
    int l = 0;
    while ((l + 1) * (l + 1) <= i) ++l;
    return l;
}

bool allowed(int li, int lj, int lk) {
    return std::abs(li - lj) <= lk && lk <= li + lj && (li + lj + lk) % 2 == 0;
}

using Tables = std::array<std::vector<TripleEntry>, kMaxOrder + 1>;

Tables build_tables() {
    constexpr int n = kMaxCoefficients;
    // Dense integrals over the quadrature, only for i <= j <= k (the tensor is symmetric).
    std::vector<double> dense(size_t(n) * n * n, 0.0);
    double x[kThetaNodes], w[kThetaNodes];
    gauss_legendre(kThetaNodes, x, w);
    double y[kMaxCoefficients];
    for (int t = 0; t < kThetaNodes; ++t) {
        const double z = x[t], s = std::sqrt(std::max(0.0, 1.0 - z * z));
        for (int p = 0; p < kPhis; ++p) {
            const double phi = 2.0 * kPi * (p + 0.5) / kPhis;
            evaluate(kMaxOrder, s * std::cos(phi), s * std::sin(phi), z, y);
            const double weight = w[t] * 2.0 * kPi / kPhis;
            for (int i = 0; i < n; ++i)
                for (int j = i; j < n; ++j) {
                    const double yij = weight * y[i] * y[j];
                    double* row = &dense[(size_t(i) * n + j) * n];
                    for (int k = j; k < n; ++k) row[k] += yij * y[k];
                }
        }
    }
    std::vector<TripleEntry> all;
    for (int k = 0; k < n; ++k)
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                if (!allowed(band(i), band(j), band(k))) continue;
                int sorted[3] = {i, j, k};
                std::sort(sorted, sorted + 3);
                const double value = dense[(size_t(sorted[0]) * n + sorted[1]) * n + sorted[2]];
                if (std::fabs(value) > 1e-12) all.push_back({uint8_t(i), uint8_t(j), uint8_t(k), value});
            }
    Tables tables;
    for (int order = 1; order <= kMaxOrder; ++order) {
        const int count = coefficient_count(order);
        for (const TripleEntry& e : all)
            if (e.i < count && e.j < count && e.k < count) tables[order].push_back(e);
    }
    return tables;
}

}  // namespace

const std::vector<TripleEntry>& triple_product_tensor(int order) {
    static const Tables tables = build_tables();  // thread-safe initialisation (C++11)
    return tables[std::clamp(order, 1, kMaxOrder)];
}

void product(int order, int channels, const double* a, const double* b, double* out) {
    const int n = coefficient_count(order);
    const std::vector<TripleEntry>& tensor = triple_product_tensor(order);
    double result[kMaxCoefficients];
    for (int c = 0; c < channels; ++c) {
        const double* ac = a + size_t(c) * n;
        const double* bc = b + size_t(c) * n;
        std::fill(result, result + n, 0.0);
        for (const TripleEntry& e : tensor) result[e.k] += e.value * ac[e.i] * bc[e.j];
        std::copy(result, result + n, out + size_t(c) * n);
    }
}

}  // namespace opal::prt::sh
