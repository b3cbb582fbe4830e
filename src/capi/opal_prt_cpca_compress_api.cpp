// C ABI of CPCA compression (opal_prt.h, "glossy transfer and CPCA compression"): argument
// checks, then the CPU core in prt/cpca. Results are computed into private buffers and copied
// out only on success, so a failed or cancelled call leaves every output untouched.
#include "capi/guard.h"
#include "capi/prt_cpca_checks.h"
#include "capi/prt_mesh_checks.h"
#include "core/structs.h"
#include "prt/cpca/cpca.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <thread>
#include <vector>

using namespace opal;
namespace cpca = opal::prt::cpca;

extern "C" {

OPAL_API opal_result opal_prt_cpca_compress(const opal_prt_cpca_desc* desc, opal_prt_cpca_output* output) {
    return capi::guarded("opal_prt_cpca_compress", [&]() -> opal_result {
        opal_prt_cpca_desc d;
        OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC,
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
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_DIMENSION_TOO_LARGE,
                              "desc->dimension is %u; it must be at most %d", d.dimension, OPAL_PRT_CPCA_MAX_DIMENSION);
        if (d.cluster_count == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "desc->cluster_count is 0; it must be > 0");
        if (d.cluster_count > OPAL_PRT_CPCA_MAX_CLUSTERS)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_TOO_MANY_CLUSTERS,
                              "desc->cluster_count is %u; it must be at most %d", d.cluster_count,
                              OPAL_PRT_CPCA_MAX_CLUSTERS);
        if (d.pca_count > d.dimension)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_PCA_COUNT,
                              "desc->pca_count is %u; it must be <= desc->dimension %u", d.pca_count, d.dimension);
        if (d.iterations > OPAL_PRT_CPCA_MAX_ITERATIONS)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_TOO_MANY_ITERATIONS,
                              "desc->iterations is %u; it must be at most %d", d.iterations,
                              OPAL_PRT_CPCA_MAX_ITERATIONS);
        const uint64_t S = d.sample_count, D = d.dimension, K = d.cluster_count, N = d.pca_count;
        OPAL_TRY(capi::check_vectors(d.vectors, S * D, d.dimension, "desc->vectors"));
        if (d.initial_cluster_ids)
            for (uint32_t s = 0; s < d.sample_count; ++s)
                if (d.initial_cluster_ids[s] >= d.cluster_count)
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID,
                                      "desc->initial_cluster_ids[%u] is %u; it must be < desc->cluster_count %u", s,
                                      d.initial_cluster_ids[s], d.cluster_count);

        OPAL_TRY(core::check_output_struct(nullptr, output, OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT,
                                           sizeof(opal_prt_cpca_output), "output"));
        const opal_prt_cpca_output& o = *output;
        OPAL_TRY(core::walk_chain(nullptr, o.header.next, "output->header.next", nullptr, 0, nullptr));
        if (o.reserved != 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                              "output->reserved is %u; it must be 0", o.reserved);
        OPAL_TRY(core::check_not_null(nullptr, o.means, "output->means"));
        OPAL_TRY(capi::check_capacity(o.means_count, K * D, "output->means_count", "cluster_count x dimension"));
        OPAL_TRY(core::check_not_null(nullptr, o.cluster_ids, "output->cluster_ids"));
        OPAL_TRY(capi::check_capacity(o.cluster_ids_count, S, "output->cluster_ids_count", "sample_count"));
        if (N > 0) {
            OPAL_TRY(core::check_not_null(nullptr, o.bases, "output->bases"));
            OPAL_TRY(capi::check_capacity(o.bases_count, K * N * D, "output->bases_count",
                                    "cluster_count x pca_count x dimension"));
            OPAL_TRY(core::check_not_null(nullptr, o.weights, "output->weights"));
            OPAL_TRY(capi::check_capacity(o.weights_count, S * N, "output->weights_count", "sample_count x pca_count"));
        }
        if (o.cluster_errors)
            OPAL_TRY(capi::check_capacity(o.cluster_errors_count, K, "output->cluster_errors_count", "cluster_count"));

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

}  // extern "C"
