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

#if defined(CAUSTICS_CPP) && defined(__SSE2__)
#include <xmmintrin.h>  // gather_dense_simd_add
#endif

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

// Power times the kernel's profile of a photon at `position` with `power`, at p (0 beyond
// eps). Unnormalised.
INLINE vec3 power_within_eps(vec3 position, vec3 power, vec3 p, uint kernel, float eps) {
  vec3 d = p - position;
  float r2 = dot(d, d);
  if (r2 >= eps * eps) return vec3(0.0f);
  PASS4_COUNT(within, 1u);
  return power * kernel_profile(kernel, sqrt(r2), eps);
}
INLINE vec3 photon_contribution(Photon photon, vec3 p, uint kernel, float eps) {
  return power_within_eps(photon.position, photon.power, p, kernel, eps);
}
// The same for photon i of the map, read a field at a time: its power only where it is within
// eps (a third of the visits), so that a GPU reads 16 bytes of the others, not 32 (H100, the
// gathers at 16M photons 3.51 -> 3.32 ms; docs/benchmarks.md, "One counter's atomics").
INLINE vec3 map_photon_within_eps(SCENE_IN uint i, vec3 p, uint kernel, float eps) {
  vec3 d = p - PHOTON(i).position;
  float r2 = dot(d, d);
  if (r2 >= eps * eps) return vec3(0.0f);
  PASS4_COUNT(within, 1u);
  return PHOTON(i).power * kernel_profile(kernel, sqrt(r2), eps);
}

// Extends the run [begin, end) of consecutive cells by the next cell's photons `range`: a run
// reaches from the first of its cells that holds photons to the last (empty cells leave it).
INLINE void extend_run(VoxelRange range, INOUT(uint) begin, INOUT(uint) end) {
  if (range.begin == range.end) return;
  if (begin == end) begin = range.begin;
  end = range.end;
}

// The photons a gather at p visits: GATHER_RUNS runs [begin, end) of the map, each empty where
// begin == end. The voxel gather has one run per column of the voxels it walks (formula 5: 3 x 3
// columns of 3 voxels with voxels of side eps, 2 x 2 of 2 from a side of 2 eps on), the
// lexicographic gather one (formula 3), brute force one over the whole map. A fixed count, so
// that loops over the runs unroll and the runs stay in registers.
CONST uint GATHER_RUNS = 9u;
struct GatherRuns {
  uint begin[GATHER_RUNS];
  uint end[GATHER_RUNS];
  ivec2 column0;  // voxel gather: the cells (x, y) of run 0's column; run r's is
                  // column0 + (r / 3, r % 3)
};

// The cells a voxel gather at p walks: lo..hi per axis, the cells of p - eps and p + eps, at
// most 3 per axis (cells of side >= eps; the third only where rounding asks for a fourth); in a
// dense grid clamped to it (empty where the box misses the grid).
struct CellSpan {
  ivec3 lo;
  ivec3 hi;
  bool empty;
};
INLINE_ALWAYS CellSpan gather_cell_span(SCENE_IN vec3 p) {
  CellSpan span;
  vec3 reach = vec3(FRAME.eps);
  span.empty = false;
  if ((FRAME.flags & FRAME_HASHED_GRID) != 0u) {
    span.lo = hashed_voxel_coords(p - reach, FRAME.grid_origin, FRAME.cell);
    span.hi = hashed_voxel_coords(p + reach, FRAME.grid_origin, FRAME.cell);
  } else {
    span.lo = max(voxel_coords(p - reach, FRAME.grid_origin, FRAME.cell), ivec3(0));
    span.hi = min(voxel_coords(p + reach, FRAME.grid_origin, FRAME.cell),
                  ivec3(FRAME.grid_dims) - ivec3(1));
    span.empty = span.lo.x > span.hi.x || span.lo.y > span.hi.y || span.lo.z > span.hi.z;
  }
  span.hi = min(span.hi, span.lo + ivec3(2));
  return span;
}

