// C ABI of the glossy lobe factors (opal_prt_glossy_lobe), used at run time.
#include "capi/guard.h"
#include "capi/prt_glossy_checks.h"
#include "core/structs.h"
#include "prt/glossy/lobe.h"
#include "prt/sh/sh.h"

#include <opal/opal_prt.h>

using namespace opal;
namespace glossy = opal::prt::glossy;
namespace sh = opal::prt::sh;

extern "C" {

OPAL_API opal_result opal_prt_glossy_lobe(uint32_t order, float exponent, float* out, uint32_t out_count) {
    return capi::guarded("opal_prt_glossy_lobe", [&]() -> opal_result {
        if (order < uint32_t(sh::kMinOrder) || order > uint32_t(sh::kMaxOrder))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SH_ORDER,
                              "order is %u; it must be %d..%d", order, sh::kMinOrder, sh::kMaxOrder);
        OPAL_TRY(capi::check_glossy_exponent(exponent, "exponent"));
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        if (out_count < order)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                              "out_count is %u; order %u needs %u floats", out_count, order, order);
        double g[sh::kMaxOrder];
        glossy::lobe_factors(int(order), double(exponent), g);
        for (uint32_t l = 0; l < order; ++l) out[l] = float(g[l]);
        return OPAL_OK;
    });
}

}  // extern "C"
