#include "common/reference_math.h"

#include <cmath>

namespace opal::tools {

uint32_t integer_hash(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float half_to_float(uint16_t half) {
    const uint32_t exponent = (half >> 10) & 0x1F, mantissa = half & 0x3FF;
    float magnitude;
    if (exponent == 0) magnitude = std::ldexp(float(mantissa), -24);
    else if (exponent == 31) magnitude = mantissa ? NAN : INFINITY;
    else magnitude = std::ldexp(float(mantissa | 0x400), int(exponent) - 25);
    return (half & 0x8000) ? -magnitude : magnitude;
}

}  // namespace opal::tools
