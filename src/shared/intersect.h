// Ray intersection of every shape type, and of the whole scene.
//
// Metaballs are intersected exactly, without marching: along a ray each blob's kernel
// w (1 - r^2/R^2)^3 is a degree-6 polynomial in t inside the blob's support interval, so between
// consecutive interval ends (where the set of contributing blobs changes) the field minus the
// threshold is ONE polynomial. Its Bernstein coefficients over the segment bound it (convex-hull
// property): all of one sign means no root; exactly one sign change means exactly one root,
// which a safeguarded Newton iteration then polishes. Otherwise the segment is halved, left half
// first, so the first root is always the one found. Thin necks and grazing hits are caught
// because the test is a bound, not a sample.
#ifndef CAUSTICS_SHARED_INTERSECT_H
#define CAUSTICS_SHARED_INTERSECT_H

#include "types.h"

#if defined(CAUSTICS_CPP) && defined(__SSE2__)
#include <xmmintrin.h>  // load_four_blobs and its callers
#endif

CAUSTICS_BEGIN

CONST float T_INFINITY = 1e30f;

INLINE Ray make_ray(vec3 origin, vec3 dir, float tmin, float tmax) {
  Ray r = {origin, tmin, dir, tmax};
  return r;
}

// ---- Precision at any scale ------------------------------------------------------------------------
//
// A float position carries an error proportional to its magnitude, and a hit point computed as
// origin + t dir carries one proportional to |origin| + t: from a light 10^4 units away that is
// 1e-3, far more than any fixed offset off a surface. So, after Wächter and Binder ("A Fast and
// Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, 2019) and pbrt-v4:
//   1. each shape's hit point is projected back onto its surface (project_onto_surface below),
//      so that its error is that of the surface's own coordinates, not of the ray's length;
//   2. a secondary ray starts at that point moved off the surface by a fixed number of float
//      steps (ulps) along the normal: an offset that grows with the coordinates, and so with
//      the scene, instead of one constant in scene units. Near zero, where ulps vanish, the
//      offset is a fixed fraction of the scene's size (FrameParams.scene_scale) instead: the
//      paper's 10-unit room gets Wächter and Binder's constants, 1/32 and 1/65536.
CONST float OFFSET_ORIGIN = 1.0f / 320.0f;       // times the scale: below this |coordinate| ...
CONST float OFFSET_FLOAT_SCALE = 1.0f / 655360.0f;  // ... the offset is this times the scale
CONST float OFFSET_INT_SCALE = 256.0f;             // ulps moved per unit of normal component

INLINE float offset_coordinate(float p, float n, float scale) {
  // Steps of the magnitude bits towards sign(n): up for a positive p, down for a negative one
  // (unsigned arithmetic: a signed int would overflow for -0 and the smallest negatives, which
  // take the other branch but are computed all the same).
  int ulps = int(OFFSET_INT_SCALE * n);
  float stepped = uintBitsToFloat(floatBitsToUint(p) + uint(p < 0.0f ? -ulps : ulps));
  return abs(p) < OFFSET_ORIGIN * scale ? p + OFFSET_FLOAT_SCALE * scale * n : stepped;
}

// Point p on a surface, moved off it to the side of unit vector n, in a scene of size `scale`.
INLINE vec3 offset_point(vec3 p, vec3 n, float scale) {
  return vec3(offset_coordinate(p.x, n.x, scale), offset_coordinate(p.y, n.y, scale),
              offset_coordinate(p.z, n.z, scale));
}

// A ray leaving surface point p in direction d, lifted off the surface along normal n to the
// side d goes to, so that it does not hit the surface it starts on.
INLINE Ray spawn_ray(vec3 p, vec3 n, vec3 d, float scale) {
  return make_ray(offset_point(p, dot(d, n) >= 0.0f ? n : -n, scale), d, 0.0f, T_INFINITY);
}

// A shadow ray from surface point p (normal n) to the point `target`, stopping short of it by
// a relative margin.
INLINE Ray shadow_ray(vec3 p, vec3 n, vec3 target, float scale) {
  vec3 origin = offset_point(p, dot(target - p, n) >= 0.0f ? n : -n, scale);
  vec3 to = target - origin;
  float dist = length(to);
  return make_ray(origin, to / dist, 0.0f, dist * (1.0f - 1e-5f));
}

// ---- Analytic shapes -----------------------------------------------------------------------------

INLINE bool intersect_plane(vec4 plane, Ray ray, OUT(float) t, OUT(vec3) normal) {
  vec3 n = vec3(plane);
  float denom = dot(n, ray.dir);
  t = 0.0f;
  normal = n;
  if (abs(denom) < 1e-12f) return false;
  t = (plane.w - dot(n, ray.origin)) / denom;
  return t > ray.tmin && t < ray.tmax;
}

// Slab test; the interval [t_near, t_far] where the ray is inside the box.
INLINE bool box_interval(vec3 lo, vec3 hi, Ray ray, OUT(float) t_near, OUT(float) t_far) {
  vec3 inv = vec3(1.0f) / ray.dir;
  vec3 a = (lo - ray.origin) * inv;
  vec3 b = (hi - ray.origin) * inv;
  vec3 near3 = min(a, b);
  vec3 far3 = max(a, b);
  t_near = max(max(near3.x, near3.y), near3.z);
  t_far = min(min(far3.x, far3.y), far3.z);
  return t_near <= t_far && t_far > ray.tmin && t_near < ray.tmax;
}

// The face of the box that point p lies on, as its outward normal: the axis of largest relative
// offset from the centre.
INLINE vec3 box_face_normal(vec3 lo, vec3 hi, vec3 p) {
  vec3 c = 0.5f * (lo + hi);
  vec3 h = max(0.5f * (hi - lo), vec3(1e-30f));
  vec3 q = (p - c) / h;
  vec3 aq = abs(q);
  if (aq.x >= aq.y && aq.x >= aq.z) return vec3(sign(q.x), 0.0f, 0.0f);
  if (aq.y >= aq.z) return vec3(0.0f, sign(q.y), 0.0f);
  return vec3(0.0f, 0.0f, sign(q.z));
}

// Box seen from outside (its entry) or from inside (its exit: a room's walls).
INLINE bool intersect_box(vec3 lo, vec3 hi, Ray ray, OUT(float) t, OUT(vec3) normal) {
  float t_near;
  float t_far;
  normal = vec3(0.0f);
  t = 0.0f;
  if (!box_interval(lo, hi, ray, t_near, t_far)) return false;
  t = t_near > ray.tmin ? t_near : t_far;
  if (t >= ray.tmax) return false;
  normal = box_face_normal(lo, hi, ray.origin + t * ray.dir);
  return true;
}

