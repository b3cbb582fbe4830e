// Iterative clustered PCA; see cpca.h and "CPCA COMPRESSION" in opal_prt.h.
#include "prt/cpca/cpca.h"

#include "prt/bake/bake.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

namespace opal::prt::cpca {

void symmetric_eigen(int n, std::vector<double>& a, std::vector<double>& values, std::vector<double>& vectors) {
    // Householder reduction to tridiagonal form, accumulating the transformation in `a`.
    std::vector<double> d(static_cast<size_t>(n)), e(static_cast<size_t>(n));
    double* const q = a.data();  // q[i * n + j] (plain indexing: fast in unoptimised builds too)
    const size_t N = size_t(n);
    for (int i = n - 1; i > 0; --i) {
        const int l = i - 1;
        double h = 0.0;
        if (l > 0) {
            double scale = 0.0;
            for (int k = 0; k <= l; ++k) scale += std::fabs(q[size_t(i) * N + size_t(k)]);
            if (scale == 0.0) {
                e[i] = q[size_t(i) * N + size_t(l)];
            } else {
                for (int k = 0; k <= l; ++k) {
                    q[size_t(i) * N + size_t(k)] /= scale;
                    h += q[size_t(i) * N + size_t(k)] * q[size_t(i) * N + size_t(k)];
                }
                double f = q[size_t(i) * N + size_t(l)];
                const double g0 = f >= 0.0 ? -std::sqrt(h) : std::sqrt(h);
                e[i] = scale * g0;
                h -= f * g0;
                q[size_t(i) * N + size_t(l)] = f - g0;
                f = 0.0;
                for (int j = 0; j <= l; ++j) {
                    q[size_t(j) * N + size_t(i)] = q[size_t(i) * N + size_t(j)] / h;
                    double g = 0.0;
                    for (int k = 0; k <= j; ++k) g += q[size_t(j) * N + size_t(k)] * q[size_t(i) * N + size_t(k)];
                    for (int k = j + 1; k <= l; ++k) g += q[size_t(k) * N + size_t(j)] * q[size_t(i) * N + size_t(k)];
                    e[j] = g / h;
                    f += e[j] * q[size_t(i) * N + size_t(j)];
                }
                const double hh = f / (h + h);
                for (int j = 0; j <= l; ++j) {
                    const double fj = q[size_t(i) * N + size_t(j)];
                    const double g = e[j] - hh * fj;
                    e[j] = g;
                    for (int k = 0; k <= j; ++k) q[size_t(j) * N + size_t(k)] -= fj * e[k] + g * q[size_t(i) * N + size_t(k)];
                }
            }
        } else {
            e[i] = q[size_t(i) * N + size_t(l)];
        }
        d[i] = h;
    }
    d[0] = 0.0;
    e[0] = 0.0;
    for (int i = 0; i < n; ++i) {
        const int l = i - 1;
        if (d[i] != 0.0) {
            for (int j = 0; j <= l; ++j) {
                double g = 0.0;
                for (int k = 0; k <= l; ++k) g += q[size_t(i) * N + size_t(k)] * q[size_t(k) * N + size_t(j)];
                for (int k = 0; k <= l; ++k) q[size_t(k) * N + size_t(j)] -= g * q[size_t(k) * N + size_t(i)];
            }
        }
        d[i] = q[size_t(i) * N + size_t(i)];
        q[size_t(i) * N + size_t(i)] = 1.0;
        for (int j = 0; j <= l; ++j) q[size_t(j) * N + size_t(i)] = q[size_t(i) * N + size_t(j)] = 0.0;
    }
    // Implicit QL with Wilkinson-like shifts on the tridiagonal (d, e).
    for (int i = 1; i < n; ++i) e[i - 1] = e[i];
    if (n > 0) e[n - 1] = 0.0;
    // Off-diagonals below eps * |T| are negligible at double precision (eigenvalues are only
    // defined to that absolute accuracy); without this floor a zero-eigenvalue cluster of a
    // rank-deficient scatter matrix would iterate to the limit.
    double norm = 0.0;
    for (int i = 0; i < n; ++i) norm = std::max(norm, std::fabs(d[i]) + std::fabs(e[i]));
    const double floor = 2.220446049250313e-16 * norm;
    for (int l = 0; l < n; ++l) {
        int iteration = 0;
        int m;
        do {
            for (m = l; m < n - 1; ++m) {
                const double dd = std::fabs(d[m]) + std::fabs(d[m + 1]);
                if (std::fabs(e[m]) <= floor || std::fabs(e[m]) <= 2.220446049250313e-16 * dd) break;
            }
            if (m != l) {
                if (iteration++ == 100) break;  // not reached for symmetric input in practice
                double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
                double r = std::hypot(g, 1.0);
                g = d[m] - d[l] + e[l] / (g + (g >= 0.0 ? std::fabs(r) : -std::fabs(r)));
                double s = 1.0, c = 1.0, p = 0.0;
                bool underflow = false;
                for (int i = m - 1; i >= l; --i) {
                    const double f = s * e[i];
                    const double b = c * e[i];
                    r = std::hypot(f, g);
                    e[i + 1] = r;
                    if (r == 0.0) {
                        d[i + 1] -= p;
                        e[m] = 0.0;
                        underflow = true;
                        break;
                    }
                    s = f / r;
                    c = g / r;
                    g = d[i + 1] - p;
                    r = (d[i] - g) * s + 2.0 * c * b;
                    p = s * r;
                    d[i + 1] = g + p;
                    g = c * r - b;
                    for (int k = 0; k < n; ++k) {
                        const double z = q[size_t(k) * N + size_t(i + 1)];
                        q[size_t(k) * N + size_t(i + 1)] = s * q[size_t(k) * N + size_t(i)] + c * z;
                        q[size_t(k) * N + size_t(i)] = c * q[size_t(k) * N + size_t(i)] - s * z;
                    }
                }
                if (underflow) continue;
                d[l] -= p;
                e[l] = g;
                e[m] = 0.0;
            }
        } while (m != l);
    }
    values = d;
    vectors = a;
}

namespace {

// Cluster c's model: mean at means[c*D], basis k at bases[(c*N + k)*D].
struct View {
    const float* x;
    uint32_t D, N;
    const double* means;
    const double* bases;
};

// Squared residual of sample s against cluster c; weights written to w (N doubles) if non-null.
double residual(const View& v, uint32_t s, uint32_t c, double* diff, double* w) {
    const float* x = v.x + size_t(s) * v.D;
    const double* mean = v.means + size_t(c) * v.D;
    for (uint32_t d = 0; d < v.D; ++d) diff[d] = double(x[d]) - mean[d];
    for (uint32_t k = 0; k < v.N; ++k) {
        const double* b = v.bases + (size_t(c) * v.N + k) * v.D;
        double dot = 0.0;  // modified Gram-Schmidt: project the running residual
        for (uint32_t d = 0; d < v.D; ++d) dot += b[d] * diff[d];
        if (w) w[k] = dot;
        for (uint32_t d = 0; d < v.D; ++d) diff[d] -= dot * b[d];
    }
    double e = 0.0;
    for (uint32_t d = 0; d < v.D; ++d) e += diff[d] * diff[d];
    return e;
}

}  // namespace

Status compress(const float* vectors, const Settings& st, Model* out) {
    const uint32_t S = st.samples, D = st.dimension, K = st.clusters, N = st.pca;
    const uint32_t threads = std::max<uint32_t>(1, st.thread_count);
    std::atomic<bool> cancel{false};
    const double total_work = double(K) + double(st.iterations) * (double(S) + double(K)) + double(S);
    if (st.progress && st.progress(0.0f, st.progress_user_data) != 0) return Status::Cancelled;

    auto sample = [&](uint32_t s) { return vectors + size_t(s) * D; };
    std::vector<uint32_t> ids(S, 0);

    // Step 1: initial clustering.
    if (st.initial_ids) {
        std::copy(st.initial_ids, st.initial_ids + S, ids.begin());
    } else {
        bake::Random random = bake::vertex_stream(st.seed, 0);
        std::vector<uint32_t> seeds;
        seeds.push_back(std::min(S - 1, uint32_t(random.uniform() * double(S))));
        std::vector<double> dist2(S);
        auto distance = [&](uint32_t s, uint32_t t) {
            const float* a = sample(s);
            const float* b = sample(t);
            double sum = 0.0;
            for (uint32_t d = 0; d < D; ++d) {
                const double x = double(a[d]) - double(b[d]);
                sum += x * x;
            }
            return sum;
        };
        std::atomic<bool> never{false};
        auto update = [&](bool first) {
            const uint32_t seed_sample = seeds.back();
            bake::parallel_chunks(S, threads, nullptr, nullptr, 0.0, 1.0, never, [&](uint32_t a, uint32_t b) {
                for (uint32_t s = a; s < b; ++s) {
                    const double x = distance(s, seed_sample);
                    dist2[s] = first ? x : std::min(dist2[s], x);
                }
            });
        };
        update(true);
        while (seeds.size() < K) {
            double total = 0.0;
            for (uint32_t s = 0; s < S; ++s) total += dist2[s];
            if (!(total > 0.0)) break;
            const double target = random.uniform() * total;
            double cumulative = 0.0;
            uint32_t chosen = S;
            uint32_t last_positive = S;
            for (uint32_t s = 0; s < S; ++s) {
                if (dist2[s] <= 0.0) continue;
                last_positive = s;
                cumulative += dist2[s];
                if (cumulative > target) {
                    chosen = s;
                    break;
                }
            }
            if (chosen == S) chosen = last_positive;  // rounding at the end of the walk
            seeds.push_back(chosen);
            update(false);
        }
        bake::parallel_chunks(S, threads, nullptr, nullptr, 0.0, 1.0, never, [&](uint32_t a, uint32_t b) {
            for (uint32_t s = a; s < b; ++s) {
                uint32_t best = 0;
                double best_d = distance(s, seeds[0]);
                for (uint32_t c = 1; c < seeds.size(); ++c) {
                    const double x = distance(s, seeds[c]);
                    if (x < best_d) {
                        best_d = x;
                        best = c;
                    }
                }
                ids[s] = best;
            }
        });
    }

    Model m;
    m.means.assign(size_t(K) * D, 0.0);
    m.bases.assign(size_t(K) * N * D, 0.0);

    // Step 2: FIT for the clustering `ids`.
    std::vector<uint32_t> offsets(size_t(K) + 1), members(S);
    auto fit = [&](double base) -> bool {
        std::fill(offsets.begin(), offsets.end(), 0u);
        for (uint32_t s = 0; s < S; ++s) ++offsets[ids[s] + 1];
        for (uint32_t c = 0; c < K; ++c) offsets[c + 1] += offsets[c];
        std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
        for (uint32_t s = 0; s < S; ++s) members[cursor[ids[s]]++] = s;
        return bake::parallel_chunks(K, threads, st.progress, st.progress_user_data, base, total_work, cancel,
                                     [&](uint32_t first, uint32_t last) {
            std::vector<double> scatter, values, eigvec, diff(D);
            std::vector<uint32_t> order(D);
            for (uint32_t c = first; c < last; ++c) {
                double* mean = m.means.data() + size_t(c) * D;
                double* basis = m.bases.data() + size_t(c) * N * D;
                const uint32_t begin = offsets[c], end = offsets[c + 1];
                if (begin == end) {
                    std::fill(mean, mean + D, 0.0);
                    std::fill(basis, basis + size_t(N) * D, 0.0);
                    for (uint32_t k = 0; k < N; ++k) basis[size_t(k) * D + k] = 1.0;
                    continue;
                }
                std::fill(mean, mean + D, 0.0);
                for (uint32_t p = begin; p < end; ++p) {
                    const float* x = sample(members[p]);
                    for (uint32_t d = 0; d < D; ++d) mean[d] += double(x[d]);
                }
                const double count = double(end - begin);
                for (uint32_t d = 0; d < D; ++d) mean[d] /= count;
                if (N == 0) continue;
                scatter.assign(size_t(D) * D, 0.0);
                for (uint32_t p = begin; p < end; ++p) {
                    const float* x = sample(members[p]);
                    for (uint32_t d = 0; d < D; ++d) diff[d] = double(x[d]) - mean[d];
                    for (uint32_t i = 0; i < D; ++i) {
                        const double di = diff[i];
                        double* row = scatter.data() + size_t(i) * D;
                        for (uint32_t j = i; j < D; ++j) row[j] += di * diff[j];
                    }
                }
                for (uint32_t i = 0; i < D; ++i)
                    for (uint32_t j = 0; j < i; ++j) scatter[size_t(i) * D + j] = scatter[size_t(j) * D + i];
                symmetric_eigen(int(D), scatter, values, eigvec);
                std::iota(order.begin(), order.end(), 0u);
                std::stable_sort(order.begin(), order.end(),
                                 [&](uint32_t a, uint32_t b) { return values[a] > values[b]; });
                for (uint32_t k = 0; k < N; ++k) {
                    double* b = basis + size_t(k) * D;
                    const uint32_t column = order[k];
                    uint32_t largest = 0;
                    for (uint32_t d = 0; d < D; ++d) {
                        b[d] = eigvec[size_t(d) * D + column];
                        if (std::fabs(b[d]) > std::fabs(b[largest])) largest = d;
                    }
                    if (b[largest] < 0.0)
                        for (uint32_t d = 0; d < D; ++d) b[d] = -b[d];
                }
            }
        });
    };
    const View view{vectors, D, N, m.means.data(), m.bases.data()};

    if (!fit(0.0)) return Status::Cancelled;
    double done = double(K);

    // Step 3: ASSIGN + FIT rounds.
    std::vector<uint32_t> next_ids(S);
    std::vector<double> errors(S);
    for (uint32_t iteration = 0; iteration < st.iterations; ++iteration) {
        if (!bake::parallel_chunks(S, threads, st.progress, st.progress_user_data, done, total_work, cancel,
                                   [&](uint32_t first, uint32_t last) {
            std::vector<double> diff(D);
            for (uint32_t s = first; s < last; ++s) {
                uint32_t best = ids[s];
                double best_error = residual(view, s, best, diff.data(), nullptr);
                for (uint32_t c = 0; c < K; ++c) {
                    if (c == ids[s]) continue;
                    const double e = residual(view, s, c, diff.data(), nullptr);
                    if (e < best_error) {
                        best_error = e;
                        best = c;
                    }
                }
                next_ids[s] = best;
                errors[s] = best_error;
            }
        }))
            return Status::Cancelled;
        done += double(S);
        // Re-seed empty clusters with the worst-reconstructed samples of clusters that keep >= 2.
        std::vector<uint32_t> counts(K, 0);
        for (uint32_t s = 0; s < S; ++s) ++counts[next_ids[s]];
        std::vector<char> moved;
        for (uint32_t c = 0; c < K; ++c) {
            if (counts[c] != 0) continue;
            if (moved.empty()) moved.assign(S, 0);
            uint32_t worst = S;
            double worst_error = 0.0;
            for (uint32_t s = 0; s < S; ++s)
                if (!moved[s] && counts[next_ids[s]] >= 2 && errors[s] > worst_error) {
                    worst_error = errors[s];
                    worst = s;
                }
            if (worst == S) continue;
            --counts[next_ids[worst]];
            next_ids[worst] = c;
            counts[c] = 1;
            moved[worst] = 1;
        }
        if (next_ids == ids) break;
        ids.swap(next_ids);
        if (!fit(done)) return Status::Cancelled;
        done += double(K);
        ++m.iterations_done;
    }

    // Final projection: weights and errors.
    m.weights.assign(size_t(S) * N, 0.0);
    m.sample_errors.assign(S, 0.0);
    if (!bake::parallel_chunks(S, threads, st.progress, st.progress_user_data,
                               total_work - double(S), total_work, cancel, [&](uint32_t first, uint32_t last) {
        std::vector<double> diff(D);
        for (uint32_t s = first; s < last; ++s)
            m.sample_errors[s] = residual(view, s, ids[s], diff.data(), m.weights.data() + size_t(s) * N);
    }))
        return Status::Cancelled;
    m.cluster_errors.assign(K, 0.0);
    for (uint32_t s = 0; s < S; ++s) m.cluster_errors[ids[s]] += m.sample_errors[s];
    m.total_error = 0.0;
    for (uint32_t c = 0; c < K; ++c) m.total_error += m.cluster_errors[c];
    m.ids = std::move(ids);
    if (st.progress && st.progress(1.0f, st.progress_user_data) != 0) return Status::Cancelled;
    *out = std::move(m);
    return Status::Ok;
}

}  // namespace opal::prt::cpca
