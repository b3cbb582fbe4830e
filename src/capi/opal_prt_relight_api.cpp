// C ABI of CPU relighting (opal_prt.h, opal_prt_relight_vertices): argument checks, then the
// core in prt/relight. The output is written only once every argument has passed.
#include "capi/guard.h"
#include "capi/threads.h"
#include "core/structs.h"
#include "prt/relight/relight.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>


using namespace opal;
namespace sh = opal::prt::sh;

extern "C" {

OPAL_API opal_result opal_prt_relight_vertices(uint32_t order, uint32_t channels, const float* transfer,
                                               uint32_t vertex_count, const float* lighting,
                                               const float* albedos, uint32_t thread_count, float* out,
                                               uint64_t out_count) {
    return capi::guarded("opal_prt_relight_vertices", [&]() -> opal_result {
        if (order < uint32_t(sh::kMinOrder) || order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER,
                              "order is %u; it must be %d..%d", order, sh::kMinOrder, sh::kMaxOrder);
        if (channels != 1 && channels != 3)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_CHANNELS,
                              "channels is %u; it must be 1 or 3", channels);
        OPAL_TRY(core::check_not_null(nullptr, transfer, "transfer"));
        if (vertex_count == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "vertex_count is 0; it must be > 0");
        OPAL_TRY(core::check_not_null(nullptr, lighting, "lighting"));
        OPAL_TRY(core::check_finite(nullptr, lighting, 3 * order * order, "lighting"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        const uint64_t need = 3 * uint64_t(vertex_count);
        if (out_count < need)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                              "out_count is %llu but %u vertices need %llu floats", (unsigned long long)out_count,
                              vertex_count, (unsigned long long)need);
        prt::relight::Input input;
        input.order = int(order);
        input.channels = int(channels);
        input.transfer = transfer;
        input.vertex_count = vertex_count;
        input.lighting = lighting;
        input.albedos = albedos;
        prt::relight::relight(input, capi::resolve_thread_count(thread_count), out);
        return OPAL_OK;
    });
}

}  // extern "C"