// Face i (0..4) of a prism as a plane dot(n, x) = d with n pointing out: the base, the two
// slanted sides that meet at the apex, the two end caps.
INLINE vec4 prism_face(vec4 p0, vec4 p1, uint i) {
  vec3 c = vec3(p0);
  float w = p1.x;
  float h = p1.y;
  if (i == 0u) return vec4(0.0f, -1.0f, 0.0f, -c.y);
  if (i == 1u || i == 2u) {
    float s = i == 1u ? -1.0f : 1.0f;
    vec3 n = normalize(vec3(s * h, w, 0.0f));
    return vec4(n, dot(n, c + vec3(s * w, 0.0f, 0.0f)));
  }
  float s = i == 3u ? -1.0f : 1.0f;
  return vec4(0.0f, 0.0f, s, s * c.z + p0.w);
}

// A convex solid's entry and exit along the ray, its faces' half-spaces clipped one by one
// (Haines, "Fast Ray-Convex Polyhedron Intersection", Graphics Gems II, 1991): the entry where
// the ray starts outside, else the exit; the hit face's outward normal.
INLINE bool intersect_prism(vec4 p0, vec4 p1, Ray ray, OUT(float) t, OUT(vec3) normal) {
  float t_in = -T_INFINITY;
  float t_out = T_INFINITY;
  vec3 n_in = vec3(0.0f);
  vec3 n_out = vec3(0.0f);
  t = 0.0f;
  normal = vec3(0.0f);
  for (uint i = 0u; i < 5u; ++i) {
    vec4 face = prism_face(p0, p1, i);
    vec3 n = vec3(face);
    float denom = dot(n, ray.dir);
    float dist = face.w - dot(n, ray.origin);  // > 0: the origin is inside this face's plane
    if (denom == 0.0f) {
      if (dist < 0.0f) return false;
      continue;
    }
    float ti = dist / denom;
    if (denom < 0.0f) {
      if (ti > t_in) {
        t_in = ti;
        n_in = n;
      }
    } else if (ti < t_out) {
      t_out = ti;
      n_out = n;
    }
    if (t_in > t_out) return false;
  }
  if (t_in > ray.tmin) {
    t = t_in;
    normal = n_in;
  } else {
    t = t_out;
    normal = n_out;
  }
  return t > ray.tmin && t < ray.tmax;
}

// The two roots t0 <= t1 of |origin + t dir - centre| = radius for a unit `dir`, or false.
// The discriminant is radius^2 - |f - (f.d) d|^2 (f = origin - centre): the squared distance
// of the line from the centre, whose error grows with the square of (f.d)'s rounding, where
// b^2 - c loses every digit once |f| is far larger than the radius (a light 10^3 units away;
// Haines et al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems,
// 2019). The roots b -+ sqrt(disc) then err by about the rounding of b itself, which the hit
// point's projection onto the surface takes away. (Their c / q form of the near root, which
// also keeps its relative precision near t = 0, costs a division per blob and segment in the
// metaball walk, for no change in the absolute error that matters here; docs/benchmarks.md.)
INLINE bool sphere_roots(vec3 centre, float radius, Ray ray, OUT(float) t0, OUT(float) t1) {
  vec3 f = ray.origin - centre;
  float b = -dot(f, ray.dir);
  vec3 l = f + b * ray.dir;
  float disc = radius * radius - dot(l, l);
  t0 = 0.0f;
  t1 = 0.0f;
  if (disc < 0.0f) return false;
  float s = sqrt(disc);
  t0 = b - s;
  t1 = b + s;
  return true;
}

INLINE bool intersect_sphere(vec4 sphere, Ray ray, OUT(float) t, OUT(vec3) normal) {
  vec3 c = vec3(sphere);
  float t0;
  float t1;
  t = 0.0f;
  normal = vec3(0.0f, 1.0f, 0.0f);
  if (!sphere_roots(c, sphere.w, ray, t0, t1)) return false;
  t = t0 > ray.tmin ? t0 : t1;
  if (t <= ray.tmin || t >= ray.tmax) return false;
  normal = normalize(ray.origin + t * ray.dir - c);
  return true;
}

// ---- Metaballs -------------------------------------------------------------------------------------

// A degree-6 polynomial, as power coefficients c[j] of s^j or as Bernstein coefficients.
struct Poly6 {
  float c[7];
};

INLINE float poly6_eval(Poly6 p, float s) {
  float v = p.c[6];
  for (int j = 5; j >= 0; --j) v = v * s + p.c[j];
  return v;
}

INLINE float poly6_derivative(Poly6 p, float s) {
  float v = 6.0f * p.c[6];
  for (int j = 5; j >= 1; --j) v = v * s + float(j) * p.c[j];
  return v;
}

// Power basis on [0,1] to Bernstein basis: b_k = sum_{j<=k} C(k,j) / C(6,j) a_j.
INLINE Poly6 poly6_to_bernstein(Poly6 a) {
  Poly6 b;
  for (int k = 0; k <= 6; ++k) {
    float sum = 0.0f;
    float c_kj = 1.0f;  // C(k, j)
    float c_6j = 1.0f;  // C(6, j)
    for (int j = 0; j <= k; ++j) {
      sum += c_kj / c_6j * a.c[j];
      c_kj = c_kj * float(k - j) / float(j + 1);
      c_6j = c_6j * float(6 - j) / float(j + 1);
    }
    b.c[k] = sum;
  }
  return b;
}

// Bernstein coefficients of the same polynomial restricted to [lo, hi] within [0, 1]
// (two de Casteljau splits: keep [0, hi], then its part from lo/hi on).
INLINE Poly6 bernstein_restrict(Poly6 b, float lo, float hi) {
  Poly6 left;
  Poly6 w = b;
  for (int k = 0; k <= 6; ++k) {
    left.c[k] = w.c[0];
    for (int i = 0; i < 6 - k; ++i) w.c[i] = mix(w.c[i], w.c[i + 1], hi);
  }
  float u = hi > 0.0f ? lo / hi : 0.0f;
  Poly6 right;
  w = left;
  for (int k = 0; k <= 6; ++k) {
    right.c[6 - k] = w.c[6 - k];
    for (int i = 0; i < 6 - k; ++i) w.c[i] = mix(w.c[i], w.c[i + 1], u);
  }
  return right;
}

INLINE int bernstein_sign_changes(Poly6 b) {
  int changes = 0;
  float last = b.c[0];
  for (int k = 1; k <= 6; ++k) {
    if (b.c[k] == 0.0f) continue;
    if (last != 0.0f && (b.c[k] > 0.0f) != (last > 0.0f)) changes++;
    last = b.c[k];
  }
  return changes;
}

CONST float POLISH_TOLERANCE = 1e-7f;  // in s over [0, 1]: a couple of float ulps near 1

