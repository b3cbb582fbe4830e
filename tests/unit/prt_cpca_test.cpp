// opal_prt_cpca_* against the identities of clustered principal component analysis (Sloan, Hall,
// Hart & Snyder 2003, "Clustered Principal Components for Precomputed Radiance Transfer"): the
// error of a fixed clustering, its PCA and VQ limits, and the rendering identity. The
// eigenvalues the error identities are checked against come from this file's own cyclic Jacobi
// solver in double, independent of the library's Householder + QL solver.
#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace {

// Deterministic test data (splitmix-like LCG, independent of the library's streams).
struct Lcg {
    uint64_t state;
    double uniform() {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * (1.0 / 9007199254740992.0);
    }
    double normal() {  // Box-Muller
        const double u = std::max(uniform(), 1e-300), v = uniform();
        return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
    }
};

// `groups` clusters, each a random affine subspace of dimension `intrinsic` plus small noise,
// with decaying variances along its directions.
std::vector<float> mixture(uint32_t samples, uint32_t dimension, uint32_t groups, uint32_t intrinsic, uint64_t seed) {
    Lcg rng{seed};
    std::vector<double> centres(size_t(groups) * dimension), directions(size_t(groups) * intrinsic * dimension);
    for (auto& c : centres) c = 10.0 * rng.normal();
    for (auto& d : directions) d = rng.normal();
    std::vector<float> x(size_t(samples) * dimension);
    for (uint32_t s = 0; s < samples; ++s) {
        const uint32_t g = s % groups;
        for (uint32_t d = 0; d < dimension; ++d) x[size_t(s) * dimension + d] = float(centres[size_t(g) * dimension + d] + 0.05 * rng.normal());
        for (uint32_t k = 0; k < intrinsic; ++k) {
            const double a = rng.normal() * 3.0 / double(k + 1);
            for (uint32_t d = 0; d < dimension; ++d)
                x[size_t(s) * dimension + d] += float(a * directions[(size_t(g) * intrinsic + k) * dimension + d]);
        }
    }
    return x;
}

// Cyclic Jacobi eigenvalues of a symmetric matrix (double), sorted descending.
std::vector<double> jacobi_eigenvalues(std::vector<double> a, int n) {
    for (int sweep = 0; sweep < 100; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < n; ++p)
            for (int q = p + 1; q < n; ++q) off += a[p * n + q] * a[p * n + q];
        if (off < 1e-30) break;
        for (int p = 0; p < n; ++p)
            for (int q = p + 1; q < n; ++q) {
                const double apq = a[p * n + q];
                if (std::fabs(apq) < 1e-300) continue;
                const double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; ++k) {  // columns p, q
                    const double akp = a[k * n + p], akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; ++k) {  // rows p, q
                    const double apk = a[p * n + k], aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
            }
    }
    std::vector<double> values(n);
    for (int i = 0; i < n; ++i) values[i] = a[i * n + i];
    std::sort(values.begin(), values.end(), [](double x, double y) { return x > y; });
    return values;
}

// Scatter matrix of the samples with the given id (all when id < 0), about their mean.
std::vector<double> scatter(const std::vector<float>& x, uint32_t dimension, const std::vector<uint32_t>& ids, long id) {
    const size_t S = x.size() / dimension;
    std::vector<double> mean(dimension, 0.0), m(size_t(dimension) * dimension, 0.0);
    size_t count = 0;
    for (size_t s = 0; s < S; ++s)
        if (id < 0 || ids[s] == uint32_t(id)) {
            ++count;
            for (uint32_t d = 0; d < dimension; ++d) mean[d] += x[s * dimension + d];
        }
    if (count == 0) return m;
    for (auto& v : mean) v /= double(count);
    for (size_t s = 0; s < S; ++s)
        if (id < 0 || ids[s] == uint32_t(id))
            for (uint32_t i = 0; i < dimension; ++i)
                for (uint32_t j = 0; j < dimension; ++j)
                    m[i * dimension + j] += (x[s * dimension + i] - mean[i]) * (x[s * dimension + j] - mean[j]);
    return m;
}

