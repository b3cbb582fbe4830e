// The Phong-like lobe exponent's check, shared by the glossy baker (libopal_bake) and
// opal_prt_glossy_lobe (libopal).
#pragma once

#include "core/result.h"

#include <opal/opal_prt.h>

#include <cmath>

namespace opal::capi {

inline core::Result check_glossy_exponent(float exponent, const char* argument) {
    if (!std::isfinite(exponent))
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE, "%s is %g; it must be finite",
                          argument, double(exponent));
    if (exponent < 0.0f || exponent > OPAL_PRT_GLOSSY_MAX_EXPONENT)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_GLOSSY_EXPONENT,
                          "%s is %g; it must be in [0, %g]", argument, double(exponent),
                          double(OPAL_PRT_GLOSSY_MAX_EXPONENT));
    return OPAL_OK;
}

}  // namespace opal::capi
