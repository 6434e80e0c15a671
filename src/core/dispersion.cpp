#include "core/dispersion.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "shared/spectrum.h"

// The fit is done in double on purpose, from the shared code's float constants.
#pragma GCC diagnostic ignored "-Wdouble-promotion"

namespace caustics {

double DispersionLaw::index(double nm) const {
  const double l2 = (nm * 1e-3) * (nm * 1e-3);  // um^2
  switch (form) {
    case Form::cauchy: {
      double n = 0.0, power = 1.0;
      for (double c : cauchy) {
        n += c / power;
        power *= l2;
      }
      return n;
    }
    case Form::abbe: {
      // Cauchy's two terms through n_d with the dispersion n_F - n_C = (n_d - 1) / V_d.
      const double f = 1e-6 * FRAUNHOFER_F_NM * FRAUNHOFER_F_NM;
      const double c = 1e-6 * FRAUNHOFER_C_NM * FRAUNHOFER_C_NM;
      const double d = 1e-6 * FRAUNHOFER_D_NM * FRAUNHOFER_D_NM;
      const double b = (nd - 1.0) / abbe / (1.0 / f - 1.0 / c);
      return nd + b * (1.0 / l2 - 1.0 / d);
    }
    case Form::sellmeier: {
      double n2 = 1.0;
      for (auto [b, c] : sellmeier) n2 += b * l2 / (l2 - c);
      return std::sqrt(std::max(n2, 0.0));
    }
  }
  return 1.0;
}

std::optional<DispersionLaw> dispersion_preset(const std::string& name) {
  DispersionLaw law;
  law.form = DispersionLaw::Form::sellmeier;
  if (name == "BK7") {
    law.sellmeier = {{1.03961212, 0.00600069867}, {0.231792344, 0.0200179144},
                     {1.01046945, 103.560653}};
  } else if (name == "fused-silica") {
    law.sellmeier = {{0.6961663, 0.0684043 * 0.0684043}, {0.4079426, 0.1162414 * 0.1162414},
                     {0.8974794, 9.896161 * 9.896161}};
  } else if (name == "flint") {
    law.sellmeier = {{1.34533359, 0.00997743871}, {0.209073176, 0.0470450767},
                     {0.937357162, 111.886764}};
  } else if (name == "diamond") {
    law.sellmeier = {{0.3306, 0.1750 * 0.1750}, {4.3356, 0.1060 * 0.1060}};
  } else if (name == "water") {
    law.sellmeier = {{5.684027565e-1, 5.101829712e-3}, {1.726177391e-1, 1.821153936e-2},
                     {2.086189578e-2, 2.620722293e-2}, {1.130748688e-1, 1.069792721e1}};
  } else {
    return std::nullopt;
  }
  return law;
}

std::string dispersion_preset_names() { return "BK7, fused-silica, flint, diamond, water"; }

FittedDispersion fit_dispersion(const DispersionLaw& law) {
  const double xd = 1.0 / (1e-6 * FRAUNHOFER_D_NM * FRAUNHOFER_D_NM);
  FittedDispersion fit;
  const double nd = law.index(FRAUNHOFER_D_NM);
  fit.ior = float(nd);
  // Least squares of n(l) - n_d over (x - xd, x^2 - xd^2, x^3 - xd^3), x = 1/l^2, on 201
  // wavelengths: the normal equations, 3 x 3, by Gaussian elimination.
  constexpr int kSamples = 201;
  std::array<std::array<double, 4>, 3> a{};
  auto basis = [&](double nm) {
    const double x = 1.0 / (1e-6 * nm * nm);
    return std::array<double, 3>{x - xd, x * x - xd * xd, x * x * x - xd * xd * xd};
  };
  for (int i = 0; i < kSamples; ++i) {
    const double nm = SPECTRUM_MIN_NM + (SPECTRUM_MAX_NM - SPECTRUM_MIN_NM) * i / (kSamples - 1);
    const std::array<double, 3> b = basis(nm);
    const double y = law.index(nm) - nd;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) a[r][c] += b[r] * b[c];
      a[r][3] += b[r] * y;
    }
  }
  for (int p = 0; p < 3; ++p) {
    for (int r = p + 1; r < 3; ++r) {
      const double f = a[r][p] / a[p][p];
      for (int c = p; c < 4; ++c) a[r][c] -= f * a[p][c];
    }
  }
  double coef[3];
  for (int r = 2; r >= 0; --r) {
    double v = a[r][3];
    for (int c = r + 1; c < 3; ++c) v -= a[r][c] * coef[c];
    coef[r] = v / a[r][r];
  }
  fit.dispersion = vec3(float(coef[0]), float(coef[1]), float(coef[2]));
  for (int i = 0; i < kSamples; ++i) {
    const double nm = SPECTRUM_MIN_NM + (SPECTRUM_MAX_NM - SPECTRUM_MIN_NM) * i / (kSamples - 1);
    const std::array<double, 3> b = basis(nm);
    const double series = nd + coef[0] * b[0] + coef[1] * b[1] + coef[2] * b[2];
    fit.max_error = std::max(fit.max_error, std::abs(series - law.index(nm)));
  }
  return fit;
}

}  // namespace caustics
