#include "particles/optics/shading.h"

namespace opal::particles::optics {

void blend_over(const double source[4], double destination[4]) {
    const double keep = 1.0 - source[3];
    for (int c = 0; c < 4; ++c) destination[c] = source[c] + keep * destination[c];
}

}  // namespace opal::particles::optics
