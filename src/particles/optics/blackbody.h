// Black-body colour for fire (Umenhoffer et al. 2006, section 5.2): Planck's law weighted by the
// CIE 1931 2-degree colour-matching functions, to absolute XYZ and to linear sRGB (Rec. 709
// primaries, D65), and the paper's 1D colour table BBRad.
#pragma once

#include <cstdint>

namespace opal::particles::optics {

// The integration grid: 360..830 nm in 1 nm steps, trapezoidal weights.
constexpr double kFirstWavelength = 360.0;
constexpr double kLastWavelength = 830.0;

// CIE 1931 2-degree colour-matching functions (x-bar, y-bar, z-bar) at a wavelength in nm, by
// the multi-lobe piecewise-Gaussian fit of Wyman, Sloan & Shirley, "Simple Analytic
// Approximations to the CIE XYZ Color Matching Functions", JCGT 2(2) 2013, eq. 4.
void cie1931_color_matching(double wavelength_nm, double xyz[3]);

// Planck's spectral radiance 2 h c^2 / (lambda^5 (exp(h c / (lambda k T)) - 1)) in
// W sr^-1 m^-2 per nanometre of wavelength.
double planck_radiance(double wavelength_nm, double temperature);

// XYZ of a black body with Y its luminance in cd/m^2 (683 lm/W times the y-bar integral).
void blackbody_xyz(double temperature, double xyz[3]);

// Linear Rec. 709 / sRGB (D65) from XYZ, by the matrix derived from the primaries'
// chromaticities (R 0.64 0.33, G 0.30 0.60, B 0.15 0.06, white 0.3127 0.3290).
void xyz_to_linear_srgb(const double xyz[3], double rgb[3]);

// Y of linear sRGB: the Y row of the same matrix (0.2126, 0.7152, 0.0722).
double linear_srgb_luminance(const double rgb[3]);

enum class BlackbodyScale { MaxChannel = 0, UnitLuminance = 1, RelativeLuminance = 2 };

// The linear sRGB colour of a temperature, negative channels set to 0, then scaled:
// MaxChannel by 1 / max channel, UnitLuminance by 1 / its luminance, RelativeLuminance by
// 1 / reference_luminance (the luminance Y of the reference temperature, > 0; unused otherwise).
void blackbody_rgb(double temperature, BlackbodyScale scale, double reference_luminance, double rgb[3]);

// texel_count >= 2 RGB texels (3 floats each), texel i at
// min_temperature + (max_temperature - min_temperature) i / (texel_count - 1).
void blackbody_table(BlackbodyScale scale, uint32_t texel_count, double min_temperature, double max_temperature,
                     double reference_luminance, float* rgb);

}  // namespace opal::particles::optics