double discarded(const std::vector<double>& values, uint32_t keep) {
    double sum = 0.0;
    for (size_t k = keep; k < values.size(); ++k) sum += values[k];
    return sum;
}

struct Result {
    opal_result status = OPAL_OK;
    std::vector<float> means, bases, weights;
    std::vector<uint32_t> ids;
    std::vector<double> cluster_errors;
    double total_error = -1.0;
    uint32_t iterations_done = 0;
    opal_prt_cpca_view view() const {
        opal_prt_cpca_view v{};
        v.dimension = uint32_t(means.size() / cluster_errors.size());
        v.cluster_count = uint32_t(cluster_errors.size());
        v.pca_count = v.dimension ? uint32_t(weights.size() / ids.size()) : 0;
        v.sample_count = uint32_t(ids.size());
        v.means = means.data();
        v.bases = v.pca_count ? bases.data() : nullptr;
        v.cluster_ids = ids.data();
        v.weights = v.pca_count ? weights.data() : nullptr;
        return v;
    }
};

opal_prt_cpca_desc make_desc(const std::vector<float>& x, uint32_t dimension, uint32_t clusters, uint32_t pca,
                             uint32_t iterations) {
    opal_prt_cpca_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC;
    d.header.size = sizeof(d);
    d.vectors = x.data();
    d.sample_count = uint32_t(x.size() / dimension);
    d.dimension = dimension;
    d.cluster_count = clusters;
    d.pca_count = pca;
    d.iterations = iterations;
    d.thread_count = 1;
    d.seed = 7;
    return d;
}

Result run(const opal_prt_cpca_desc& d) {
    Result r;
    const size_t S = d.sample_count, D = d.dimension, K = d.cluster_count, N = d.pca_count;
    r.means.assign(K * D, -7.0f);
    r.bases.assign(K * N * D, -7.0f);
    r.weights.assign(S * N, -7.0f);
    r.ids.assign(S, 0xDEADu);
    r.cluster_errors.assign(K, -7.0);
    opal_prt_cpca_output o;
    std::memset(&o, 0, sizeof(o));
    o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
    o.header.size = sizeof(o);
    o.means = r.means.data();
    o.bases = r.bases.data();
    o.cluster_ids = r.ids.data();
    o.weights = r.weights.data();
    o.cluster_errors = r.cluster_errors.data();
    o.means_count = r.means.size();
    o.bases_count = r.bases.size();
    o.cluster_ids_count = r.ids.size();
    o.weights_count = r.weights.size();
    o.cluster_errors_count = r.cluster_errors.size();
    o.total_error = -1.0;
    r.status = opal_prt_cpca_compress(&d, &o);
    r.total_error = o.total_error;
    r.iterations_done = o.iterations_done;
    return r;
}

Result compress(const opal_prt_cpca_desc& d) {
    Result r = run(d);
    EXPECT_EQ(r.status, OPAL_OK) << opal_get_last_error_message();
    return r;
}

// With a fixed clustering (iterations = 0, initial ids given) the error is exactly
// the sum over clusters of the discarded eigenvalues of each cluster's scatter matrix, is
// non-increasing in N and is 0 at N = D.
TEST(PrtCpca, FixedClusteringErrorIsDiscardedEigenvalues) {
    const uint32_t D = 6;
    const std::vector<float> x = mixture(90, D, 3, 3, 11);
    std::vector<uint32_t> ids(90);
    for (uint32_t s = 0; s < 90; ++s) ids[s] = (s * 7) % 3;  // deliberately not the true groups
    std::vector<std::vector<double>> eigen(3);
    double trace = 0.0;
    for (uint32_t c = 0; c < 3; ++c) {
        eigen[c] = jacobi_eigenvalues(scatter(x, D, ids, c), int(D));
        for (double v : eigen[c]) trace += v;
    }
    double previous = 1e300;
    for (uint32_t N = 0; N <= D; ++N) {
        opal_prt_cpca_desc d = make_desc(x, D, 3, N, 0);
        d.initial_cluster_ids = ids.data();
        const Result r = compress(d);
        double expected = 0.0;
        for (uint32_t c = 0; c < 3; ++c) {
            const double e = discarded(eigen[c], N);
            EXPECT_NEAR(r.cluster_errors[c], e, 1e-9 * trace) << "cluster " << c << " N " << N;
            expected += e;
        }
        EXPECT_NEAR(r.total_error, expected, 1e-9 * trace) << "N " << N;
        EXPECT_LE(r.total_error, previous + 1e-12 * trace) << "N " << N;
        previous = r.total_error;
        EXPECT_EQ(r.ids, ids);
        EXPECT_EQ(r.iterations_done, 0u);
    }
    EXPECT_NEAR(previous, 0.0, 1e-9 * trace);  // N = D reconstructs exactly
}

