// The Phong-like lobe's SH convolution factors (opal_prt_glossy_lobe), used by the glossy
// baker and at run time; free of the baker and of Embree.
#pragma once

namespace opal::prt::glossy {

// G_l = (e + 1) integral_0^1 t^e P_l(t) dt for l < order, from P_l's monomial coefficients.
void lobe_factors(int order, double exponent, double* out);

}  // namespace opal::prt::glossy
