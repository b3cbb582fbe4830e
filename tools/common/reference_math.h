// CPU references for what the diagnostic shaders compute, shared by the unit tests and the
// conformance suite so each answer is written once.
#pragma once

#include <cstdint>

namespace opal::tools {

// integer_hash.comp's hash (the "lowbias32" integer mix).
uint32_t integer_hash(uint32_t x);

// An IEEE 754 binary16 value as float: exact for every half, including subnormals, infinities
// and NaN.
float half_to_float(uint16_t half);

}  // namespace opal::tools
