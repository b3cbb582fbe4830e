// C ABI of CPCA compression (opal_prt.h, "glossy transfer and CPCA compression"): argument
// checks, then the CPU core in prt/cpca. Results are computed into private buffers and copied
// out only on success, so a failed or cancelled call leaves every output untouched.
#include "capi/guard.h"
#include "capi/prt_mesh_checks.h"
#include "core/structs.h"
#include "prt/cpca/cpca.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <thread>
#include <vector>

using namespace opal;
namespace cpca = opal::prt::cpca;

namespace {


// Every element of `count` floats must be finite; the message names the (sample, component).
core::Result check_vectors(const float* values, uint64_t count, uint32_t dimension, const char* argument) {
    for (uint64_t e = 0; e < count; ++e)
        if (!std::isfinite(values[e]))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                              "%s[%llu] (sample %llu, component %llu) is %g; it must be finite", argument,
                              (unsigned long long)e, (unsigned long long)(e / dimension),
                              (unsigned long long)(e % dimension), double(values[e]));
    return OPAL_OK;
}

core::Result check_capacity(uint64_t have, uint64_t need, const char* argument, const char* what) {
    if (have < need)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                          "%s is %llu but %s need %llu", argument, (unsigned long long)have, what,
                          (unsigned long long)need);
    return OPAL_OK;
}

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
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                          "view->pca_count is %u; it must be <= view->dimension %u", v.pca_count, v.dimension);
    OPAL_TRY(core::check_not_null(nullptr, v.means, "view->means"));
    OPAL_TRY(core::check_not_null(nullptr, v.cluster_ids, "view->cluster_ids"));
    if (v.pca_count > 0) {
        OPAL_TRY(core::check_not_null(nullptr, v.bases, "view->bases"));
        OPAL_TRY(core::check_not_null(nullptr, v.weights, "view->weights"));
    }
    for (uint32_t s = 0; s < v.sample_count; ++s)
        if (v.cluster_ids[s] >= v.cluster_count)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "view->cluster_ids[%u] is %u; it must be < view->cluster_count %u", s, v.cluster_ids[s],
                              v.cluster_count);
    OPAL_TRY(check_vectors(v.means, uint64_t(v.cluster_count) * v.dimension, v.dimension, "view->means"));
    if (v.pca_count > 0) {
        OPAL_TRY(check_vectors(v.bases, uint64_t(v.cluster_count) * v.pca_count * v.dimension, v.dimension,
                               "view->bases"));
        OPAL_TRY(check_vectors(v.weights, uint64_t(v.sample_count) * v.pca_count, v.pca_count, "view->weights"));
    }
    return OPAL_OK;
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_prt_cpca_compress(const opal_prt_cpca_desc* desc, opal_prt_cpca_output* output) {
    return capi::guarded("opal_prt_cpca_compress", [&]() -> opal_result {
        opal_prt_cpca_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, opal_structure_type(OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC),
                                   sizeof(opal_prt_cpca_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        OPAL_TRY(core::check_not_null(nullptr, d.vectors, "desc->vectors"));
        if (d.sample_count == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "desc->sample_count is 0; it must be > 0");
        if (d.dimension == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "desc->dimension is 0; it must be > 0");
        if (d.dimension > OPAL_PRT_CPCA_MAX_DIMENSION)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "desc->dimension is %u; it must be at most %d", d.dimension, OPAL_PRT_CPCA_MAX_DIMENSION);
        if (d.cluster_count == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "desc->cluster_count is 0; it must be > 0");
        if (d.cluster_count > OPAL_PRT_CPCA_MAX_CLUSTERS)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "desc->cluster_count is %u; it must be at most %d", d.cluster_count,
                              OPAL_PRT_CPCA_MAX_CLUSTERS);
        if (d.pca_count > d.dimension)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "desc->pca_count is %u; it must be <= desc->dimension %u", d.pca_count, d.dimension);
        if (d.iterations > OPAL_PRT_CPCA_MAX_ITERATIONS)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "desc->iterations is %u; it must be at most %d", d.iterations,
                              OPAL_PRT_CPCA_MAX_ITERATIONS);
        const uint64_t S = d.sample_count, D = d.dimension, K = d.cluster_count, N = d.pca_count;
        OPAL_TRY(check_vectors(d.vectors, S * D, d.dimension, "desc->vectors"));
        if (d.initial_cluster_ids)
            for (uint32_t s = 0; s < d.sample_count; ++s)
                if (d.initial_cluster_ids[s] >= d.cluster_count)
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                                      "desc->initial_cluster_ids[%u] is %u; it must be < desc->cluster_count %u", s,
                                      d.initial_cluster_ids[s], d.cluster_count);

        OPAL_TRY(core::check_output_struct(nullptr, output, OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT,
                                           sizeof(opal_prt_cpca_output), "output"));
        const opal_prt_cpca_output& o = *output;
        OPAL_TRY(core::walk_chain(nullptr, o.header.next, "output->header.next", nullptr, 0, nullptr));
        if (o.reserved != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "output->reserved is %u; it must be 0", o.reserved);
        OPAL_TRY(core::check_not_null(nullptr, o.means, "output->means"));
        OPAL_TRY(check_capacity(o.means_count, K * D, "output->means_count", "cluster_count x dimension"));
        OPAL_TRY(core::check_not_null(nullptr, o.cluster_ids, "output->cluster_ids"));
        OPAL_TRY(check_capacity(o.cluster_ids_count, S, "output->cluster_ids_count", "sample_count"));
        if (N > 0) {
            OPAL_TRY(core::check_not_null(nullptr, o.bases, "output->bases"));
            OPAL_TRY(check_capacity(o.bases_count, K * N * D, "output->bases_count",
                                    "cluster_count x pca_count x dimension"));
            OPAL_TRY(core::check_not_null(nullptr, o.weights, "output->weights"));
            OPAL_TRY(check_capacity(o.weights_count, S * N, "output->weights_count", "sample_count x pca_count"));
        }
        if (o.cluster_errors)
            OPAL_TRY(check_capacity(o.cluster_errors_count, K, "output->cluster_errors_count", "cluster_count"));

        cpca::Settings st;
        st.samples = d.sample_count;
        st.dimension = d.dimension;
        st.clusters = d.cluster_count;
        st.pca = d.pca_count;
        st.iterations = d.iterations;
        st.seed = d.seed;
        st.thread_count = capi::resolve_thread_count(d.thread_count);
        st.initial_ids = d.initial_cluster_ids;
        st.progress = d.progress;
        st.progress_user_data = d.progress_user_data;
        cpca::Model model;
        if (cpca::compress(d.vectors, st, &model) == cpca::Status::Cancelled)
            return core::fail(nullptr, OPAL_ERROR_CANCELLED, OPAL_MESSAGE_CANCELLED,
                              "opal_prt_cpca_compress: cancelled by the progress callback");
        for (size_t e = 0; e < model.means.size(); ++e) o.means[e] = float(model.means[e]);
        for (size_t e = 0; e < model.ids.size(); ++e) o.cluster_ids[e] = model.ids[e];
        if (N > 0) {
            for (size_t e = 0; e < model.bases.size(); ++e) o.bases[e] = float(model.bases[e]);
            for (size_t e = 0; e < model.weights.size(); ++e) o.weights[e] = float(model.weights[e]);
        }
        if (o.cluster_errors)
            for (size_t c = 0; c < model.cluster_errors.size(); ++c) o.cluster_errors[c] = model.cluster_errors[c];
        output->total_error = model.total_error;
        output->iterations_done = model.iterations_done;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_cpca_reconstruct(const opal_prt_cpca_view* view, float* out, uint64_t out_count) {
    return capi::guarded("opal_prt_cpca_reconstruct", [&]() -> opal_result {
        OPAL_TRY(check_view(view));
        const opal_prt_cpca_view& v = *view;
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t D = v.dimension, N = v.pca_count;
        OPAL_TRY(check_capacity(out_count, uint64_t(v.sample_count) * D, "out_count", "sample_count x dimension"));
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
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "channels is %u; it must be 1 or 3", channels);
        if (light_channels != 1 && light_channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "light_channels is %u; it must be 1 or 3", light_channels);
        if (rows == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "rows is 0; it must be > 0");
        if (cols == 0) return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "cols is 0; it must be > 0");
        if (uint64_t(channels) * rows * cols != v.dimension)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_VALUE,
                              "view->dimension is %u but channels %u x rows %u x cols %u is %llu", v.dimension,
                              channels, rows, cols, (unsigned long long)(uint64_t(channels) * rows * cols));
        OPAL_TRY(core::check_not_null(nullptr, lighting, "lighting"));
        OPAL_TRY(core::check_finite(nullptr, lighting, light_channels * cols, "lighting"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t C = channels > light_channels ? channels : light_channels;
        const uint64_t K = v.cluster_count, N = v.pca_count, D = v.dimension;
        OPAL_TRY(check_capacity(out_count, K * (N + 1) * C * rows, "out_count",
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
