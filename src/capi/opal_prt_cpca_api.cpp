// C ABI of CPCA-compressed data at run time (opal_prt.h, "glossy transfer and CPCA
// compression"): reconstruction and the per-cluster products of CPCA rendering. The compression
// itself (a baker) is in opal_prt_cpca_compress_api.cpp, in libopal_bake.
#include "capi/guard.h"
#include "capi/prt_cpca_checks.h"
#include "core/structs.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <vector>

using namespace opal;

namespace {

// The checks opal_prt_cpca_reconstruct and opal_prt_cpca_cluster_products share.
core::Result check_view(const opal_prt_cpca_view* view) {
    OPAL_TRY(core::check_not_null(nullptr, view, "view"));
    const opal_prt_cpca_view& v = *view;
    if (v.dimension == 0)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "view->dimension is 0; it must be > 0");
    if (v.cluster_count == 0)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "view->cluster_count is 0; it must be > 0");
    if (v.sample_count == 0)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "view->sample_count is 0; it must be > 0");
    if (v.pca_count > v.dimension)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_PCA_COUNT,
                          "view->pca_count is %u; it must be <= view->dimension %u", v.pca_count, v.dimension);
    OPAL_TRY(core::check_not_null(nullptr, v.means, "view->means"));
    OPAL_TRY(core::check_not_null(nullptr, v.cluster_ids, "view->cluster_ids"));
    if (v.pca_count > 0) {
        OPAL_TRY(core::check_not_null(nullptr, v.bases, "view->bases"));
        OPAL_TRY(core::check_not_null(nullptr, v.weights, "view->weights"));
    }
    for (uint32_t s = 0; s < v.sample_count; ++s)
        if (v.cluster_ids[s] >= v.cluster_count)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID,
                              "view->cluster_ids[%u] is %u; it must be < view->cluster_count %u", s, v.cluster_ids[s],
                              v.cluster_count);
    OPAL_TRY(capi::check_vectors(v.means, uint64_t(v.cluster_count) * v.dimension, v.dimension, "view->means"));
    if (v.pca_count > 0) {
        OPAL_TRY(capi::check_vectors(v.bases, uint64_t(v.cluster_count) * v.pca_count * v.dimension, v.dimension,
                               "view->bases"));
        OPAL_TRY(capi::check_vectors(v.weights, uint64_t(v.sample_count) * v.pca_count, v.pca_count, "view->weights"));
    }
    return OPAL_OK;
}

}  // namespace

extern "C" {


OPAL_API opal_result opal_prt_cpca_reconstruct(const opal_prt_cpca_view* view, float* out, uint64_t out_count) {
    return capi::guarded("opal_prt_cpca_reconstruct", [&]() -> opal_result {
        OPAL_TRY(check_view(view));
        const opal_prt_cpca_view& v = *view;
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t D = v.dimension, N = v.pca_count;
        OPAL_TRY(capi::check_capacity(out_count, uint64_t(v.sample_count) * D, "out_count", "sample_count x dimension"));
        for (uint32_t s = 0; s < v.sample_count; ++s) {
            const uint64_t c = v.cluster_ids[s];
            for (uint64_t d = 0; d < D; ++d) {
                double x = double(v.means[c * D + d]);
                for (uint64_t k = 0; k < N; ++k)
                    x += double(v.weights[s * N + k]) * double(v.bases[(c * N + k) * D + d]);
                out[s * D + d] = float(x);
            }
        }
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_cpca_cluster_products(const opal_prt_cpca_view* view, uint32_t channels, uint32_t rows,
                                                    uint32_t cols, uint32_t light_channels, const float* lighting,
                                                    float* out, uint64_t out_count) {
    return capi::guarded("opal_prt_cpca_cluster_products", [&]() -> opal_result {
        OPAL_TRY(check_view(view));
        const opal_prt_cpca_view& v = *view;
        if (channels != 1 && channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS,
                              "channels is %u; it must be 1 or 3", channels);
        if (light_channels != 1 && light_channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS,
                              "light_channels is %u; it must be 1 or 3", light_channels);
        if (rows == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "rows is 0; it must be > 0");
        if (cols == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "cols is 0; it must be > 0");
        if (uint64_t(channels) * rows * cols != v.dimension)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_DIMENSION,
                              "view->dimension is %u but channels %u x rows %u x cols %u is %llu", v.dimension,
                              channels, rows, cols, (unsigned long long)(uint64_t(channels) * rows * cols));
        OPAL_TRY(core::check_not_null(nullptr, lighting, "lighting"));
        OPAL_TRY(core::check_finite(nullptr, lighting, light_channels * cols, "lighting"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t C = channels > light_channels ? channels : light_channels;
        const uint64_t K = v.cluster_count, N = v.pca_count, D = v.dimension;
        OPAL_TRY(capi::check_capacity(out_count, K * (N + 1) * C * rows, "out_count",
                                "cluster_count x (pca_count + 1) x channels x rows"));
        for (uint64_t c = 0; c < K; ++c)
            for (uint64_t k = 0; k <= N; ++k) {
                const float* matrix = k == 0 ? v.means + c * D : v.bases + (c * N + k - 1) * D;
                for (uint64_t ch = 0; ch < C; ++ch) {
                    const float* m = matrix + (channels == 1 ? 0 : ch) * rows * cols;
                    const float* l = lighting + (light_channels == 1 ? 0 : ch) * cols;
                    for (uint64_t j = 0; j < rows; ++j) {
                        double sum = 0.0;
                        for (uint64_t i = 0; i < cols; ++i) sum += double(m[j * cols + i]) * double(l[i]);
                        out[((c * (N + 1) + k) * C + ch) * rows + j] = float(sum);
                    }
                }
            }
        return OPAL_OK;
    });
}

}  // extern "C"