// The single root of `power` in [lo, hi], where it changes sign: Newton steps kept inside a
// shrinking bracket, bisection when a step leaves it; done when the bracket or a Newton step
// is below POLISH_TOLERANCE. (Newton closes in on a root from one side, so the bracket alone
// seldom shrinks that far: each polish then took all 40 iterations.)
INLINE float poly6_polish_root(Poly6 power, float lo, float hi, float start) {
  float f_lo = poly6_eval(power, lo);
#ifdef METABALL_PLAIN_WALK
  float s = 0.5f * (lo + hi);
#else
  float s = start > lo && start < hi ? start : 0.5f * (lo + hi);
#endif
  for (int it = 0; it < 40; ++it) {
    PASS4_COUNT(polish_steps, 1u);
    float f = poly6_eval(power, s);
    if (f == 0.0f) return s;
    if ((f > 0.0f) == (f_lo > 0.0f)) {
      lo = s;
      f_lo = f;
    } else {
      hi = s;
    }
    if (hi - lo < POLISH_TOLERANCE) break;
    float df = poly6_derivative(power, s);
    float next = df != 0.0f ? s - f / df : 0.5f * (lo + hi);
    if (!(next > lo && next < hi)) {
      next = 0.5f * (lo + hi);
    } else if (abs(next - s) < POLISH_TOLERANCE) {
      return next;
    }
    s = next;
  }
  return 0.5f * (lo + hi);
}

CONST uint BERNSTEIN_MAX_LEVEL = 20u;  // halvings of a segment: 2^-20 ~ 1e-6 of its length

// First root in [0, 1] of the polynomial with power coefficients `power`, or -1.
// Depth-first over the dyadic intervals [i, i + 1] / 2^level, left half first, with no stack:
// the next interval after one without a root is found by climbing while it is a right half,
// then stepping to the right sibling. (An explicit stack would live in a GPU thread's local
// memory; two integers live in registers.)
INLINE float poly6_first_root(Poly6 power, bool any_root) {
  Poly6 bern = poly6_to_bernstein(power);
  uint level = 0u;
  uint index = 0u;
  for (uint step = 0u; step < 4096u; ++step) {
    PASS4_COUNT(bernstein_steps, 1u);
    float width = 1.0f / float(1u << level);
    float lo = float(index) * width;
    float hi = lo + width;
    // Not `level == 0u ? bern : ...`: GCC made that select a copy through the stack whose
    // 16-byte load spans the scalar stores of `bern`, a store-forwarding stall in every
    // segment's first step (most segments' only one): the CPU's frame 2-3% slower.
    Poly6 b = bern;
    if (level != 0u) b = bernstein_restrict(bern, lo, hi);
    float bmin = b.c[0];
    float bmax = b.c[0];
    for (int k = 1; k <= 6; ++k) {
      bmin = min(bmin, b.c[k]);
      bmax = max(bmax, b.c[k]);
    }
    if (bmin > 0.0f || bmax < 0.0f) {
      // No root here: on to the next interval in depth-first order.
      while ((index & 1u) == 1u) {
        index >>= 1u;
        level -= 1u;
      }
      if (level == 0u) return -1.0f;
      index += 1u;
      continue;
    }
    if (b.c[0] == 0.0f) return lo;
    bool ends_differ = (b.c[0] > 0.0f) != (b.c[6] > 0.0f) && b.c[6] != 0.0f;
    // A root lies between ends of opposite signs: where any root will do (a shadow ray), the
    // interval's middle, without the polish.
    if (any_root && ends_differ) return 0.5f * (lo + hi);
#ifdef METABALL_PLAIN_WALK
    if (ends_differ && bernstein_sign_changes(b) == 1) return poly6_polish_root(power, lo, hi, lo);
    if (level == BERNSTEIN_MAX_LEVEL) {
      if (ends_differ) return poly6_polish_root(power, lo, hi, lo);
#else
    if (ends_differ && (level == BERNSTEIN_MAX_LEVEL || bernstein_sign_changes(b) == 1)) {
      // The polish starts where the chord between the ends crosses zero (false position).
      return poly6_polish_root(power, lo, hi, lo + (hi - lo) * (b.c[0] / (b.c[0] - b.c[6])));
    }
    if (level == BERNSTEIN_MAX_LEVEL) {
#endif
      if (b.c[6] == 0.0f) return hi;
      return 0.5f * (lo + hi);  // tangent contact: the interval has shrunk to the touching point
    }
    level += 1u;  // the left half first
    index *= 2u;
  }
  return -1.0f;
}

// Support interval [t0, t1] of one blob along the ray (unclipped), with sphere_roots'
// discriminant, which a far origin does not spoil. (Moving the walk's origin to the shape's box
// once per ray, and b^2 - c after it, slowed the GPU's pass 4 by a quarter: docs/benchmarks.md.
// The GPU keeps the walk as it is.)
INLINE bool blob_interval(Blob blob, Ray ray, OUT(float) t0, OUT(float) t1) {
  return sphere_roots(blob.center, blob.radius, ray, t0, t1) && t0 < t1;
}

#if defined(CAUSTICS_CPP) && defined(__SSE2__)
// The CPU's SSE loops over a shape's blobs: blobs g .. g + 3 (those past the last repeat it), as
// columns: c = centre x, y, z and radius; w = weight, 1 / radius^2, iso_radius and pad.
INLINE_ALWAYS void load_four_blobs(SCENE_IN Shape shape, uint g, __m128* c, __m128* w) {
  for (uint k = 0u; k < 4u; ++k) {
    const float* blob = &BLOB(shape.first + min(g + k, shape.count - 1u)).center.x;
    c[k] = _mm_loadu_ps(blob);
    w[k] = _mm_loadu_ps(blob + 4);
  }
  _MM_TRANSPOSE4_PS(c[0], c[1], c[2], c[3]);
  _MM_TRANSPOSE4_PS(w[0], w[1], w[2], w[3]);
}
#endif

// Field value sum_i w_i (1 - r_i^2 / R_i^2)^3 of a metaball shape at p, and its gradient.
INLINE float metaball_field(SCENE_IN Shape shape, vec3 p, OUT(vec3) gradient) {
  float f = 0.0f;
  gradient = vec3(0.0f);
#if defined(CAUSTICS_CPP) && defined(__SSE2__)
  // The CPU: four blobs' terms at a time, added lane by lane in blob order (the same floats).
  const __m128 px = _mm_set1_ps(p.x), py = _mm_set1_ps(p.y), pz = _mm_set1_ps(p.z);
  const __m128 one = _mm_set1_ps(1.0f), three = _mm_set1_ps(3.0f), minus2 = _mm_set1_ps(-2.0f);
  for (uint g = 0u; g < shape.count; g += 4u) {
    __m128 c[4];
    __m128 w[4];
    load_four_blobs(SCENE shape, g, c, w);
    const __m128 dx = _mm_sub_ps(px, c[0]), dy = _mm_sub_ps(py, c[1]), dz = _mm_sub_ps(pz, c[2]);
    const __m128 dd =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    const __m128 q = _mm_sub_ps(one, _mm_mul_ps(dd, w[1]));
    const __m128 wq = _mm_mul_ps(w[0], q);
    alignas(16) float qs[4], fs[4], gs[4], xs[4], ys[4], zs[4];
    _mm_store_ps(qs, q);
    _mm_store_ps(fs, _mm_mul_ps(_mm_mul_ps(wq, q), q));
    _mm_store_ps(gs, _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(_mm_mul_ps(w[0], three), q), q),
                                _mm_mul_ps(minus2, w[1])));
    _mm_store_ps(xs, dx);
    _mm_store_ps(ys, dy);
    _mm_store_ps(zs, dz);
    const uint lanes = min(4u, shape.count - g);
    for (uint k = 0u; k < lanes; ++k) {
      if (qs[k] <= 0.0f) continue;
      f += fs[k];
      gradient += gs[k] * vec3(xs[k], ys[k], zs[k]);
    }
  }
