// Display encoding, shared by the PNG writer (core/image.cpp) and the viewer's tone-map pass
// (gl/shaders/tonemap.comp), so that the window shows what a screenshot saves.
#ifndef CAUSTICS_SHARED_COLOR_H
#define CAUSTICS_SHARED_COLOR_H

#include "prelude.h"

CAUSTICS_BEGIN

// Linear radiance times `exposure`, clamped to [0, 1], through the sRGB transfer curve
// (IEC 61966-2-1). NaN and negative values give 0.
INLINE float srgb_encode(float linear, float exposure) {
  float v = linear * exposure;
  if (!(v > 0.0f)) return 0.0f;
  if (v >= 1.0f) return 1.0f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * pow(v, 1.0f / 2.4f) - 0.055f;
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_COLOR_H
