// Dispersion: wavelengths, a glass's index at a wavelength, and the RGB a wavelength carries.
//
// A spectral photon (FRAME_SPECTRAL: the scene has dispersive glass) carries one wavelength in
// [SPECTRUM_MIN_NM, SPECTRUM_MAX_NM] and the RGB power of its light times
// spectral_rgb_weight(wavelength): the CIE 1931 colour of that wavelength in linear sRGB, its
// negative parts clipped, each channel scaled so that its mean over the range is 1. Wavelengths
// drawn uniformly over the range then sum to the light's own colour: white light stays white,
// and the total power does not depend on the dispersion. A camera path that meets dispersive
// glass takes one wavelength from there on, weighted the same way.
#ifndef CAUSTICS_SHARED_SPECTRUM_H
#define CAUSTICS_SHARED_SPECTRUM_H

#include "types.h"

CAUSTICS_BEGIN

CONST float SPECTRUM_MIN_NM = 380.0f;
CONST float SPECTRUM_MAX_NM = 780.0f;
CONST float FRAUNHOFER_F_NM = 486.13f;  // hydrogen F line (blue)
CONST float FRAUNHOFER_D_NM = 587.56f;  // helium d line (yellow): where Material::ior applies
CONST float FRAUNHOFER_C_NM = 656.27f;  // hydrogen C line (red)

// The wavelength at u in [0, 1) of the range.
INLINE float spectrum_wavelength(float u) {
  return SPECTRUM_MIN_NM + (SPECTRUM_MAX_NM - SPECTRUM_MIN_NM) * u;
}

// A glass's index at `nm` (Material::dispersion, a Cauchy series in 1/lambda^2 about the d
// line, lambda in micrometres): ior + B (1/l^2 - 1/ld^2) + C (1/l^4 - 1/ld^4) + D (1/l^6 - 1/ld^6).
// nm = 0 (an RGB ray or photon) gives ior.
INLINE float dispersive_ior(Material m, float nm) {
  if (nm <= 0.0f) return m.ior;
  float x = 1.0f / (nm * nm * 1e-6f);                    // 1/lambda^2, lambda in um
  float xd = 1.0f / (FRAUNHOFER_D_NM * FRAUNHOFER_D_NM * 1e-6f);
  return m.ior + m.dispersion.x * (x - xd) + m.dispersion.y * (x * x - xd * xd) +
         m.dispersion.z * (x * x * x - xd * xd * xd);
}

// The index the surface refracts by: the inside's (at `nm`) over the outer medium's
// (Material::outside_ior; 0 reads as air, 1).
INLINE float relative_ior(Material m, float nm) {
  return dispersive_ior(m, nm) / (m.outside_ior > 0.0f ? m.outside_ior : 1.0f);
}

INLINE bool is_dispersive(Material m) {
  return m.type == MATERIAL_GLASS &&
         (m.dispersion.x != 0.0f || m.dispersion.y != 0.0f || m.dispersion.z != 0.0f);
}

// One lobe of Wyman, Sloan and Shirley's fit of the CIE 1931 2-degree matching functions
// ("Simple Analytic Approximations to the CIE XYZ Color Matching Functions", JCGT 2013).
INLINE float cie_lobe(float nm, float mu, float sigma_below, float sigma_above) {
  float t = (nm - mu) / (nm < mu ? sigma_below : sigma_above);
  return exp(-0.5f * t * t);
}

INLINE vec3 cie_xyz(float nm) {
  float x = 1.056f * cie_lobe(nm, 599.8f, 37.9f, 31.0f) + 0.362f * cie_lobe(nm, 442.0f, 16.0f, 26.7f) -
            0.065f * cie_lobe(nm, 501.1f, 20.4f, 26.2f);
  float y = 0.821f * cie_lobe(nm, 568.8f, 46.9f, 40.5f) + 0.286f * cie_lobe(nm, 530.9f, 16.3f, 31.1f);
  float z = 1.217f * cie_lobe(nm, 437.0f, 11.8f, 36.0f) + 0.681f * cie_lobe(nm, 459.0f, 26.0f, 13.8f);
  return vec3(x, y, z);
}

// CIE XYZ to linear sRGB (IEC 61966-2-1, D65), negative parts clipped.
INLINE vec3 xyz_to_linear_srgb_clipped(vec3 c) {
  vec3 rgb = vec3(3.2404542f * c.x - 1.5371385f * c.y - 0.4985314f * c.z,
                  -0.9692660f * c.x + 1.8760108f * c.y + 0.0415560f * c.z,
                  0.0556434f * c.x - 0.2040259f * c.y + 1.0572252f * c.z);
  return max(rgb, vec3(0.0f));
}

// 1 / the mean of xyz_to_linear_srgb_clipped(cie_xyz(nm)) over [380, 780] nm, per channel
// (tests/optics_test.cpp integrates it again and checks these).
CONST float SPECTRAL_NORM_R = 2.27044f;
CONST float SPECTRAL_NORM_G = 3.46664f;
CONST float SPECTRAL_NORM_B = 3.65903f;

// The RGB weight of a wavelength: its colour, scaled so that uniform wavelengths average to
// (1, 1, 1).
INLINE vec3 spectral_rgb_weight(float nm) {
  return xyz_to_linear_srgb_clipped(cie_xyz(nm)) *
         vec3(SPECTRAL_NORM_R, SPECTRAL_NORM_G, SPECTRAL_NORM_B);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_SPECTRUM_H
