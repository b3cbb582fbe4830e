#include "common/analytic_sky.h"

#include <opal/opal_prt.h>

#include <cmath>
#include <cstring>

namespace opal::tools {

void analytic_sky(const double d[3], double rgb[3]) {
    const double sun[3] = {0.48, 0.75, 0.45};
    const double sl = std::sqrt(sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2]);
    const double cosine = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl;
    const double lobe = std::exp((cosine - 1.0) / 0.08);
    const double up = 0.5 + 0.5 * d[1];
    const double base[3] = {0.35, 0.45, 0.7}, sun_rgb[3] = {4.0, 3.4, 2.6}, ground[3] = {0.25, 0.2, 0.15};
    for (int c = 0; c < 3; ++c) rgb[c] = (d[1] >= 0.0 ? base[c] * up : ground[c]) + sun_rgb[c] * lobe;
}

std::vector<float> analytic_sky_sh(uint32_t order) {
    constexpr double kPi = 3.14159265358979323846;
    const uint32_t w = 512, h = 256;
    std::vector<float> map(size_t(w) * h * 3);
    for (uint32_t row = 0; row < h; ++row)
        for (uint32_t col = 0; col < w; ++col) {
            const double theta = kPi * (row + 0.5) / h, phi = 2.0 * kPi * (col + 0.5) / w;
            const double d[3] = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
            double rgb[3];
            analytic_sky(d, rgb);
            for (int c = 0; c < 3; ++c) map[(size_t(row) * w + col) * 3 + c] = float(rgb[c]);
        }
    opal_sh_equirect_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = map.data();
    desc.width = w;
    desc.height = h;
    desc.order = order;
    std::vector<float> l(3 * size_t(order) * order);
    if (opal_sh_project_equirect(&desc, l.data(), uint32_t(l.size())) != OPAL_OK) l.clear();
    return l;
}

void evaluate_sh_rgb(uint32_t order, const float* l, const double d[3], double rgb[3]) {
    const uint32_t n = order * order;
    const float direction[3] = {float(d[0]), float(d[1]), float(d[2])};
    float y[OPAL_SH_MAX_COEFFICIENTS];
    opal_sh_evaluate(order, direction, y, OPAL_SH_MAX_COEFFICIENTS);
    for (uint32_t c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (uint32_t i = 0; i < n; ++i) sum += double(l[c * n + i]) * y[i];
        rgb[c] = sum;
    }
}

}  // namespace opal::tools