// One cluster is global PCA (the error is the discarded eigenvalues of the global
// scatter, the basis spans the leading eigenvectors) and N = D reconstructs exactly.
TEST(PrtCpca, OneClusterIsGlobalPca) {
    const uint32_t D = 8;
    const std::vector<float> x = mixture(120, D, 1, 4, 5);
    const std::vector<double> values = jacobi_eigenvalues(scatter(x, D, {}, -1), int(D));
    double trace = 0.0;
    for (double v : values) trace += v;
    for (uint32_t N = 0; N <= D; ++N) {
        const Result r = compress(make_desc(x, D, 1, N, 3));
        EXPECT_NEAR(r.total_error, discarded(values, N), 1e-9 * trace) << "N " << N;
        for (uint32_t s = 0; s < 120; ++s) ASSERT_EQ(r.ids[s], 0u);
        // Orthonormal basis.
        for (uint32_t a = 0; a < N; ++a)
            for (uint32_t b = 0; b < N; ++b) {
                double dot = 0.0;
                for (uint32_t e = 0; e < D; ++e) dot += double(r.bases[a * D + e]) * r.bases[b * D + e];
                EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-6);
            }
    }
    // The reconstruction from the float outputs matches the reported error at N = 2.
    const Result r = compress(make_desc(x, D, 1, 2, 0));
    std::vector<float> back(x.size());
    const opal_prt_cpca_view v = r.view();
    ASSERT_EQ(opal_prt_cpca_reconstruct(&v, back.data(), back.size()), OPAL_OK) << opal_get_last_error_message();
    double error = 0.0;
    for (size_t e = 0; e < x.size(); ++e) error += (double(x[e]) - back[e]) * (double(x[e]) - back[e]);
    EXPECT_NEAR(error, r.total_error, 1e-4 * trace);
    EXPECT_NEAR(r.total_error, discarded(values, 2), 1e-9 * trace);
}

// N = 0 is vector quantisation: the error is the k-means objective
// sum |x - centroid|^2, and iterating converges to a Lloyd fixed point (every sample nearest to
// its own cluster mean).
TEST(PrtCpca, ZeroPcaIsVectorQuantisation) {
    const uint32_t D = 5, S = 150, K = 4;
    const std::vector<float> x = mixture(S, D, 6, 2, 3);
    const Result r = compress(make_desc(x, D, K, 0, 200));
    ASSERT_LT(r.iterations_done, 200u) << "k-means did not reach a fixed point";
    std::vector<double> centroid(size_t(K) * D, 0.0);
    std::vector<int> count(K, 0);
    for (uint32_t s = 0; s < S; ++s) {
        ++count[r.ids[s]];
        for (uint32_t d = 0; d < D; ++d) centroid[r.ids[s] * D + d] += x[s * D + d];
    }
    double objective = 0.0;
    for (uint32_t c = 0; c < K; ++c) {
        ASSERT_GT(count[c], 0);
        for (uint32_t d = 0; d < D; ++d) {
            centroid[c * D + d] /= count[c];
            EXPECT_NEAR(r.means[c * D + d], centroid[c * D + d], 1e-4 * (1.0 + std::fabs(centroid[c * D + d])));
        }
    }
    for (uint32_t s = 0; s < S; ++s) {
        double best = 1e300, own = 0.0;
        for (uint32_t c = 0; c < K; ++c) {
            double e = 0.0;
            for (uint32_t d = 0; d < D; ++d) e += std::pow(x[s * D + d] - centroid[c * D + d], 2);
            best = std::min(best, e);
            if (c == r.ids[s]) own = e;
        }
        EXPECT_LE(own, best * (1.0 + 1e-9) + 1e-9) << "sample " << s;
        objective += own;
    }
    EXPECT_NEAR(r.total_error, objective, 1e-9 * objective);
}

