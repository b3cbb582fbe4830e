// SH rotation matrices by the Ivanic-Ruedenberg recurrence (J. Phys. Chem. 100, 6342 (1996);
// errata 102, 9099 (1998)): band l's block from band l-1's block and band 1's.
#include "prt/sh/sh.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace opal::prt::sh {

namespace {

class Blocks {
public:
    Blocks(int order, double* matrix) : n_(coefficient_count(order)), m_(matrix) {}
    // Element (m, k) of band l's block, m and k in [-l, l].
    double& at(int l, int m, int k) { return m_[index(l, m) * n_ + index(l, k)]; }

    // The P function of Ivanic-Ruedenberg for band l: i in {-1, 0, 1}, a in [-(l-1), l-1],
    // b in [-l, l].
    double p(int i, int l, int a, int b) {
        if (b == l) return at(1, i, 1) * at(l - 1, a, l - 1) - at(1, i, -1) * at(l - 1, a, -l + 1);
        if (b == -l) return at(1, i, 1) * at(l - 1, a, -l + 1) + at(1, i, -1) * at(l - 1, a, l - 1);
        return at(1, i, 0) * at(l - 1, a, b);
    }

    double u(int l, int m, int k) { return p(0, l, m, k); }

    double v(int l, int m, int k) {
        if (m == 0) return p(1, l, 1, k) + p(-1, l, -1, k);
        if (m > 0) {
            const bool one = m == 1;
            return p(1, l, m - 1, k) * (one ? std::sqrt(2.0) : 1.0) - (one ? 0.0 : p(-1, l, -m + 1, k));
        }
        const bool one = m == -1;
        return (one ? 0.0 : p(1, l, m + 1, k)) + p(-1, l, -m - 1, k) * (one ? std::sqrt(2.0) : 1.0);
    }

    double w(int l, int m, int k) {
        if (m > 0) return p(1, l, m + 1, k) + p(-1, l, -m - 1, k);
        return p(1, l, m - 1, k) - p(-1, l, -m + 1, k);
    }

private:
    int n_;
    double* m_;
};

}  // namespace

namespace {

// The recurrence's scalar factors u, v, w of element (l, m, k) depend on the indices only, so
// they are computed once (with their square roots) for every band up to kMaxOrder - 1.
struct Factors {
    double u, v, w;
};
struct FactorTable {
    Factors at[kMaxOrder][2 * kMaxOrder - 1][2 * kMaxOrder - 1] = {};
    FactorTable() {
        for (int l = 2; l < kMaxOrder; ++l)
            for (int m = -l; m <= l; ++m)
                for (int k = -l; k <= l; ++k) {
                    const int am = std::abs(m);
                    const double d = m == 0 ? 1.0 : 0.0;
                    const double denominator = std::abs(k) == l ? (2.0 * l) * (2.0 * l - 1.0) : double(l + k) * (l - k);
                    Factors& f = at[l][m + l][k + l];
                    f.u = std::sqrt(double(l + m) * (l - m) / denominator);
                    f.v = 0.5 * std::sqrt((1.0 + d) * (l + am - 1.0) * (l + am) / denominator) * (1.0 - 2.0 * d);
                    f.w = -0.5 * std::sqrt((l - am - 1.0) * (l - am) / denominator) * (1.0 - d);
                }
    }
};
const FactorTable& factors() {
    static const FactorTable table;  // thread-safe initialisation
    return table;
}

}  // namespace

void rotation_matrix(int order, const double r[9], double* matrix) {
    const int n = coefficient_count(order);
    std::fill(matrix, matrix + n * n, 0.0);
    Blocks b(order, matrix);
    b.at(0, 0, 0) = 1.0;
    // Band 1 in (y, z, x) order: element (m, k) = R[axis(m)][axis(k)].
    const int axis[3] = {1, 2, 0};
    for (int m = -1; m <= 1; ++m)
        for (int k = -1; k <= 1; ++k) b.at(1, m, k) = r[axis[k + 1] * 3 + axis[m + 1]];
    const FactorTable& table = factors();
    for (int l = 2; l < order; ++l)
        for (int m = -l; m <= l; ++m)
            for (int k = -l; k <= l; ++k) {
                const Factors& f = table.at[l][m + l][k + l];
                double value = 0.0;
                if (f.u != 0.0) value += f.u * b.u(l, m, k);
                if (f.v != 0.0) value += f.v * b.v(l, m, k);
                if (f.w != 0.0) value += f.w * b.w(l, m, k);
                b.at(l, m, k) = value;
            }
}

void apply_rotation(int order, int channels, const double* matrix, const double* in, double* out) {
    const int n = coefficient_count(order);
    for (int c = 0; c < channels; ++c)
        for (int l = 0; l < order; ++l) {
            const int first = l * l, size = 2 * l + 1;
            for (int i = first; i < first + size; ++i) {
                double sum = 0.0;
                for (int j = first; j < first + size; ++j) sum += matrix[i * n + j] * in[c * n + j];
                out[c * n + i] = sum;
            }
        }
}

}  // namespace opal::prt::sh