#else
  for (uint i = 0u; i < shape.count; ++i) {
    Blob blob = BLOB(shape.first + i);
    vec3 d = p - blob.center;
    float q = 1.0f - dot(d, d) * blob.inv_radius2;
    if (q <= 0.0f) continue;
    f += blob.weight * q * q * q;
    gradient += blob.weight * 3.0f * q * q * (-2.0f * blob.inv_radius2) * d;
  }
#endif
  return f;
}

#ifndef BLOB_INTERVALS_IN_ARRAYS  // see intersect_metaballs
#if defined(GLSL) || defined(__OPENCL_VERSION__)
#define BLOB_INTERVALS_IN_ARRAYS 0
#else
#define BLOB_INTERVALS_IN_ARRAYS 1
#endif
#endif
// The CPU's SSE form of the walk's first loop (blob_intervals_sse): with the arrays, and the
// non-plain walk's peak bound.
#if BLOB_INTERVALS_IN_ARRAYS && defined(__SSE2__) && !defined(METABALL_PLAIN_WALK)
#define BLOB_INTERVALS_SSE 1
#else
#define BLOB_INTERVALS_SSE 0
#endif

#if BLOB_INTERVALS_SSE
// The CPU's form of intersect_metaballs' first loop: each blob's support interval along the ray
// (blob_interval), whether it reaches into [t_cur, t_end) (the `live` bits) and its kernel's peak
// there, four blobs at a time in SSE registers, with the scalar loop's arithmetic in its order
// (so the same floats), the peaks summed lane by lane in blob order. The lanes past the shape's
// last blob repeat it and are masked off.
INLINE_ALWAYS void blob_intervals_sse(SCENE_IN Shape shape, Ray ray, float t_cur, float t_end,
                                      float* t0_out, float* t1_out, INOUT(uint) live,
                                      INOUT(float) peak) {
  const __m128 ox = _mm_set1_ps(ray.origin.x), oy = _mm_set1_ps(ray.origin.y),
               oz = _mm_set1_ps(ray.origin.z);
  const __m128 dx = _mm_set1_ps(ray.dir.x), dy = _mm_set1_ps(ray.dir.y),
               dz = _mm_set1_ps(ray.dir.z);
  const __m128 cur = _mm_set1_ps(t_cur), end = _mm_set1_ps(t_end);
  const __m128 zero = _mm_setzero_ps(), half = _mm_set1_ps(0.5f);
  for (uint g = 0u; g < shape.count; g += 4u) {
    __m128 c[4];
    __m128 w[4];
    load_four_blobs(SCENE shape, g, c, w);
    // sphere_roots: f = origin - centre, b = -f.d, l = f + b d, disc = radius^2 - l.l.
    const __m128 fx = _mm_sub_ps(ox, c[0]), fy = _mm_sub_ps(oy, c[1]), fz = _mm_sub_ps(oz, c[2]);
    const __m128 fd = _mm_add_ps(_mm_add_ps(_mm_mul_ps(fx, dx), _mm_mul_ps(fy, dy)),
                                 _mm_mul_ps(fz, dz));
    const __m128 b = _mm_xor_ps(fd, _mm_set1_ps(-0.0f));  // -fd, as the scalar negation
    const __m128 lx = _mm_add_ps(fx, _mm_mul_ps(b, dx)), ly = _mm_add_ps(fy, _mm_mul_ps(b, dy)),
                 lz = _mm_add_ps(fz, _mm_mul_ps(b, dz));
    const __m128 ll = _mm_add_ps(_mm_add_ps(_mm_mul_ps(lx, lx), _mm_mul_ps(ly, ly)),
                                 _mm_mul_ps(lz, lz));
    const __m128 disc = _mm_sub_ps(_mm_mul_ps(c[3], c[3]), ll);
    const __m128 root = _mm_sqrt_ps(_mm_max_ps(disc, zero));
    const __m128 t0 = _mm_sub_ps(b, root), t1 = _mm_add_ps(b, root);
    // Live: t0 < t1 (false where disc < 0, whose root was taken as 0), and not (t1 <= t_cur
    // or t0 >= t_end).
    const __m128 in = _mm_and_ps(_mm_cmplt_ps(t0, t1),
                                 _mm_and_ps(_mm_cmpgt_ps(t1, cur), _mm_cmplt_ps(t0, end)));
    // The peak from the interval alone (the non-plain walk's form).
    const __m128 middle = _mm_mul_ps(half, _mm_add_ps(t0, t1));
    const __m128 half_length = _mm_mul_ps(half, _mm_sub_ps(t1, t0));
    const __m128 clamped =
        _mm_min_ps(_mm_max_ps(middle, _mm_max_ps(t0, cur)), _mm_min_ps(t1, end));
    const __m128 offset = _mm_sub_ps(clamped, middle);
    const __m128 q = _mm_max_ps(
        _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(half_length, half_length), _mm_mul_ps(offset, offset)),
                   w[1]),
        zero);
    const __m128 kernel = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(w[0], q), q), q);
    alignas(16) float t0s[4], t1s[4], peaks[4];
    _mm_store_ps(t0s, t0);
    _mm_store_ps(t1s, t1);
    _mm_store_ps(peaks, kernel);
    const uint valid = shape.count - g >= 4u ? 15u : (1u << (shape.count - g)) - 1u;
    const uint lanes = uint(_mm_movemask_ps(in)) & valid;
    for (uint k = 0u; k < 4u; ++k) {
      if ((lanes & (1u << k)) == 0u) continue;
      t0_out[g + k] = t0s[k];
      t1_out[g + k] = t1s[k];
      peak += peaks[k];
    }
    live |= lanes << g;
  }
}
#endif

