// The voxel grid of passes 2-4: cubic voxels of side `cell` (the gather radius eps, or more)
// over a box, and how that box is chosen.
#ifndef CAUSTICS_SHARED_VOXEL_H
#define CAUSTICS_SHARED_VOXEL_H

#include "types.h"

CAUSTICS_BEGIN

// Formula (4): integer voxel coordinates of point p (may fall outside the grid).
INLINE ivec3 voxel_coords(vec3 p, vec3 origin, float cell) {
  // Clamped (beyond the grid either way) before the conversion, which has no value out of range.
  return ivec3(clamp(floor((p - origin) / cell), -1.0f, 2147483520.0f));
}

INLINE bool voxel_in_grid(ivec3 v, uvec3 dims) {
  return v.x >= 0 && v.y >= 0 && v.z >= 0 && uint(v.x) < dims.x && uint(v.y) < dims.y &&
         uint(v.z) < dims.z;
}

// Linear index that orders voxels lexicographically by (x, y, z): z varies fastest, so the
// three voxels (x, y, z-1..z+1) are consecutive keys and their photons one contiguous run.
INLINE uint voxel_index(uvec3 v, uvec3 dims) { return (v.x * dims.y + v.y) * dims.z + v.z; }

// Sort key of a photon: its voxel's index, or VOXEL_KEY_INVALID for an invalid photon or one
// outside the grid (those sort to the end of the map).
INLINE uint photon_voxel_key(vec3 position, uint flags, vec3 origin, float cell, uvec3 dims) {
  if ((flags & PHOTON_VALID) == 0u) return VOXEL_KEY_INVALID;
  ivec3 v = voxel_coords(position, origin, cell);
  if (!voxel_in_grid(v, dims)) return VOXEL_KEY_INVALID;
  return voxel_index(uvec3(v), dims);
}

// Pass 3: element i of the sorted keys starts its voxel's run where the previous key differs
// (it writes begin = i), and ends it where the next one does (it writes end = i + 1). Each voxel
// has exactly one of each, so the parallel writes never collide.
INLINE bool voxel_run_first(uint i, uint key, uint prev_key) {
  return key != VOXEL_KEY_INVALID && (i == 0u || prev_key != key);
}
INLINE bool voxel_run_last(uint i, uint count, uint key, uint next_key) {
  return key != VOXEL_KEY_INVALID && (i + 1u == count || next_key != key);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_VOXEL_H
