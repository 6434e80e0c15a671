// The gather kernels of formulas (1) and (2), normalised so that each integrates to one over
// its disc of radius eps: the caustic irradiance at p is then sum_i power_i * K(|p - p_i|),
// whatever the photon count or eps.
//   linear:     K(r) = 3 / (pi eps^2) * (1 - r/eps)              (integral of 1 - t: pi eps^2 / 3)
//   smoothstep: K(r) = 10 / (3 pi eps^2) * (1 - smoothstep(0, eps, r))   (integral: 0.3 pi eps^2)
#ifndef CAUSTICS_SHARED_KERNELS_H
#define CAUSTICS_SHARED_KERNELS_H

#include "optics.h"
#include "types.h"

CAUSTICS_BEGIN

// Unnormalised profile, 1 at r = 0 and 0 from r = eps on.
INLINE float kernel_profile(uint kernel, float r, float eps) {
  if (r >= eps) return 0.0f;
  if (kernel == KERNEL_SMOOTHSTEP) return 1.0f - smoothstep(0.0f, eps, r);
  return 1.0f - r / eps;
}

// 1 / (integral of the profile over the disc).
INLINE float kernel_normalization(uint kernel, float eps) {
  float area = PI * eps * eps;
  if (kernel == KERNEL_SMOOTHSTEP) return 10.0f / (3.0f * area);
  return 3.0f / area;
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_KERNELS_H