// Refining a clustering (every new cluster inside one old cluster) never increases
// the error, for every N.
TEST(PrtCpca, NestedRefinementNeverIncreasesError) {
    const uint32_t D = 6, S = 120;
    const std::vector<float> x = mixture(S, D, 5, 3, 21);
    std::vector<uint32_t> coarse(S), fine(S), finer(S);
    for (uint32_t s = 0; s < S; ++s) {
        coarse[s] = s % 2;
        fine[s] = coarse[s] * 3 + (s / 7) % 3;      // each of 0..2 inside cluster 0, 3..5 inside 1
        finer[s] = fine[s] * 2 + (s / 3) % 2;
    }
    for (uint32_t N = 0; N <= D; ++N) {
        double previous = 1e300;
        for (const auto* ids : {&coarse, &fine, &finer}) {
            const uint32_t K = ids == &coarse ? 2 : ids == &fine ? 6 : 12;
            opal_prt_cpca_desc d = make_desc(x, D, K, N, 0);
            d.initial_cluster_ids = ids->data();
            const Result r = compress(d);
            EXPECT_LE(r.total_error, previous * (1.0 + 1e-12) + 1e-9) << "N " << N << " K " << K;
            previous = r.total_error;
        }
    }
}

// Iterative CPCA never increases its objective from one iteration to the next
// (each run with `iterations` = t is a prefix of the run with t + 1), and beats static PCA of
// its own initial clustering.
TEST(PrtCpca, IterationsNeverIncreaseObjective) {
    const uint32_t D = 6, S = 200;
    const std::vector<float> x = mixture(S, D, 8, 2, 99);
    for (uint32_t N : {0u, 1u, 2u}) {
        double previous = 1e300;
        for (uint32_t t = 0; t <= 10; ++t) {
            const Result r = compress(make_desc(x, D, 8, N, t));
            EXPECT_LE(r.total_error, previous * (1.0 + 1e-12) + 1e-12) << "N " << N << " iterations " << t;
            EXPECT_LE(r.iterations_done, t);
            previous = r.total_error;
        }
    }
}

// Determinism: the same inputs give bit-identical outputs for 1, 2 and 5 threads.
TEST(PrtCpca, DeterministicAcrossThreadCounts) {
    const uint32_t D = 12, S = 300;
    const std::vector<float> x = mixture(S, D, 10, 3, 4);
    opal_prt_cpca_desc d = make_desc(x, D, 40, 3, 6);
    const Result one = compress(d);
    for (uint32_t threads : {2u, 5u}) {
        d.thread_count = threads;
        const Result many = compress(d);
        EXPECT_EQ(std::memcmp(one.means.data(), many.means.data(), one.means.size() * 4), 0);
        EXPECT_EQ(std::memcmp(one.bases.data(), many.bases.data(), one.bases.size() * 4), 0);
        EXPECT_EQ(std::memcmp(one.weights.data(), many.weights.data(), one.weights.size() * 4), 0);
        EXPECT_EQ(one.ids, many.ids);
        EXPECT_EQ(std::memcmp(&one.total_error, &many.total_error, sizeof(double)), 0);
        EXPECT_EQ(one.iterations_done, many.iterations_done);
    }
}

