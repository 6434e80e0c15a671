// Where the voxel grid of passes 2-4 lies, chosen each frame on the CPU and on the GPU alike.
#ifndef CAUSTICS_SHARED_GRID_H
#define CAUSTICS_SHARED_GRID_H

#include "types.h"

CAUSTICS_BEGIN

// The grid covers the box where this frame's photons landed (GRID_PHOTONS, the default): pass 1
// records the stored photons' bounding box, and the grid is laid over it, so that no photon is
// left out, wherever the light goes (an infinite floor, bounds drawn too tight). Its cells have
// the side asked for (eps x RenderSettings::voxel_side) while the box fits the voxel limit; a
// larger box first grows the cells, up to GRID_MAX_GROWTH times that (the gather walks the
// cells its box of side 2 eps overlaps, so the picture does not change; each gather visits
// more photons). A box that
// needs more (a few photons that left a glass ball almost level and landed hundreds of units
// away on an open floor) is cut down to its part within a margin of the scene's bounds, the
// widest margin that fits: the photons beyond are left out of the voxel gather, and reported.
// GRID_BOUNDS is the paper's grid: the scene's bounds, fixed, known before pass 1; photons
// outside it are left out, and reported.
// GRID_HASHED (shared/voxel.h): cells of side eps over all space from the scene's bounds' min
// corner, hashed into a table sized to the photon count. Known before pass 1, never grows its
// cells and leaves no photon out, and its memory follows the photons, not 1/eps^3: the grid of
// progressive passes, whose radius shrinks pass after pass.
CONST uint GRID_PHOTONS = 0u;
CONST uint GRID_BOUNDS = 1u;
CONST uint GRID_HASHED = 2u;
CONST float GRID_MAX_GROWTH = 4.0f;

// How a grid was laid (GridFit::fit, VoxelGrid::fit).
CONST uint GRID_FIT_EXACT = 0u;    // cells of side eps
CONST uint GRID_FIT_GREW = 1u;     // cells larger than eps, to fit the voxel limit
CONST uint GRID_FIT_COARSE = 3u;   // no fit within the growth allowed: one cell over the box
CONST uint GRID_FIT_CLIPPED = 4u;  // flag: the photons' box was cut down to fit (see above)
CONST uint GRID_FIT_HASHED = 8u;   // a hashed grid: cells of side eps, dims = (table, 1, 1)

// A float as an unsigned integer of the same order (negative floats have their bits flipped,
// positive ones their sign bit set), so that integer atomics can take minima and maxima.
INLINE uint float_order_key(float x) {
  uint bits = floatBitsToUint(x);
  return (bits & 0x80000000u) != 0u ? ~bits : bits | 0x80000000u;
}
INLINE float float_from_order_key(uint k) {
  return uintBitsToFloat((k & 0x80000000u) != 0u ? k & 0x7fffffffu : ~k);
}

struct GridFit {
  vec3 origin;
  float cell;
  uvec3 dims;
  uint fit;  // GRID_FIT_*
};

// Cubic cells of side >= eps over the box [lo, hi] (padded by a thousandth of its size, so that
// points on its faces stay inside), at most max_cells of them, the cells growing by at most
// max_growth; GRID_FIT_COARSE where that is not enough. An empty box (lo > hi) gives one cell
// at the origin.
INLINE GridFit fit_grid(vec3 lo, vec3 hi, float eps, float max_cells, float max_growth) {
  if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) {
    lo = vec3(0.0f);
    hi = vec3(0.0f);
  }
  vec3 size = hi - lo;
  float pad = 1e-3f * max(max(size.x, size.y), max(size.z, eps));
  vec3 extent = size + vec3(2.0f * pad);
  GridFit g;
  g.origin = lo - vec3(pad);
  g.cell = eps;
  g.dims = uvec3(1u);
  g.fit = GRID_FIT_EXACT;
  for (int attempt = 0; attempt < 8; ++attempt) {
    vec3 n = max(ceil(extent / g.cell), vec3(1.0f));
    float cells = n.x * n.y * n.z;
    if (cells <= max_cells) {
      if (g.cell > max_growth * eps) break;
      g.dims = uvec3(n);
      g.fit = g.cell > eps ? GRID_FIT_GREW : GRID_FIT_EXACT;
      return g;
    }
    // The cube root of the excess, and a little more for each axis's rounding up.
    g.cell = min(g.cell * max(pow(cells / max_cells, 1.0f / 3.0f), 1.0f) * 1.0001f, 3.0e38f);
  }
  g.cell = max(max(max(extent.x, extent.y), extent.z), eps);
  g.dims = uvec3(1u);
  g.fit = GRID_FIT_COARSE;
  return g;
}

// The grid of a GRID_PHOTONS frame over the stored photons' box [lo, hi], as said above;
// [bounds_lo, bounds_hi] are the scene's bounds.
INLINE GridFit photon_grid(vec3 lo, vec3 hi, vec3 bounds_lo, vec3 bounds_hi, float eps,
                           float max_cells) {
  GridFit g = fit_grid(lo, hi, eps, max_cells, GRID_MAX_GROWTH);
  if (g.fit != GRID_FIT_COARSE) return g;
  // The widest margin m around the bounds whose part of the box fits, by bisection: the part
  // grows with m.
  vec3 beyond = max(max(bounds_lo - lo, hi - bounds_hi), vec3(0.0f));
  float m_fits = 0.0f;
  float m_fails = max(max(beyond.x, beyond.y), beyond.z);
  GridFit best = fit_grid(max(lo, bounds_lo), min(hi, bounds_hi), eps, max_cells, 3.0e38f);
  for (int step = 0; step < 24; ++step) {
    float m = 0.5f * (m_fits + m_fails);
    GridFit part = fit_grid(max(lo, bounds_lo - vec3(m)), min(hi, bounds_hi + vec3(m)), eps,
                            max_cells, GRID_MAX_GROWTH);
    if (part.fit == GRID_FIT_COARSE) {
      m_fails = m;
    } else {
      m_fits = m;
      best = part;
    }
  }
  best.fit |= GRID_FIT_CLIPPED;
  return best;
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_GRID_H