// METABALL_PLAIN_WALK (GL: pass 4's kernels, render.comp and render.frag) keeps the walk of
// a213d40 there: the root polish from the bracket's midpoint (not the false-position start, two
// call sites), the peak bound from each blob's closest approach, no single-blob segments solved
// as spheres. With any of the later changes NVIDIA's compile of the deferred ray-tree kernel
// made it 0.5 ms slower a frame (H100, 1M photons: pass 4 2.94 against 3.45 ms), while pass 1
// gained from them, as the CPU did (docs/benchmarks.md, "The voxel pass's regression found");
// the kernel of --gather none took 0.737 ms with it against 0.793 without (H100, "One traversal
// a ray tree"). Both walks find the same first root within the polish's tolerance; the GL
// tests hold either kernel's image to the CPU's.
//
// The first root t of the field along the ray. The hit's normal is left to
// project_onto_surface, which takes the gradient once, where the hit point is settled.
OUT_OF_LINE bool intersect_metaballs(SCENE_IN Shape shape, Ray ray, bool any_hit,
                                     OUT(float) t) {
  t = 0.0f;
  float box_near;
  float box_far;
  if (!box_interval(vec3(shape.p0), vec3(shape.p1), ray, box_near, box_far)) return false;
  float t_cur = max(ray.tmin, box_near);
  float t_end = min(ray.tmax, box_far);
  float threshold = shape.p0.w;
  PASS4_COUNT(metaball_tests, 1u);
  // `live` marks the blobs whose support interval along the ray reaches into [t_cur, t_end).
  // The walk below needs each live blob's interval at every segment. The CPU keeps them in
  // arrays, taken once per ray (a tenth of pass 1 saved, docs/benchmarks.md: a build with
  // -DBLOB_INTERVALS_IN_ARRAYS=0 compares); a GPU takes blob_interval again, the
  // same floats: there a dynamically indexed array lives in local memory, and these two made
  // pass 4 slower than the few flops they save (docs/benchmarks.md, "The GPU regression
  // found").
#if BLOB_INTERVALS_IN_ARRAYS
  float blob_t0[MAX_BLOBS_PER_SHAPE];
  float blob_t1[MAX_BLOBS_PER_SHAPE];
#endif
  // The field's bound along the ray: each blob's kernel at its peak, the point of its support
  // within [t_cur, t_end) nearest its centre. Their sum below the threshold: no root anywhere
  // (the weights are positive), and no segment to walk; a margin of 1e-3 of the threshold
  // keeps the rounding of far rays (a light 10^3 units away) from turning away a grazing hit.
  // In the paper's scene it turns away 44% of pass 4's rays that reach the metaballs' box
  // (`render --stats --work`: metaballs.culled of metaballs.tests). The same bound per segment
  // saved no time: the segments it skips are those whose Bernstein bound is settled at once
  // (docs/benchmarks.md, "The CPU frame").
  float ray_peak = 0.0f;
  uint live = 0u;
#if BLOB_INTERVALS_SSE
  blob_intervals_sse(SCENE shape, ray, t_cur, t_end, blob_t0, blob_t1, live, ray_peak);
#else
  for (uint i = 0u; i < shape.count; ++i) {
    float t0;
    float t1;
    Blob blob = BLOB(shape.first + i);
    if (!blob_interval(blob, ray, t0, t1)) continue;
    if (t1 <= t_cur || t0 >= t_end) continue;
#ifdef METABALL_PLAIN_WALK
    vec3 f = ray.origin - blob.center;
    vec3 m = f + clamp(-dot(f, ray.dir), max(t0, t_cur), min(t1, t_end)) * ray.dir;
    float q = max(1.0f - dot(m, m) * blob.inv_radius2, 0.0f);
#else
    // From the interval alone: the line's closest approach lies at its middle, and there
    // 1 - r^2 / R^2 = (half its length)^2 / R^2, less the square of the peak's offset from it.
    float middle = 0.5f * (t0 + t1);
    float half_length = 0.5f * (t1 - t0);
    float offset = clamp(middle, max(t0, t_cur), min(t1, t_end)) - middle;
    float q = max((half_length * half_length - offset * offset) * blob.inv_radius2, 0.0f);
#endif
    ray_peak += blob.weight * q * q * q;
#if BLOB_INTERVALS_IN_ARRAYS
    blob_t0[i] = t0;
    blob_t1[i] = t1;
#endif
    live |= 1u << i;
  }
#endif
  if (ray_peak < 0.999f * threshold) {
    PASS4_COUNT(metaball_culled, 1u);
    return false;
  }
  // Walk the segments between consecutive support-interval ends.
  for (uint segment = 0u; segment < 2u * MAX_BLOBS_PER_SHAPE + 1u && t_cur < t_end && live != 0u;
       ++segment) {
    float t_next = t_end;
    Poly6 field;  // in tau = t - t_cur: coefficients of tau^j
    for (int j = 0; j <= 6; ++j) field.c[j] = 0.0f;
    field.c[0] = -threshold;
    uint supports = 0u;  // blobs contributing here ("active" is reserved in GLSL)
    uint lone = 0u;      // one of them: the only one where supports == 1
    for (uint i = 0u; i < shape.count; ++i) {
      if ((live & (1u << i)) == 0u) continue;
      Blob blob = BLOB(shape.first + i);
#if BLOB_INTERVALS_IN_ARRAYS
      float t0 = blob_t0[i];
      float t1 = blob_t1[i];
#else
      float t0;
      float t1;
      blob_interval(blob, ray, t0, t1);  // true: the blob is live
#endif
      if (t0 > t_cur) {
        t_next = min(t_next, t0);
        continue;
      }
      if (t1 <= t_cur) {
        live &= ~(1u << i);  // behind the walk from here on
        continue;
      }
      t_next = min(t_next, t1);
      supports += 1u;
      lone = i;
      // q(t) = 1 - r(t)^2 / R^2 is the quadratic that vanishes at the support's ends t0 and t1,
      // with leading coefficient -1 / R^2: q(t) = (t1 - t)(t - t0) / R^2. In tau = t - t_cur,
      // q0 + q1 tau + q2 tau^2 with these q0 and q1, from the interval alone (no vector work).
      float q0 = (t1 - t_cur) * (t_cur - t0) * blob.inv_radius2;
      float q1 = ((t1 - t_cur) - (t_cur - t0)) * blob.inv_radius2;
      float q2 = -blob.inv_radius2;
      float w = blob.weight;
      field.c[0] += w * q0 * q0 * q0;
      field.c[1] += w * 3.0f * q0 * q0 * q1;
      field.c[2] += w * 3.0f * q0 * (q0 * q2 + q1 * q1);
      field.c[3] += w * q1 * (q1 * q1 + 6.0f * q0 * q2);
      field.c[4] += w * 3.0f * q2 * (q0 * q2 + q1 * q1);
      field.c[5] += w * 3.0f * q1 * q2 * q2;
      field.c[6] += w * q2 * q2 * q2;
    }
    PASS4_COUNT(metaball_segments, supports > 0u ? 1u : 0u);
#ifdef METABALL_PLAIN_WALK
    if (supports > 0u) {
#else
    if (supports == 1u) {
      PASS4_COUNT(sphere_segments, 1u);
      // One blob alone: the field reaches the threshold on its iso_radius sphere, whose first
      // root from t_cur on is the segment's. A quarter of pass 4's segments in the paper's scene
      // (`render --stats --work`: metaballs.sphere_segments), each of which would otherwise
      // make the polynomial's Bernstein form and search it. The field's sign at t_cur (the
      // polynomial's constant term) says which root comes first: the sphere's exit from inside,
      // else its entry, where rounding may put it a little before t_cur.
      Blob blob = BLOB(shape.first + lone);
      float r0;
      float r1;
      if (blob.iso_radius > 0.0f && sphere_roots(blob.center, blob.iso_radius, ray, r0, r1) &&
          r1 >= t_cur) {
        float root = field.c[0] > 0.0f ? r1 : max(r0, t_cur);
        if (root < t_next) {
          t = root;
          return t > ray.tmin && t < ray.tmax;
        }
      }
    } else if (supports > 1u) {
#endif
      // Rescale tau = s * L to s in [0, 1], where the Bernstein bound is taken.
      float len = t_next - t_cur;
      float scale = 1.0f;
      for (int j = 1; j <= 6; ++j) {
        scale *= len;
        field.c[j] *= scale;
      }
      float s = poly6_first_root(field, any_hit);
      if (s >= 0.0f) {
        t = t_cur + s * len;
        return t > ray.tmin && t < ray.tmax;
      }
    }
    t_cur = t_next;
  }
  return false;
}

// ---- The scene -------------------------------------------------------------------------------------

INLINE bool intersect_shape(SCENE_IN Shape shape, Ray ray, bool any_hit, OUT(float) t,
                            OUT(vec3) normal) {
  if (HAS_SHAPE_TYPE(SHAPE_PLANE) && shape.type == SHAPE_PLANE)
    return intersect_plane(shape.p0, ray, t, normal);
  if (HAS_SHAPE_TYPE(SHAPE_BOX) && shape.type == SHAPE_BOX)
    return intersect_box(vec3(shape.p0), vec3(shape.p1), ray, t, normal);
  if (HAS_SHAPE_TYPE(SHAPE_SPHERE) && shape.type == SHAPE_SPHERE)
    return intersect_sphere(shape.p0, ray, t, normal);
  if (HAS_SHAPE_TYPE(SHAPE_PRISM) && shape.type == SHAPE_PRISM)
    return intersect_prism(shape.p0, shape.p1, ray, t, normal);
  normal = vec3(0.0f);  // metaballs: see intersect_metaballs
  if (HAS_SHAPE_TYPE(SHAPE_METABALLS) && shape.type == SHAPE_METABALLS)
    return intersect_metaballs(SCENE shape, ray, any_hit, t);
  t = 0.0f;
  return false;
}

// Step 1 of "Precision at any scale": the hit point p = origin + t dir of `shape` (with its
// normal from the intersection) moved onto the surface, and the normal taken there. Exact for
// planes, boxes and spheres. Metaballs take one Newton step along the field's gradient (from
// 1e-3 off the surface it lands within 1e-6), only where p can be off by more than a quarter of
// the ray offset: where the ray came from further than 16 times |p| (origin + t > 16 |p|,
// max norms; a float sum errs by 2^-23 of its magnitude, the offset is 256 ulps of |p|).
//
// Two functions: the plane's case inline, the others in a call of their own (on the CPU a call
// that passes the shape and the ray by value: for the room's walls, most hits, that call was
// the costliest part of the room's ray tree; all of it inlined made pass 1 slower).
INLINE void project_onto_curved_surface(SCENE_IN Shape shape, Ray ray, float t, INOUT(vec3) p,
                                        INOUT(vec3) normal) {
  if (HAS_SHAPE_TYPE(SHAPE_BOX) && shape.type == SHAPE_BOX) {
    if (normal.x != 0.0f) p.x = normal.x > 0.0f ? shape.p1.x : shape.p0.x;
    if (normal.y != 0.0f) p.y = normal.y > 0.0f ? shape.p1.y : shape.p0.y;
    if (normal.z != 0.0f) p.z = normal.z > 0.0f ? shape.p1.z : shape.p0.z;
  } else if (HAS_SHAPE_TYPE(SHAPE_SPHERE) && shape.type == SHAPE_SPHERE) {
    vec3 c = vec3(shape.p0);
    normal = normalize(p - c);
    p = c + shape.p0.w * normal;
  } else if (HAS_SHAPE_TYPE(SHAPE_PRISM) && shape.type == SHAPE_PRISM) {
    for (uint i = 0u; i < 5u; ++i) {  // onto the plane of the face that was hit
      vec4 face = prism_face(shape.p0, shape.p1, i);
      if (dot(vec3(face), normal) > 0.999f) p -= (dot(vec3(face), p) - face.w) * vec3(face);
    }
  } else if (HAS_SHAPE_TYPE(SHAPE_METABALLS) && shape.type == SHAPE_METABALLS) {
    vec3 ao = abs(ray.origin);
    vec3 ap = abs(p);
    vec3 gradient;
    float f = metaball_field(SCENE shape, p, gradient) - shape.p0.w;
    float g2 = dot(gradient, gradient);
    if (max(max(ao.x, ao.y), ao.z) + t > 16.0f * max(max(ap.x, ap.y), ap.z) && g2 > 0.0f) {
      p -= (f / g2) * gradient;
      metaball_field(SCENE shape, p, gradient);
      g2 = dot(gradient, gradient);
    }
    normal = g2 > 0.0f ? -gradient * inversesqrt(g2) : -ray.dir;  // the field falls outwards
  }
}

INLINE_ALWAYS void project_onto_surface(SCENE_IN Shape shape, Ray ray, float t, INOUT(vec3) p,
                                        INOUT(vec3) normal) {
  if (HAS_SHAPE_TYPE(SHAPE_PLANE) && shape.type == SHAPE_PLANE) {
    vec3 n = vec3(shape.p0);
    p -= (dot(n, p) - shape.p0.w) * n;
  } else {
    project_onto_curved_surface(SCENE shape, ray, t, p, normal);
  }
}

// The box of a bounded shape, or false for a plane (the only unbounded type).
INLINE bool shape_bounds(Shape s, OUT(vec3) lo, OUT(vec3) hi) {
  lo = vec3(s.p0);
  hi = vec3(s.p1);  // boxes, metaballs and meshes keep their box in p0 / p1
  if (s.type == SHAPE_PLANE) return false;
  if (s.type == SHAPE_SPHERE) {
    lo = vec3(s.p0) - vec3(s.p0.w);
    hi = vec3(s.p0) + vec3(s.p0.w);
  } else if (s.type == SHAPE_PRISM) {
    lo = vec3(s.p0) - vec3(s.p1.x, 0.0f, s.p0.w);
    hi = vec3(s.p0) + vec3(s.p1.x, s.p1.y, s.p0.w);
  }
  return true;
}

// ---- Triangles -------------------------------------------------------------------------------

// Möller-Trumbore, both sides: the ray's t and the barycentric coordinates (u, v) of the hit
// (weights of v1 and v2). The edge tests allow TRIANGLE_EDGE_SLACK of overlap, so that a ray
// through an edge shared by two triangles meets at least one of them, not a crack between
// (a leak into a closed glass mesh); meeting both is harmless, the nearer wins.
CONST float TRIANGLE_EDGE_SLACK = 1e-6f;

INLINE bool intersect_triangle(vec3 p0, vec3 p1, vec3 p2, Ray ray, OUT(float) t, OUT(float) u,
                               OUT(float) v) {
  vec3 e1 = p1 - p0;
  vec3 e2 = p2 - p0;
  vec3 pv = cross(ray.dir, e2);
  float det = dot(e1, pv);
  t = 0.0f;
  u = 0.0f;
  v = 0.0f;
  if (det == 0.0f) return false;
  float inv = 1.0f / det;
  vec3 tv = ray.origin - p0;
  u = dot(tv, pv) * inv;
  if (u < -TRIANGLE_EDGE_SLACK || u > 1.0f + TRIANGLE_EDGE_SLACK) return false;
  vec3 qv = cross(tv, e1);
  v = dot(ray.dir, qv) * inv;
  if (v < -TRIANGLE_EDGE_SLACK || u + v > 1.0f + TRIANGLE_EDGE_SLACK) return false;
  t = dot(e2, qv) * inv;
  return t > ray.tmin && t < ray.tmax;
}

// ---- The scene: primitives and the BVH --------------------------------------------------------------

// Primitive `index` along the ray: a triangle (its t and barycentrics in `uvt`), or an analytic
// shape (t, and its normal).
INLINE bool intersect_primitive(SCENE_IN uint index, Ray ray, bool any_hit, OUT(float) t,
                                OUT(vec3) normal, OUT(vec2) uv) {
  Primitive prim = PRIM(index);
  uv = vec2(0.0f);
  if (HAS_SHAPE_TYPE(SHAPE_MESH) && prim.v0 != PRIM_SHAPE) {
    normal = vec3(0.0f);  // worked out for the closest hit only
    float u;
    float v;
    bool hit = intersect_triangle(VERTEX(prim.v0).position, VERTEX(prim.v1).position,
                                  VERTEX(prim.v2).position, ray, t, u, v);
    uv = vec2(u, v);
    return hit;
  }
  return intersect_shape(SCENE SHAPE(prim.shape), ray, any_hit, t, normal);
}

// The ray's parameter interval inside a node's box, or false where it misses it or enters it
// beyond tmax. `inv_dir` = 1 / dir. The far end is widened by 2 gamma(3) (pbrt-v4), so that
// rounding never loses a box the ray touches.
INLINE_ALWAYS bool node_interval(BvhNode node, vec3 origin, vec3 inv_dir, float tmin, float tmax,
                                 OUT(float) t_near) {
  vec3 a = (node.lo - origin) * inv_dir;
  vec3 b = (node.hi - origin) * inv_dir;
  vec3 near3 = min(a, b);
  vec3 far3 = max(a, b);
  t_near = max(max(max(near3.x, near3.y), near3.z), tmin);
  float t_far = min(min(min(far3.x, far3.y), far3.z), tmax) * (1.0f + 4.0f * 5.97e-8f);
  return t_near <= t_far;
}

// Primitive p along the ray, where it lies before best_t: best, best_t, best_normal and best_uv
// become p's hit.
INLINE_ALWAYS bool closer_primitive(SCENE_IN uint p, Ray ray, bool any_hit, INOUT(uint) best,
                                    INOUT(float) best_t, INOUT(vec3) best_normal,
                                    INOUT(vec2) best_uv) {
  float t;
  vec3 n;
  vec2 uv;
  PASS4_COUNT(primitive_tests, 1u);
  if (!intersect_primitive(SCENE p, make_ray(ray.origin, ray.dir, ray.tmin, best_t), any_hit, t,
                           n, uv))
    return false;
  best = p;
  best_t = t;
  best_normal = n;
  best_uv = uv;
  return true;
}

// The scene's primitives along the ray within (tmin, tmax): the closest (any_hit false), or the
// first found (any_hit: shadow rays). `best` returns the primitive, `best_t` its t, and
// `best_normal` / `best_uv` what intersect_primitive gave for it. The planes first, then the
// BVH, nearer child first, a child skipped once the closest hit so far lies before its box.
// One loop tests every leaf's primitives (one copy of the shape tests: inlined twice, they
// cost the CPU reference a fifth of pass 4).
//
// SCENE_FLAT_PRIMITIVES (GL: a scene of a few analytic shapes, no mesh; gl/backend.cpp): the
// bounded primitives, that many, are tested one after the other, without the BVH. Not for
// speed of the walk, which is short either way, but because on the GPU the traversal's code
// alone made every ray of such a scene several times slower, even with the stack below
// (docs/benchmarks.md, "The GPU regression found").
//
// The traversal's stack, BVH_STACK(i): on the CPU an array of each call. In GLSL one array of
// the invocation's, which every inlined copy of the traversal would share (pass 4 had three,
// the closest hit and two kinds of shadow ray, before its ray tree traced every ray through one
// call: shared/trace.h): a GPU keeps a dynamically indexed array in local memory, a 16-byte
// slot per element, and three stacks of 64 uints there made pass 4 of the room with the vase
// 3.5 times slower. Pass 4 (BVH_STACK_PACKED) keeps four entries to a uvec4, which made it
// faster again (and is still: one entry a slot, 23.4 against 14.9 ms for the vase's pass 4 on
// the H100, 2026-12-22); pass 1 is faster with one entry a slot (H200: 11.8 against 13.7 ms
// for the room with the vase; docs/benchmarks.md).
#if defined(GLSL) && defined(BVH_STACK_PACKED)
uvec4 bvh_stack_[BVH_STACK_SIZE / 4u];
#define BVH_STACK_DECLARE
#define BVH_STACK(i) bvh_stack_[(i) >> 2u][(i) & 3u]
#elif defined(GLSL)
uint bvh_stack_[BVH_STACK_SIZE];
#define BVH_STACK_DECLARE
#define BVH_STACK(i) bvh_stack_[i]
#else
#define BVH_STACK_DECLARE uint bvh_stack_[BVH_STACK_SIZE];
#define BVH_STACK(i) bvh_stack_[i]
#endif
INLINE_ALWAYS bool trace_primitives(SCENE_IN Ray ray, bool any_hit, OUT(uint) best,
                                    OUT(float) best_t, OUT(vec3) best_normal, OUT(vec2) best_uv) {
  best = 0u;
  best_t = ray.tmax;
  best_normal = vec3(0.0f);
  best_uv = vec2(0.0f);
  bool found = false;
#ifndef SCENE_FLAT_PRIMITIVES
  vec3 inv_dir = vec3(1.0f) / ray.dir;
  BVH_STACK_DECLARE
  uint top = 0u;
  float t_root;
  PASS4_COUNT(node_tests, FRAME.node_count > 0u ? 1u : 0u);
  if (FRAME.node_count > 0u &&
      node_interval(NODE(0u), ray.origin, inv_dir, ray.tmin, best_t, t_root)) {
    BVH_STACK(top) = 0u;  // (BVH_STACK names its index twice: no side effects in it)
    top++;
  }
#endif
  // The unbounded primitives are planes (the only shape without a box), tested inline.
  for (uint i = 0u; i < FRAME.unbounded_count; ++i) {
    float t;
    vec3 n;
    if (intersect_plane(SHAPE(PRIM(i).shape).p0, make_ray(ray.origin, ray.dir, ray.tmin, best_t),
                        t, n)) {
      found = true;
      best = i;
      best_t = t;
      best_normal = n;
      if (any_hit) return true;
    }
  }
#ifdef SCENE_FLAT_PRIMITIVES
  for (uint p = FRAME.unbounded_count; p < FRAME.unbounded_count + SCENE_FLAT_PRIMITIVES; ++p) {
    if (closer_primitive(SCENE p, ray, any_hit, best, best_t, best_normal, best_uv)) {
      found = true;
      if (any_hit) return true;
    }
  }
#else
  uint p = 0u;  // the leaf being tested: primitives [p, end)
  uint end = 0u;
  for (;;) {
    for (; p < end; ++p) {
      if (closer_primitive(SCENE p, ray, any_hit, best, best_t, best_normal, best_uv)) {
        found = true;
        if (any_hit) return true;
      }
    }
    // The next leaf the ray enters before best_t, or the end.
    bool leaf = false;
    while (!leaf && top > 0u) {
      --top;
      uint index = BVH_STACK(top);
      BvhNode node = NODE(index);
      while (node.count == 0u) {
        uint near_child = index + 1u;
        uint far_child = node.first;
        float t_near;
        float t_far;
        PASS4_COUNT(node_tests, 2u);
        // Both children read once: the one walked next is not read again.
        BvhNode near_node = NODE(near_child);
        BvhNode far_node = NODE(far_child);
        bool hit_near = node_interval(near_node, ray.origin, inv_dir, ray.tmin, best_t, t_near);
        bool hit_far = node_interval(far_node, ray.origin, inv_dir, ray.tmin, best_t, t_far);
        if (!hit_near && !hit_far) break;
        if (hit_near && hit_far) {
          if (t_far < t_near) {
            uint swap = near_child;
            near_child = far_child;
            far_child = swap;
            near_node = far_node;
          }
          if (top < BVH_STACK_SIZE) {
            BVH_STACK(top) = far_child;
            top++;
          }
        } else if (hit_far) {
          near_child = far_child;
          near_node = far_node;
        }
        index = near_child;
        node = near_node;
      }
      if (node.count > 0u) {
        leaf = true;
        p = node.first;
        end = node.first + node.count;
      }
    }
    if (!leaf) break;
  }
#endif
  return found;
}

// The box of primitive `index`: its triangle's, or its shape's (empty for a plane).
INLINE void primitive_bounds(SCENE_IN uint index, OUT(vec3) lo, OUT(vec3) hi) {
  Primitive prim = PRIM(index);
  if (prim.v0 == PRIM_SHAPE) {
    if (!shape_bounds(SHAPE(prim.shape), lo, hi)) {
      lo = vec3(T_INFINITY);
      hi = vec3(-T_INFINITY);
    }
    return;
  }
  vec3 a = VERTEX(prim.v0).position;
  vec3 b = VERTEX(prim.v1).position;
  vec3 c = VERTEX(prim.v2).position;
  lo = min(min(a, b), c);
  hi = max(max(a, b), c);
}

// The hit that trace_primitives found (`found`; else its fields are the ray's end), its normals
// and material. A triangle's hit point is its barycentric combination of the vertices (pbrt-v4:
// its error is that of the vertices, not of the ray's length), its normal the face's, its
// shading normal the vertex normals interpolated; an analytic shape's point is moved onto its
// surface.
INLINE_ALWAYS Hit scene_hit(SCENE_IN Ray ray, bool found, uint best, float t, vec3 n, vec2 uv) {
  Hit h = {ray.origin + t * ray.dir, t, n, 0u, n, 0u};
  if (found) {
    Primitive prim = PRIM(best);
    Shape shape = SHAPE(prim.shape);
    h.material = shape.material;
    h.shape = prim.shape;
    if (HAS_SHAPE_TYPE(SHAPE_MESH) && prim.v0 != PRIM_SHAPE) {
      Vertex a = VERTEX(prim.v0);
      Vertex b = VERTEX(prim.v1);
      Vertex c = VERTEX(prim.v2);
      float w = 1.0f - uv.x - uv.y;
      h.position = w * a.position + uv.x * b.position + uv.y * c.position;
      h.normal = normalize(cross(b.position - a.position, c.position - a.position));
      vec3 s = w * a.normal + uv.x * b.normal + uv.y * c.normal;
      float s2 = dot(s, s);
      h.shading = s2 > 0.0f ? s * inversesqrt(s2) : h.normal;
      if (dot(h.shading, h.normal) < 0.0f) h.shading = -h.shading;
    } else {
      project_onto_surface(SCENE shape, ray, t, h.position, h.normal);
      h.shading = h.normal;
    }
  }
  return h;
}

// Closest hit along the ray within (tmin, tmax).
INLINE_ALWAYS bool intersect_scene(SCENE_IN Ray ray, OUT(Hit) hit) {
  uint best;
  float t;
  vec3 n;
  vec2 uv;
  bool found = trace_primitives(SCENE ray, false, best, t, n, uv);
  hit = scene_hit(SCENE ray, found, best, t, n, uv);
  return found;
}

// Whether anything blocks the ray within (tmin, tmax): shadow rays.
INLINE_ALWAYS bool occluded(SCENE_IN Ray ray) {
  uint best;
  float t;
  vec3 n;
  vec2 uv;
  return trace_primitives(SCENE ray, true, best, t, n, uv);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_INTERSECT_H