// Cancellation at any progress call returns CANCELLED and writes no output; progress starts at
// 0, ends at 1 and never decreases.
TEST(PrtCpca, CancelLeavesOutputsUntouched) {
    const uint32_t D = 6, S = 100;
    const std::vector<float> x = mixture(S, D, 4, 2, 8);
    struct State {
        int calls = 0, cancel_at = -1;
        std::vector<float> fractions;
    };
    auto callback = [](float fraction, void* user) -> uint32_t {
        auto* st = static_cast<State*>(user);
        st->fractions.push_back(fraction);
        return st->calls++ == st->cancel_at ? 1u : 0u;
    };
    State full;
    opal_prt_cpca_desc d = make_desc(x, D, 20, 2, 4);
    d.progress = callback;
    d.progress_user_data = &full;
    compress(d);
    ASSERT_GE(full.calls, 3);
    EXPECT_EQ(full.fractions.front(), 0.0f);
    EXPECT_EQ(full.fractions.back(), 1.0f);
    for (size_t i = 1; i < full.fractions.size(); ++i) EXPECT_LE(full.fractions[i - 1], full.fractions[i]);
    for (int at : {0, 1, full.calls / 2, full.calls - 1}) {
        State st;
        st.cancel_at = at;
        d.progress_user_data = &st;
        const Result r = run(d);
        EXPECT_EQ(r.status, OPAL_ERROR_CANCELLED) << "cancel at call " << at;
        EXPECT_EQ(r.total_error, -1.0);
        for (float v : r.means) ASSERT_EQ(v, -7.0f);
        for (float v : r.weights) ASSERT_EQ(v, -7.0f);
        for (uint32_t v : r.ids) ASSERT_EQ(v, 0xDEADu);
        for (double v : r.cluster_errors) ASSERT_EQ(v, -7.0);
    }
}

// Robustness: more clusters than samples (every sample ends alone, error 0, surplus clusters
// empty with mean 0), duplicated samples (seeding stops early), N = D.
TEST(PrtCpca, MoreClustersThanSamplesAndDuplicates) {
    const uint32_t D = 4;
    std::vector<float> x = mixture(6, D, 6, 1, 2);
    const Result r = compress(make_desc(x, D, 10, 1, 5));
    EXPECT_NEAR(r.total_error, 0.0, 1e-9);
    std::vector<int> used(10, 0);
    for (uint32_t id : r.ids) ++used[id];
    for (uint32_t c = 0; c < 10; ++c) {
        EXPECT_LE(used[c], 1) << "cluster " << c;
        if (used[c] == 0) {
            for (uint32_t d = 0; d < D; ++d) EXPECT_EQ(r.means[c * D + d], 0.0f);
        }
    }
    std::vector<float> same(5 * D, 2.5f);
    const Result dup = compress(make_desc(same, D, 3, 0, 3));
    EXPECT_EQ(dup.total_error, 0.0);
    const Result full = compress(make_desc(x, D, 2, D, 2));
    EXPECT_NEAR(full.total_error, 0.0, 1e-9);
}

