// An analytic outdoor environment for tests: a blue sky gradient over a brown ground with a
// bright warm sun lobe, +Y up; and its SH projection. Smooth enough to band-limit at order 6,
// directional enough to cast clear shadows.
#pragma once

#include <cstdint>
#include <vector>

namespace opal::tools {

// Linear RGB radiance arriving from unit direction d.
void analytic_sky(const double d[3], double rgb[3]);

// The RGB SH projection (channel-major, opal_prt.h's convention) of analytic_sky at `order`,
// from a 512 x 256 equirect map through opal_sh_project_equirect. Empty on failure.
std::vector<float> analytic_sky_sh(uint32_t order);

// The band-limited radiance of RGB coefficients `l` (order^2 per channel) in direction d.
void evaluate_sh_rgb(uint32_t order, const float* l, const double d[3], double rgb[3]);

}  // namespace opal::tools
