// Specular optics: reflection, Snell refraction with total internal reflection, the exact
// unpolarised Fresnel reflectance of a dielectric, and Beer-Lambert absorption.
#ifndef CAUSTICS_SHARED_OPTICS_H
#define CAUSTICS_SHARED_OPTICS_H

#include "prelude.h"

CAUSTICS_BEGIN

CONST float PI = 3.14159265358979f;

// Mirror direction of unit `d` about unit normal `n` (either orientation of n).
INLINE vec3 reflect_dir(vec3 d, vec3 n) { return d - 2.0f * dot(d, n) * n; }

// Refracted direction by Snell's law. `n` is the unit normal on the side the ray comes from
// (dot(d, n) < 0); eta = n_incident / n_transmitted. Returns false on total internal reflection.
INLINE bool refract_dir(vec3 d, vec3 n, float eta, OUT(vec3) refracted) {
  float cos_i = -dot(d, n);
  float sin2_t = eta * eta * max(0.0f, 1.0f - cos_i * cos_i);
  if (sin2_t >= 1.0f) {
    refracted = vec3(0.0f);
    return false;
  }
  float cos_t = sqrt(1.0f - sin2_t);
  refracted = normalize(eta * d + (eta * cos_i - cos_t) * n);
  return true;
}

// Fresnel reflectance of unpolarised light at a smooth dielectric boundary, for the cosine of
// the angle of incidence (>= 0) and eta = n_incident / n_transmitted. 1 under total internal
// reflection.
INLINE float fresnel_dielectric(float cos_i, float eta) {
  cos_i = clamp(cos_i, 0.0f, 1.0f);
  float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
  if (sin2_t >= 1.0f) return 1.0f;
  float cos_t = sqrt(1.0f - sin2_t);
  float rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  float rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (rs * rs + rp * rp);
}

// The two sides of a glass surface as a ray meets it. `outward` is the shape's outward
// (geometric) normal, `shading` its shading normal on the same side (a smooth mesh's
// interpolated normal; `outward` itself elsewhere), `ior` the index of the inside relative to
// the outside.
struct Interface {
  vec3 normal;    // unit normal facing the incoming ray, that reflection and refraction use
  float eta;      // n_incident / n_transmitted
  float cos_i;    // cosine of the angle of incidence
  bool entering;  // the ray goes from outside into the glass
};

// The shading normal where it faces the ray and reflects it back to the ray's side of the
// surface, else the geometric normal (a shading normal can tilt past the ray at grazing
// angles, and a reflection through the surface would leak into the object).
INLINE vec3 facing_shading_normal(vec3 dir, vec3 geometric_facing, vec3 shading_facing) {
  float c = dot(dir, shading_facing);
  bool usable = c < 0.0f && dot(dir - 2.0f * c * shading_facing, geometric_facing) > 0.0f;
  return usable ? shading_facing : geometric_facing;
}

INLINE Interface glass_interface(vec3 dir, vec3 outward, vec3 shading, float ior) {
  float c = dot(dir, outward);
  bool entering = c <= 0.0f;
  vec3 geometric = entering ? outward : -outward;
  vec3 n = facing_shading_normal(dir, geometric, entering ? shading : -shading);
  Interface s = {n, entering ? 1.0f / ior : ior, -dot(dir, n), entering};
  return s;
}

// Mirror reflection about the shading normal (where usable, as above).
INLINE vec3 mirror_dir(vec3 dir, vec3 outward, vec3 shading) {
  bool front = dot(dir, outward) <= 0.0f;
  return reflect_dir(dir, facing_shading_normal(dir, front ? outward : -outward,
                                                front ? shading : -shading));
}

// Fraction of power left after travelling `dist` through a medium of absorption `sigma`.
INLINE vec3 beer_lambert(vec3 sigma, float dist) { return exp(-sigma * dist); }

CAUSTICS_END

#endif  // CAUSTICS_SHARED_OPTICS_H
