// Deterministic hashing and sampling, identical on CPU and GPU (32-bit unsigned wrap-around).
#ifndef CAUSTICS_SHARED_SAMPLING_H
#define CAUSTICS_SHARED_SAMPLING_H

#include "hash.h"
#include "optics.h"

CAUSTICS_BEGIN

// Uniform float in [0, 1) from the top 24 bits.
INLINE float u01(uint h) { return float(h >> 8u) * (1.0f / 16777216.0f); }

// Orthonormal basis around unit n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
INLINE void orthonormal_basis(vec3 n, OUT(vec3) t, OUT(vec3) b) {
  float s = n.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}

// Cosine-weighted direction about unit n for (u1, u2) in [0,1)^2.
INLINE vec3 cosine_direction(vec3 n, float u1, float u2) {
  float r = sqrt(u1);
  float phi = 2.0f * PI * u2;
  vec3 t;
  vec3 b;
  orthonormal_basis(n, t, b);
  return normalize(r * cos(phi) * t + r * sin(phi) * b + sqrt(max(0.0f, 1.0f - u1)) * n);
}

// Uniform direction on the sphere for (u1, u2) in [0,1)^2 (equal-area map, so a regular grid
// of (u1, u2) gives photons of equal solid angle).
INLINE vec3 sphere_direction(float u1, float u2) {
  float z = 1.0f - 2.0f * u1;
  float r = sqrt(max(0.0f, 1.0f - z * z));
  float phi = 2.0f * PI * u2;
  return vec3(r * cos(phi), r * sin(phi), z);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_SAMPLING_H