// The CPCA rendering identity: y(v)^T (M_C^0 + sum w^i M_C^i) l = y(v)^T [(M_C^0 l) + sum w^i
// (M_C^i l)], with the per-cluster products from opal_prt_cpca_cluster_products and the
// reconstructed matrices from opal_prt_cpca_reconstruct, for RGB transfer and for monochrome
// transfer under RGB light.
TEST(PrtCpca, ClusterProductsRenderingIdentity) {
    const uint32_t rows = 4, cols = 9;
    for (uint32_t channels : {1u, 3u}) {
        const uint32_t D = channels * rows * cols;
        const std::vector<float> x = mixture(80, D, 4, 3, 17 + channels);
        const Result r = compress(make_desc(x, D, 5, 3, 2));
        const opal_prt_cpca_view v = r.view();
        std::vector<float> light(3 * cols);
        Lcg rng{5};
        for (auto& l : light) l = float(rng.normal());
        const uint32_t C = 3;
        std::vector<float> products(size_t(5) * 4 * C * rows);
        ASSERT_EQ(opal_prt_cpca_cluster_products(&v, channels, rows, cols, 3, light.data(), products.data(),
                                                 products.size()),
                  OPAL_OK)
            << opal_get_last_error_message();
        std::vector<float> matrices(x.size());
        ASSERT_EQ(opal_prt_cpca_reconstruct(&v, matrices.data(), matrices.size()), OPAL_OK);
        const float view_dir[3] = {0.3f, -0.5f, 0.81f};
        float y[4];
        ASSERT_EQ(opal_sh_evaluate(2, view_dir, y, 4), OPAL_OK);
        for (uint32_t s = 0; s < 80; ++s) {
            const uint32_t c = r.ids[s];
            for (uint32_t ch = 0; ch < C; ++ch) {
                double direct = 0.0, factored = 0.0, magnitude = 0.0;
                for (uint32_t j = 0; j < rows; ++j) {
                    double ml = 0.0;
                    const float* m = matrices.data() + size_t(s) * D + (channels == 1 ? 0 : ch) * rows * cols;
                    for (uint32_t i = 0; i < cols; ++i) ml += double(m[j * cols + i]) * light[ch * cols + i];
                    double e = products[((c * 4 + 0) * C + ch) * rows + j];
                    for (uint32_t k = 0; k < 3; ++k)
                        e += double(r.weights[s * 3 + k]) * products[((c * 4 + k + 1) * C + ch) * rows + j];
                    direct += y[j] * ml;
                    factored += y[j] * e;
                    magnitude += std::fabs(y[j] * ml);
                }
                EXPECT_NEAR(direct, factored, 1e-4 * (1.0 + magnitude)) << "sample " << s << " channel " << ch;
            }
        }
    }
}

