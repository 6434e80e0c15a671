// Counting sort over the touched buckets only (one work group per bucket on the touched list,
// an indirect dispatch sized on the GPU; a bucket is BUCKET_CELLS consecutive voxels):
//   BUCKET_STAGE 0: bucket_sums[b] = photons in bucket b;
//   (scan.comp then turns bucket_sums into each bucket's first photon index)
//   BUCKET_STAGE 1: each voxel's range [begin, end) from the scan of the bucket's cell counts
//                   plus the bucket's offset, written where the voxel holds photons (the others
//                   stay {0, 0}, empty); the counts are cleared for the next frame as they are
//                   read.
// EVERY_BUCKET: a direct dispatch of one group per bucket of the grid instead, the groups of
// buckets without photons (bucket_marks 0) returning at once. On NVIDIA the indirect dispatch
// cost more than the empty groups (docs/benchmarks.md, "Passes 2 and 3 step by step"); the
// host takes it where the grid's buckets fit one dispatch.
#define WITHOUT_GEOMETRY
#define USE_CELL_COUNTS
#define USE_BUCKET_SUMS
#define USE_COUNTERS
#ifdef EVERY_BUCKET
#define USE_BUCKET_MARKS
#else
#define USE_TOUCHED
#endif
#define VOXEL_ARRAY_ACCESS writeonly
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"
#define GROUP_SCAN_SIZE SCAN_GROUP_SIZE
#include "group_scan.glsl"

layout(local_size_x = SCAN_GROUP_SIZE) in;

shared uint group_voxels_used;

void main() {
#ifdef EVERY_BUCKET
  uint bucket = gl_WorkGroupID.x;
  if (bucket_marks[bucket] == 0u) return;  // the whole group: no barrier is left waiting
#else
  uint bucket = touched[gl_WorkGroupID.x];
#endif
  uint first_cell = bucket * BUCKET_CELLS + gl_LocalInvocationID.x * SCAN_ITEMS;
  uint counts[SCAN_ITEMS];
  uint sum = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    counts[k] = first_cell + k < dispatch.count ? cell_counts[first_cell + k] : 0u;
    sum += counts[k];
  }
  uint total;
  uint before = group_exclusive_scan(sum, total);
#if BUCKET_STAGE == 0
  if (gl_LocalInvocationID.x == 0u) bucket_sums[bucket] = total;
#else
  if (gl_LocalInvocationID.x == 0u) group_voxels_used = 0u;
  group_sync();
  uint next = bucket_sums[bucket] + before;
  uint used = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    if (counts[k] == 0u) continue;
    VoxelRange range = {next, next + counts[k]};
    VOXEL(first_cell + k) = range;
    cell_counts[first_cell + k] = 0u;
    next += counts[k];
    used++;
  }
  if (used > 0u) atomicAdd(group_voxels_used, used);
  group_sync();
  if (gl_LocalInvocationID.x == 0u) atomicAdd(counters.voxels_used, group_voxels_used);
#endif
}
