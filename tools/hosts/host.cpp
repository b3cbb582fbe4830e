#include "hosts/host.h"

#include <cstring>

namespace opal::hosts {

uint32_t volume_channels(VolumeFormat format) {
    return format == VolumeFormat::RGBA16F || format == VolumeFormat::RGBA32F ? 4u : 1u;
}

uint16_t float_to_half_bits(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    const uint16_t sign = uint16_t((bits >> 16) & 0x8000u);
    const uint32_t magnitude = bits & 0x7FFFFFFFu;
    if (magnitude >= 0x7F800000u)  // infinity or NaN (a quiet NaN stays a NaN)
        return uint16_t(sign | 0x7C00u | (magnitude > 0x7F800000u ? 0x200u : 0u));
    if (magnitude >= 0x477FF000u) return uint16_t(sign | 0x7C00u);  // rounds past 65504
    if (magnitude < 0x38800000u) {
        // A subnormal half (or zero): the value in units of 2^-24, rounded to nearest even.
        if (magnitude < 0x33000000u) return sign;  // below half of the smallest subnormal
        const uint32_t mantissa = (magnitude & 0x7FFFFFu) | 0x800000u;
        // value = mantissa * 2^(e - 150) for the biased exponent e (102..112), so in units of
        // 2^-24 it is mantissa >> (126 - e), a shift of 14..24.
        const uint32_t shift = 126u - (magnitude >> 23);
        const uint32_t kept = mantissa >> shift;
        const uint32_t rest = mantissa & ((1u << shift) - 1u);
        const uint32_t half = 1u << (shift - 1u);
        uint32_t result = kept + ((rest > half || (rest == half && (kept & 1u))) ? 1u : 0u);
        return uint16_t(sign | result);
    }
    // Normal: rebias the exponent, round the 13 dropped mantissa bits to nearest even (a carry
    // into the exponent is the correct next binade).
    uint32_t result = ((magnitude >> 13) - (112u << 10));
    const uint32_t rest = magnitude & 0x1FFFu;
    if (rest > 0x1000u || (rest == 0x1000u && (result & 1u))) ++result;
    return uint16_t(sign | result);
}

std::vector<unsigned char> volume_texel_bytes(VolumeFormat format, const float* texels, size_t count) {
    const size_t values = count * volume_channels(format);
    std::vector<unsigned char> bytes;
    if (format == VolumeFormat::R16F || format == VolumeFormat::RGBA16F) {
        bytes.resize(values * 2);
        for (size_t i = 0; i < values; ++i) {
            const uint16_t half = float_to_half_bits(texels[i]);
            std::memcpy(&bytes[i * 2], &half, 2);
        }
    } else if (format == VolumeFormat::R32UI) {
        bytes.resize(values * 4);
        for (size_t i = 0; i < values; ++i) {
            const uint32_t word = texels[i] > 0.0f ? uint32_t(texels[i]) : 0u;
            std::memcpy(&bytes[i * 4], &word, 4);
        }
    } else {
        bytes.resize(values * 4);
        std::memcpy(bytes.data(), texels, values * 4);
    }
    return bytes;
}

uint32_t Host::debug_message_count() const {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    return debug_count_;
}

std::string Host::debug_messages() const {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    return debug_text_;
}

void Host::clear_debug_messages() {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    debug_count_ = 0;
    debug_text_.clear();
}

void Host::record_debug_message(const char* prefix, const char* text, size_t length) {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    ++debug_count_;
    if (debug_text_.size() < 16384) {
        debug_text_ += prefix;
        debug_text_.append(text, length);
        debug_text_ += '\n';
    }
}

}  // namespace opal::hosts
