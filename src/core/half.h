// IEEE 754 binary16 ("half") from float, rounded to nearest even: what RGBA16F texture data
// needs. Finite inputs beyond the half range become +/-infinity, NaN stays NaN.
#pragma once

#include <cstdint>
#include <cstring>

namespace opal::core {

inline uint16_t float_to_half(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof(bits));
    const uint32_t sign = (bits >> 16) & 0x8000u;
    const uint32_t exponent = (bits >> 23) & 0xFFu;
    uint32_t mantissa = bits & 0x7FFFFFu;
    if (exponent == 0xFFu) return uint16_t(sign | 0x7C00u | (mantissa ? 0x200u : 0u));
    const int32_t e = int32_t(exponent) - 127 + 15;
    if (e >= 31) return uint16_t(sign | 0x7C00u);
    if (e <= 0) {
        // Subnormal half (or zero): shift the mantissa with its implicit bit into place.
        if (e < -10) return uint16_t(sign);
        mantissa |= 0x800000u;
        const uint32_t shift = uint32_t(14 - e);
        const uint32_t half_mantissa = mantissa >> shift;
        const uint32_t remainder = mantissa & ((1u << shift) - 1u);
        const uint32_t halfway = 1u << (shift - 1);
        uint32_t result = half_mantissa;
        if (remainder > halfway || (remainder == halfway && (half_mantissa & 1u))) ++result;
        return uint16_t(sign | result);
    }
    uint32_t result = (uint32_t(e) << 10) | (mantissa >> 13);
    const uint32_t remainder = mantissa & 0x1FFFu;
    // A carry out of the mantissa correctly bumps the exponent (up to infinity).
    if (remainder > 0x1000u || (remainder == 0x1000u && (result & 1u))) ++result;
    return uint16_t(sign | result);
}

}  // namespace opal::core