#ifdef CAUSTICS_CPP
// Whether a block of the dense grid's voxels lo..hi holds a photon (voxel.h's block mask).
INLINE bool any_voxel_block(const uint32_t* blocks, CellSpan span, uvec3 dims) {
  uvec3 bdims = voxel_block_dims(dims);
  uvec3 lo = uvec3(span.lo) >> VOXEL_BLOCK_SHIFT;
  uvec3 hi = uvec3(span.hi) >> VOXEL_BLOCK_SHIFT;
  for (uint x = lo.x; x <= hi.x; ++x)
    for (uint y = lo.y; y <= hi.y; ++y)
      for (uint z = lo.z; z <= hi.z; ++z) {
        uint b = voxel_index(uvec3(x, y, z), bdims);
        if ((blocks[b >> 5u] >> (b & 31u)) & 1u) return true;
      }
  return false;
}
#endif

INLINE GatherRuns gather_runs(SCENE_IN vec3 p) {
  GatherRuns runs;
  for (uint r = 0u; r < GATHER_RUNS; ++r) {
    runs.begin[r] = 0u;
    runs.end[r] = 0u;
  }
  runs.column0 = ivec2(0);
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
    // Formula (5), for cells of any side >= eps: the cells that the box [p - eps, p + eps]
    // overlaps hold every photon within eps of p. With the paper's cells of side eps that is
    // 3 per axis, its 27 voxels; with cells of side >= 2 eps (RenderSettings::voxel_side, or a
    // grid grown to fit the voxel limit) at most 2, 8 voxels. The cells (x, y, z0..z1) have
    // consecutive keys, so their photons form one run: a run per column, at most 9.
    // (The column loops keep constant bounds, so that they unroll and each run's index is a
    // constant: the runs stay in registers on the GPU, not in local memory.)
    CellSpan span = gather_cell_span(SCENE p);
    if (span.empty) return runs;
#if defined(CAUSTICS_CPP) && defined(CAUSTICS_PASS4_UNCOUNTED)
    // The CPU reference's block mask (voxel.h), where it has one: no photon in the blocks of
    // the span, no run. (Not in the counted build, which counts the voxel reads that every
    // backend makes.)
    if (scene_.voxel_blocks != nullptr && (FRAME.flags & FRAME_HASHED_GRID) == 0u &&
        !any_voxel_block(scene_.voxel_blocks, span, FRAME.grid_dims))
      return runs;
#endif
    runs.column0 = ivec2(span.lo.x, span.lo.y);
    for (int dx = 0; dx < 3; ++dx) {
      for (int dy = 0; dy < 3; ++dy) {
        int x = span.lo.x + dx;
        int y = span.lo.y + dy;
        if (x > span.hi.x || y > span.hi.y) continue;
        uint begin = 0u;
        uint end = 0u;
        if ((FRAME.flags & FRAME_HASHED_GRID) != 0u) {
          // The hashed grid: the slots of (x, y, z0..z1) are consecutive modulo the table, so
          // each column is one run of the map read as if it were written twice over,
          // [0, 2 count): a column whose slots wrap past the table's end runs on into the
          // second copy (run_photon_contribution folds it back).
          uint table = FRAME.grid_dims.x;
          uint base = (hashed_row_slot(x, y, table) + uint(span.lo.z)) & (table - 1u);
          for (uint k = 0u; k <= uint(span.hi.z - span.lo.z); ++k) {
            PASS4_COUNT(voxel_reads, 1u);
            uint slot = base + k;
            uint offset = 0u;
            if (slot >= table) {
              slot -= table;
              offset = count;
            }
            VoxelRange range = VOXEL(slot);
            range.begin += offset;
            range.end += offset;
            extend_run(range, begin, end);
          }
        } else {
          uint base = voxel_index(uvec3(uint(x), uint(y), uint(span.lo.z)), FRAME.grid_dims);
          for (uint k = 0u; k <= uint(span.hi.z - span.lo.z); ++k) {
            PASS4_COUNT(voxel_reads, 1u);
            extend_run(VOXEL(base + k), begin, end);
          }
        }
        uint r = uint(dx * 3 + dy);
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

// What a run's photons must share with the run to count in it: nothing, but in a hashed grid
// the column (x, y) of run r, since cells of other columns may share its slots (and a photon
// within eps of p would then count twice, once in its own column's run).
struct RunColumn {
  bool check;
  ivec2 xy;
};
INLINE RunColumn run_column(SCENE_IN GatherRuns runs, uint r) {
  RunColumn c;
  c.check = (FRAME.flags & FRAME_HASHED_GRID) != 0u && FRAME.gather == GATHER_VOXEL;
  c.xy = runs.column0 + ivec2(int(r / 3u), int(r % 3u));
  return c;
}

// Power times the kernel's profile of photon i of a run at p, or 0 where it does not count: a
// brute-force map (in emission order) holds the unstored photons too; a hashed grid's run may
// hold other columns' photons, and indexes the map as if written twice over.
INLINE vec3 run_photon_contribution(SCENE_IN uint i, RunColumn column, vec3 p) {
  if (!column.check && FRAME.gather != GATHER_BRUTE)  // every photon of the run counts
    return map_photon_within_eps(SCENE i, p, FRAME.gather_kernel, FRAME.eps);
  Photon photon = PHOTON(column.check && i >= FRAME.photon_count ? i - FRAME.photon_count : i);
  if (FRAME.gather == GATHER_BRUTE && (photon.flags & PHOTON_VALID) == 0u) return vec3(0.0f);
  if (column.check) {
    ivec3 c = hashed_voxel_coords(photon.position, FRAME.grid_origin, FRAME.cell);
    if (c.x != column.xy.x || c.y != column.xy.y) return vec3(0.0f);
  }
  return photon_contribution(photon, p, FRAME.gather_kernel, FRAME.eps);
}

#if defined(CAUSTICS_CPP) && defined(__SSE2__) && defined(CAUSTICS_PASS4_UNCOUNTED)
// The CPU's form of gather_run's dense loop, taken by caustic_irradiance_of for all of a
// gather's runs at once: four photons at a time in SSE registers, the same per-photon
// arithmetic as photon_contribution (r^2 < eps^2, sqrt, the profile), without its branch,
// which a third of the visits take (`render --stats --work`: within_fraction), so that the CPU
// predicted it badly. Only the order of the sum's additions differs. (Not in the counted
// build, pass4_work.cpp, which counts each photon within eps: it and the GPU take the loop.)
#define CAUSTICS_SIMD_GATHER 1
struct SimdGatherSum {  // four lanes of r, g and b, and what the runs' tails added one at a time
  __m128 r;
  __m128 g;
  __m128 b;
  vec3 tail;
};
INLINE SimdGatherSum simd_gather_sum() {
  return SimdGatherSum{_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps(), vec3(0.0f)};
}
INLINE vec3 simd_gather_total(const SimdGatherSum& s) {
  alignas(16) float lanes[3][4];
  _mm_store_ps(lanes[0], s.r);
  _mm_store_ps(lanes[1], s.g);
  _mm_store_ps(lanes[2], s.b);
  return vec3((lanes[0][0] + lanes[0][1]) + (lanes[0][2] + lanes[0][3]),
              (lanes[1][0] + lanes[1][1]) + (lanes[1][2] + lanes[1][3]),
              (lanes[2][0] + lanes[2][1]) + (lanes[2][2] + lanes[2][3])) +
         s.tail;
}
// Adds the run of photons [0, n) to `sum`.
INLINE void gather_dense_simd_add(SimdGatherSum& sum, const Photon* photons, uint n,
                                  uint readable, vec3 p, uint kernel, float eps) {
  const __m128 px = _mm_set1_ps(p.x);
  const __m128 py = _mm_set1_ps(p.y);
  const __m128 pz = _mm_set1_ps(p.z);
  const __m128 eps2 = _mm_set1_ps(eps * eps);
  const __m128 veps = _mm_set1_ps(eps);
  const __m128 one = _mm_set1_ps(1.0f);
  const bool smooth = kernel == KERNEL_SMOOTHSTEP;
  __m128 sr = sum.r;
  __m128 sg = sum.g;
  __m128 sb = sum.b;
  // The last block of a run may reach past it, into the map's next photons (`readable` of
  // them may be read from `photons` on): its lanes past the run are masked out.
  uint blocks = readable >= ((n + 3u) & ~3u) ? (n + 3u) / 4u : n / 4u;
  uint i = 0u;
  for (uint block = 0u; block < blocks; ++block, i += 4u) {
    const float* f = reinterpret_cast<const float*>(photons + i);
    // Photon: position, flags, power, wavelength: 8 floats; transposed, four photons' x, y, z
    // (and flags), then their r, g, b (and wavelengths).
    __m128 x = _mm_loadu_ps(f);
    __m128 y = _mm_loadu_ps(f + 8);
    __m128 z = _mm_loadu_ps(f + 16);
    __m128 unused = _mm_loadu_ps(f + 24);
    _MM_TRANSPOSE4_PS(x, y, z, unused);
    __m128 r = _mm_loadu_ps(f + 4);
    __m128 g = _mm_loadu_ps(f + 12);
    __m128 b = _mm_loadu_ps(f + 20);
    __m128 wl = _mm_loadu_ps(f + 28);
    _MM_TRANSPOSE4_PS(r, g, b, wl);
    __m128 dx = _mm_sub_ps(px, x);
    __m128 dy = _mm_sub_ps(py, y);
    __m128 dz = _mm_sub_ps(pz, z);
    __m128 r2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    __m128 within = _mm_cmplt_ps(r2, eps2);
    if (i + 4u > n) {
      __m128 lane = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f);
      within = _mm_and_ps(within, _mm_cmplt_ps(lane, _mm_set1_ps(float(n - i))));
    }
    __m128 t = _mm_div_ps(_mm_sqrt_ps(r2), veps);
    __m128 w;
    if (smooth) {  // 1 - smoothstep(0, eps, r)
      t = _mm_min_ps(t, one);
      w = _mm_sub_ps(one, _mm_mul_ps(_mm_mul_ps(t, t),
                                     _mm_sub_ps(_mm_set1_ps(3.0f), _mm_add_ps(t, t))));
    } else {
      w = _mm_sub_ps(one, t);
    }
    w = _mm_and_ps(within, w);
    sr = _mm_add_ps(sr, _mm_mul_ps(r, w));
    sg = _mm_add_ps(sg, _mm_mul_ps(g, w));
    sb = _mm_add_ps(sb, _mm_mul_ps(b, w));
  }
  sum.r = sr;
  sum.g = sg;
  sum.b = sb;
  for (; i < n; ++i) sum.tail += photon_contribution(photons[i], p, kernel, eps);
}
#endif

// Sum of power * profile over the photons [begin, end) of a run (its column's) at p.
INLINE vec3 gather_run(SCENE_IN uint begin, uint end, RunColumn column, vec3 p) {
  vec3 sum = vec3(0.0f);
  PASS4_COUNT(visited, end - begin);
  if (!column.check && FRAME.gather != GATHER_BRUTE) {
    // The dense grid's and the lexicographic runs: every photon counts, in place.
    uint kernel = FRAME.gather_kernel;
    float eps = FRAME.eps;
    for (uint i = begin; i < end; ++i) sum += map_photon_within_eps(SCENE i, p, kernel, eps);
    return sum;
  }
  for (uint i = begin; i < end; ++i) sum += run_photon_contribution(SCENE i, column, p);
  return sum;
}

// Caustic irradiance at p from the photons of `runs`: sum_i power_i K(|p - p_i|) over those
// within eps (the three gathers give the same sum up to float rounding).
INLINE_ALWAYS vec3 caustic_irradiance_of(SCENE_IN GatherRuns runs, vec3 p) {
#ifdef CAUSTICS_SIMD_GATHER
  // The CPU: every dense run into the same four lanes, their sum taken once.
  if (!run_column(SCENE runs, 0u).check && FRAME.gather != GATHER_BRUTE) {
    SimdGatherSum lanes = simd_gather_sum();
    for (uint r = 0u; r < GATHER_RUNS; ++r) {
      if (runs.begin[r] < runs.end[r])
        gather_dense_simd_add(lanes, &PHOTON(runs.begin[r]), runs.end[r] - runs.begin[r],
                              FRAME.photon_count - runs.begin[r], p, FRAME.gather_kernel,
                              FRAME.eps);
    }
    return simd_gather_total(lanes) * kernel_normalization(FRAME.gather_kernel, FRAME.eps);
  }
#endif
  vec3 sum = vec3(0.0f);
  for (uint r = 0u; r < GATHER_RUNS; ++r) {
    if (runs.begin[r] < runs.end[r])
      sum += gather_run(SCENE runs.begin[r], runs.end[r], run_column(SCENE runs, r), p);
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
