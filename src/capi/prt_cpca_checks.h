// Checks shared by the CPCA compression (libopal_bake) and the run-time CPCA functions (libopal).
#pragma once

#include "core/result.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <cstdint>

namespace opal::capi {

inline core::Result check_vectors(const float* values, uint64_t count, uint32_t dimension, const char* argument) {
    for (uint64_t e = 0; e < count; ++e)
        if (!std::isfinite(values[e]))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NOT_FINITE,
                              "%s[%llu] (sample %llu, component %llu) is %g; it must be finite", argument,
                              (unsigned long long)e, (unsigned long long)(e / dimension),
                              (unsigned long long)(e % dimension), double(values[e]));
    return OPAL_OK;
}

inline core::Result check_capacity(uint64_t have, uint64_t need, const char* argument, const char* what) {
    if (have < need)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                          "%s is %llu but %s need %llu", argument, (unsigned long long)have, what,
                          (unsigned long long)need);
    return OPAL_OK;
}

}  // namespace opal::capi
