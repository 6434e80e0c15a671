// The storage blocks of the voxel build (layouts and bindings: layout.h), and the pieces
// of it that more than one pass runs. Include after bindings.glsl.
#ifndef CAUSTICS_GL_BUILD_GLSL
#define CAUSTICS_GL_BUILD_GLSL

#include "layout.h"
#include "shared/grid.h"
#include "shared/voxel.h"

// Each pass declares only the blocks it uses (USE_<block> before including this file): Mesa
// counts every declared block against the limit of 16 per shader.
#ifdef USE_HISTOGRAM  // what count_photon() writes
#define USE_RANKS
#define USE_CELL_COUNTS
#define USE_BUCKET_MARKS
#define USE_TOUCHED
#define USE_COUNTERS
#endif

#ifdef USE_SORTED_PHOTONS
layout(std430, binding = BINDING_SORTED_PHOTONS) writeonly buffer SortedPhotonBlock {
  Photon sorted_photons[];
};
#endif
#ifdef USE_SORTED_KEYS
layout(std430, binding = BINDING_SORTED_KEYS) buffer SortedKeyBlock { uint sorted_keys[]; };
#endif
#ifdef USE_PAIRS
layout(std430, binding = BINDING_PAIRS) buffer PairBlock { uvec2 pairs[]; };
#endif
#ifdef USE_PAIRS_OUT
layout(std430, binding = BINDING_PAIRS_OUT) writeonly buffer PairOutBlock { uvec2 pairs_out[]; };
#endif
#ifdef USE_RANKS
layout(std430, binding = BINDING_RANKS) buffer RankBlock { uint ranks[]; };
#endif
#ifdef USE_CELL_COUNTS
layout(std430, binding = BINDING_CELL_COUNTS) buffer CellCountBlock { uint cell_counts[]; };
#endif
#ifdef USE_BUCKET_MARKS
layout(std430, binding = BINDING_BUCKET_MARKS) buffer BucketMarkBlock { uint bucket_marks[]; };
#endif
#ifdef USE_BUCKET_SUMS
layout(std430, binding = BINDING_BUCKET_SUMS) buffer BucketSumBlock { uint bucket_sums[]; };
#endif
#ifdef USE_TOUCHED
layout(std430, binding = BINDING_TOUCHED) buffer TouchedBlock { uint touched[]; };
#endif
#ifdef USE_COUNTERS
layout(std430, binding = BINDING_COUNTERS) buffer CounterBlock { BuildCounters counters; };
#endif
#ifdef USE_STATS
layout(std430, binding = BINDING_STATS) buffer StatsBlock { FrameStats stats; };
#endif
#ifdef USE_SCAN
layout(std430, binding = BINDING_SCAN_DATA) buffer ScanDataBlock { uint scan_data[]; };
layout(std430, binding = BINDING_SCAN_BLOCKS) buffer ScanBlockBlock { uint scan_blocks[]; };
#endif

// The key a photon is sorted by: its voxel's index (formula 4), or, for the lexicographic map,
// its x coordinate as an unsigned integer of the same order (negative floats have their bits
// flipped, positive ones their sign set). Invalid photons get VOXEL_KEY_INVALID, above all others.
uint photon_sort_key(Photon p) {
#ifdef LEXICOGRAPHIC
  if ((p.flags & PHOTON_VALID) == 0u) return VOXEL_KEY_INVALID;
  return float_order_key(p.position.x);
#else
  return photon_voxel_key(p.position, p.flags, FRAME.grid_origin, FRAME.cell, FRAME.grid_dims,
                          (FRAME.flags & FRAME_HASHED_GRID) != 0u);
#endif
}

// Counting sort, histogram step (pass 1 runs it when fused, else photon_keys.comp): counts the
// photon in its voxel, keeping its place there (the atomic's old value) for the scatter; the
// first photon of a bucket puts the bucket on the touched list, so that later passes visit
// only the buckets that hold photons.
#ifdef USE_HISTOGRAM
void count_photon(uint index, uint key) {
  uint rank = 0u;
  if (key != VOXEL_KEY_INVALID) {
    rank = atomicAdd(cell_counts[key], 1u);
    if (rank == 0u) {
      uint bucket = key / BUCKET_CELLS;
      if (atomicExchange(bucket_marks[bucket], 1u) == 0u) {
        touched[atomicAdd(counters.touched_buckets, 1u)] = bucket;
      }
    }
  }
  ranks[index] = rank;
}
#endif

#endif  // CAUSTICS_GL_BUILD_GLSL