// Bad input: every argument named, nothing written.
TEST(PrtCpca, BadInputIsRejected) {
    const uint32_t D = 4;
    std::vector<float> x = mixture(10, D, 2, 1, 1);
    auto expect_error = [&](const opal_prt_cpca_desc& d, const char* needle, uint32_t id) {
        const Result r = run(d);
        EXPECT_EQ(r.status, OPAL_ERROR_INVALID_ARGUMENT) << needle;
        EXPECT_EQ(opal_get_last_message_id(), id) << needle << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), needle), nullptr) << opal_get_last_error_message();
        for (float v : r.means) ASSERT_EQ(v, -7.0f);
        EXPECT_EQ(r.total_error, -1.0);
    };
    const opal_prt_cpca_desc good = make_desc(x, D, 2, 1, 2);
    opal_prt_cpca_desc d = good;
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    expect_error(d, "desc", OPAL_MESSAGE_WRONG_STRUCT_TYPE);
    d = good;
    d.header.size = 8;
    expect_error(d, "desc", OPAL_MESSAGE_WRONG_STRUCT_SIZE);
    d = good;
    d.vectors = nullptr;
    expect_error(d, "desc->vectors", OPAL_MESSAGE_NULL_ARGUMENT);
    d = good;
    d.dimension = 0;
    expect_error(d, "desc->dimension", OPAL_MESSAGE_ZERO_SIZE);
    d = good;
    d.dimension = OPAL_PRT_CPCA_MAX_DIMENSION + 1;
    expect_error(d, "desc->dimension", OPAL_MESSAGE_PRT_CPCA_DIMENSION_TOO_LARGE);
    d = good;
    d.cluster_count = 0;
    expect_error(d, "desc->cluster_count", OPAL_MESSAGE_ZERO_SIZE);
    d = good;
    d.cluster_count = OPAL_PRT_CPCA_MAX_CLUSTERS + 1;
    expect_error(d, "desc->cluster_count", OPAL_MESSAGE_PRT_CPCA_TOO_MANY_CLUSTERS);
    d = good;
    d.pca_count = D + 1;
    expect_error(d, "desc->pca_count", OPAL_MESSAGE_PRT_CPCA_PCA_COUNT);
    d = good;
    d.iterations = OPAL_PRT_CPCA_MAX_ITERATIONS + 1;
    expect_error(d, "desc->iterations", OPAL_MESSAGE_PRT_CPCA_TOO_MANY_ITERATIONS);
    std::vector<uint32_t> ids(10, 0);
    ids[3] = 2;
    d = good;
    d.initial_cluster_ids = ids.data();
    expect_error(d, "desc->initial_cluster_ids[3]", OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID);
    std::vector<float> bad = x;
    bad[13] = std::nanf("");
    d = good;
    d.vectors = bad.data();
    expect_error(d, "sample 3, component 1", OPAL_MESSAGE_NOT_FINITE);
    EXPECT_EQ(opal_prt_cpca_compress(nullptr, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_cpca_compress(&good, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "output"), nullptr);

    // Output capacities.
    std::vector<float> means(8), bases(8), weights(10);
    std::vector<uint32_t> out_ids(10);
    opal_prt_cpca_output o;
    std::memset(&o, 0, sizeof(o));
    o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
    o.header.size = sizeof(o);
    o.means = means.data();
    o.means_count = 7;
    o.bases = bases.data();
    o.bases_count = 8;
    o.cluster_ids = out_ids.data();
    o.cluster_ids_count = 10;
    o.weights = weights.data();
    o.weights_count = 10;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "output->means_count"), nullptr);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    o.means_count = 8;
    o.weights_count = 9;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "output->weights_count"), nullptr);
    o.weights_count = 10;
    o.reserved = 1;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "output->reserved"), nullptr);
    o.reserved = 0;
    o.bases = nullptr;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "output->bases"), nullptr);
    o.bases = bases.data();
    o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_ERROR_INVALID_ARGUMENT);
    o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
    EXPECT_EQ(opal_prt_cpca_compress(&good, &o), OPAL_OK) << opal_get_last_error_message();

    // Views.
    const Result r = compress(good);
    opal_prt_cpca_view v = r.view();
    std::vector<float> out(x.size(), -3.0f);
    EXPECT_EQ(opal_prt_cpca_reconstruct(nullptr, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_cpca_reconstruct(&v, out.data(), out.size() - 1), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "out_count"), nullptr);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    opal_prt_cpca_view w = v;
    std::vector<uint32_t> wrong_ids = r.ids;
    wrong_ids[4] = 9;
    w.cluster_ids = wrong_ids.data();
    EXPECT_EQ(opal_prt_cpca_reconstruct(&w, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "view->cluster_ids[4]"), nullptr);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID));
    w = v;
    w.pca_count = D + 1;
    EXPECT_EQ(opal_prt_cpca_reconstruct(&w, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_PCA_COUNT));
    w = v;
    w.bases = nullptr;
    EXPECT_EQ(opal_prt_cpca_reconstruct(&w, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "view->bases"), nullptr);
    std::vector<float> nan_means = r.means;
    nan_means[1] = INFINITY;
    w = v;
    w.means = nan_means.data();
    EXPECT_EQ(opal_prt_cpca_reconstruct(&w, out.data(), out.size()), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "view->means[1]"), nullptr);
    for (float value : out) ASSERT_EQ(value, -3.0f);
    const float light[4] = {1, 0, 0, 0};
    std::vector<float> products(64, -3.0f);
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 2, 2, 1, light, products.data(), products.size()), OPAL_OK);
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 3, 2, 1, light, products.data(), products.size()),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "view->dimension"), nullptr);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_DIMENSION));
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 2, 1, 2, 1, light, products.data(), products.size()),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CHANNELS));
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 2, 2, 2, light, products.data(), products.size()),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "light_channels"), nullptr);
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 2, 2, 1, nullptr, products.data(), products.size()),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 2, 2, 1, light, products.data(), 2 * 2 * 2 - 1),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    const float nan_light[4] = {1, NAN, 0, 0};
    EXPECT_EQ(opal_prt_cpca_cluster_products(&v, 1, 2, 2, 1, nan_light, products.data(), products.size()),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "lighting[1]"), nullptr);
}

}  // namespace
