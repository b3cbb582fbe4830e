// Iterative clustered PCA (Sloan et al. 2003), the CPU core behind opal_prt_cpca_compress. The
// algorithm, tie rules and determinism guarantees are documented in opal_prt.h ("CPCA
// COMPRESSION"). No validation here: the C ABI layer checks every argument first.
#pragma once

#include <cstdint>
#include <vector>

namespace opal::prt::cpca {

struct Settings {
    uint32_t samples = 0;    // S
    uint32_t dimension = 0;  // D
    uint32_t clusters = 1;   // K
    uint32_t pca = 0;        // N <= D
    uint32_t iterations = 0;
    uint64_t seed = 0;
    uint32_t thread_count = 1;                    // >= 1
    const uint32_t* initial_ids = nullptr;        // optional, S ids < K
    uint32_t (*progress)(float fraction, void* user_data) = nullptr;
    void* progress_user_data = nullptr;
};

struct Model {
    std::vector<double> means;    // K * D
    std::vector<double> bases;    // K * N * D
    std::vector<uint32_t> ids;    // S
    std::vector<double> weights;  // S * N
    std::vector<double> cluster_errors;  // K
    std::vector<double> sample_errors;   // S
    double total_error = 0.0;
    uint32_t iterations_done = 0;
};

enum class Status { Ok, Cancelled };

// Runs iterative CPCA on S vectors of D floats (vectors[s * D + d]).
Status compress(const float* vectors, const Settings& settings, Model* out);

// Eigen-decomposition of the symmetric n x n matrix `a` (row-major, destroyed) by Householder
// tridiagonalisation and the implicit QL algorithm: values[k] and column k of `vectors`
// (vectors[row * n + k]) are the eigenpairs, unsorted.
void symmetric_eigen(int n, std::vector<double>& a, std::vector<double>& values, std::vector<double>& vectors);

}  // namespace opal::prt::cpca
