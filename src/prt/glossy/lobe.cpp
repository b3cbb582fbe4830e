#include "prt/glossy/lobe.h"

#include "prt/sh/sh.h"

namespace opal::prt::glossy {

namespace sh = opal::prt::sh;

void lobe_factors(int order, double exponent, double* out) {
    // Monomial coefficients of P_l by (l+1) P_{l+1} = (2l+1) t P_l - l P_{l-1}.
    double p[sh::kMaxOrder + 1][sh::kMaxOrder + 1] = {};
    p[0][0] = 1.0;
    p[1][1] = 1.0;
    for (int l = 1; l + 1 < order; ++l)
        for (int k = 0; k <= l + 1; ++k)
            p[l + 1][k] = ((k > 0 ? (2.0 * l + 1.0) * p[l][k - 1] : 0.0) - double(l) * p[l - 1][k]) / double(l + 1);
    for (int l = 0; l < order; ++l) {
        double integral = 0.0;
        for (int k = 0; k <= l; ++k) integral += p[l][k] / (exponent + double(k) + 1.0);
        out[l] = (exponent + 1.0) * integral;
    }
}

}  // namespace opal::prt::glossy
