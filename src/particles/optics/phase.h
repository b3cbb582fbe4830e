// Phase functions of the dust and smoke media (Umenhoffer et al. 2006): Henyey-Greenstein and the
// Cornette-Shanks form the paper prints, and the 2D lookup table over (cos theta, g) a shader
// samples. mu = cos theta is the cosine of the scattering angle (1 = no deflection); |g| < 1.
#pragma once

#include <cstdint>

namespace opal::particles::optics {

enum class PhaseFunction { HenyeyGreenstein = 0, CornetteShanks = 1 };

// (1 - g^2) / (4 pi (1 + g^2 - 2 g mu)^(3/2)); mean cosine g.
double henyey_greenstein(double mu, double g);

// 3 (1 - g^2) (1 + mu^2) / (8 pi (2 + g^2) (1 + g^2 - 2 g mu)^(3/2)) (Cornette & Shanks 1992);
// Rayleigh-like 3 (1 + mu^2) / (16 pi) at g = 0.
double cornette_shanks(double mu, double g);

double phase(PhaseFunction function, double mu, double g);

// table[j * cos_count + i] = phase(mu_i, g_j), mu_i = -1 + 2 i / (cos_count - 1),
// g_j = g_min + (g_max - g_min) j / (g_count - 1) (g_min alone when g_count = 1).
// cos_count >= 2, g_count >= 1.
void phase_table(PhaseFunction function, uint32_t cos_count, uint32_t g_count, double g_min, double g_max,
                 float* table);

}  // namespace opal::particles::optics
