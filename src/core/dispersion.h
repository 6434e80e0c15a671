// Dispersive glass as scene files give it, turned into the shared code's form
// (Material::ior at the d line, Material::dispersion: a Cauchy series about it; see
// shared/spectrum.h). Four ways to say it, and named glasses with their published coefficients
// (docs/scene-format.md cites them).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "shared/prelude.h"

namespace caustics {

// A glass's index against wavelength, in one of the forms optical catalogues use.
struct DispersionLaw {
  enum class Form { cauchy, abbe, sellmeier } form = Form::cauchy;
  std::vector<double> cauchy;                        // A, B[, C]: n = A + B/l^2 + C/l^4 (l in um)
  double nd = 1.5, abbe = 0.0;                       // n_d and V_d = (n_d - 1) / (n_F - n_C)
  std::vector<std::pair<double, double>> sellmeier;  // (B_i, C_i): n^2 = 1 + sum B l^2/(l^2 - C)
  // The index at `nm` by the law itself (the reference the fitted series is checked against).
  double index(double nm) const;
};

// The named glasses: "BK7" (Schott N-BK7), "fused-silica" (Malitson 1965), "flint" (Schott F2),
// "diamond", "water" (Daimon and Masumura 2007, 20 C). Empty for an unknown name.
std::optional<DispersionLaw> dispersion_preset(const std::string& name);
std::string dispersion_preset_names();  // "BK7, fused-silica, flint, diamond, water"

// Material::ior and Material::dispersion for `law`: the index at the d line, and the Cauchy
// coefficients (B, C, D) about it that fit the law over 380-780 nm by least squares (exact for
// the Cauchy and Abbe forms). The worst deviation from the law over the range goes to
// `max_error` where given.
struct FittedDispersion {
  float ior = 1.0f;
  vec3 dispersion{0.0f};
  double max_error = 0.0;
};
FittedDispersion fit_dispersion(const DispersionLaw& law);

}  // namespace caustics
