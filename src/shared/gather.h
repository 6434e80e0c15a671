// Pass 4's photon gather: the caustic irradiance at a point from the photons within eps, written
// once for the CPU reference and the GPU shaders. A gather first finds the runs of the map that
// may hold those photons (gather_runs), then sums over them (caustic_irradiance_of): apart, so
// that a pass can see how many photons a gather will visit before it makes it (the GL backend
// hands the heaviest to a whole work group, gl/shaders/gather_shared.comp).
#ifndef CAUSTICS_SHARED_GATHER_H
#define CAUSTICS_SHARED_GATHER_H

#include "kernels.h"
#include "types.h"
#include "voxel.h"

CAUSTICS_BEGIN

// First index in [0, count) whose photon has position.x >= x (the map is sorted by x first).
INLINE uint lower_bound_x(SCENE_IN uint count, float x) {
  uint lo = 0u;
  uint hi = count;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    PASS4_COUNT(search_reads, 1u);
    if (PHOTON(mid).position.x < x) {
      lo = mid + 1u;
    } else {
      hi = mid;
    }
  }
  return lo;
}

// Power times the kernel's profile of one photon at p (0 beyond eps). Unnormalised.
INLINE vec3 photon_contribution(Photon photon, vec3 p, uint kernel, float eps) {
  vec3 d = p - photon.position;
  float r2 = dot(d, d);
  if (r2 >= eps * eps) return vec3(0.0f);
  PASS4_COUNT(within, 1u);
  return photon.power * kernel_profile(kernel, sqrt(r2), eps);
}

// The photons a gather at p visits: GATHER_RUNS runs [begin, end) of the map, each empty where
// begin == end. The voxel gather has one run per column of its 3 x 3 x 3 voxels (formula 5),
// the lexicographic gather one (formula 3), brute force one over the whole map. A fixed count,
// so that loops over the runs unroll and the runs stay in registers.
CONST uint GATHER_RUNS = 9u;
struct GatherRuns {
  uint begin[GATHER_RUNS];
  uint end[GATHER_RUNS];
};

INLINE GatherRuns gather_runs(SCENE_IN vec3 p) {
  GatherRuns runs;
  for (uint r = 0u; r < GATHER_RUNS; ++r) {
    runs.begin[r] = 0u;
    runs.end[r] = 0u;
  }
  uint count = FRAME.photon_count;
  float eps = FRAME.eps;
  if (count == 0u || FRAME.gather == GATHER_NONE) return runs;
  if (FRAME.gather == GATHER_BRUTE) {
    runs.end[0] = count;
  } else if (FRAME.gather == GATHER_LEXICOGRAPHIC) {
    // Formula (3): the contiguous run of photons with x in [p.x - eps, p.x + eps].
    runs.begin[0] = lower_bound_x(SCENE count, p.x - eps);
    runs.end[0] = lower_bound_x(SCENE count, p.x + eps);
  } else {
    // Formula (5): the 27 voxels around p's voxel (voxels of side >= eps). The three voxels
    // (x, y, z-1..z+1) have consecutive keys, so their photons form one run: 9 runs in all.
    ivec3 v = voxel_coords(p, FRAME.grid_origin, FRAME.cell);
    ivec3 dims = ivec3(FRAME.grid_dims);
    int z0 = max(v.z - 1, 0);
    int z1 = min(v.z + 1, dims.z - 1);
    if (z0 > z1) return runs;
    for (int dx = -1; dx <= 1; ++dx) {
      int x = v.x + dx;
      if (x < 0 || x >= dims.x) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y = v.y + dy;
        if (y < 0 || y >= dims.y) continue;
        uint base = voxel_index(uvec3(uint(x), uint(y), uint(z0)), FRAME.grid_dims);
        uint begin = 0u;
        uint end = 0u;
        for (uint k = 0u; k <= uint(z1 - z0); ++k) {
          PASS4_COUNT(voxel_reads, 1u);
          VoxelRange range = VOXEL(base + k);
          if (range.begin == range.end) continue;
          if (begin == end) begin = range.begin;
          end = range.end;
        }
        uint r = uint((dx + 1) * 3 + dy + 1);
        runs.begin[r] = begin;
        runs.end[r] = end;
      }
    }
  }
  return runs;
}

// Photons the gather with these runs visits.
INLINE uint gather_visits(GatherRuns runs) {
  uint n = 0u;
  for (uint r = 0u; r < GATHER_RUNS; ++r) n += runs.end[r] - runs.begin[r];
  return n;
}

// Sum of power * profile over the photons [begin, end) of the map. A brute-force map is in
// emission order and holds the unstored photons too: those are skipped.
INLINE vec3 gather_run(SCENE_IN uint begin, uint end, vec3 p) {
  vec3 sum = vec3(0.0f);
  PASS4_COUNT(visited, end - begin);
  bool check = FRAME.gather == GATHER_BRUTE;
  for (uint i = begin; i < end; ++i) {
    Photon photon = PHOTON(i);
    if (!check || (photon.flags & PHOTON_VALID) != 0u)
      sum += photon_contribution(photon, p, FRAME.gather_kernel, FRAME.eps);
  }
  return sum;
}

// Caustic irradiance at p from the photons of `runs`: sum_i power_i K(|p - p_i|) over those
// within eps (the three gathers give the same sum up to float rounding).
INLINE vec3 caustic_irradiance_of(SCENE_IN GatherRuns runs, vec3 p) {
  vec3 sum = vec3(0.0f);
  for (uint r = 0u; r < GATHER_RUNS; ++r) {
    if (runs.begin[r] < runs.end[r]) sum += gather_run(SCENE runs.begin[r], runs.end[r], p);
  }
  return sum * kernel_normalization(FRAME.gather_kernel, FRAME.eps);
}

// Caustic irradiance at p, by FRAME.gather.
INLINE vec3 caustic_irradiance(SCENE_IN vec3 p) {
  if (FRAME.photon_count == 0u || FRAME.gather == GATHER_NONE) return vec3(0.0f);
  PASS4_COUNT(gathers, 1u);
  return caustic_irradiance_of(SCENE gather_runs(SCENE p), p);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_GATHER_H
