// Pass 3 as the paper does it, for the maps sorted by a comparison or radix sort: each element
// compares its key with its neighbours' (shared/voxel.h) and writes the begin or the end of its
// voxel's run. Every voxel has one of each, so the writes never collide. The array must be zero
// before: a zero range is an empty one (a fill, or reset_voxels on the previous build's keys).
#include "common.cl"

GROUP_KERNEL void fill_voxels(global const uint* sorted_keys, uint count,
                              global VoxelRange* voxels) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = sorted_keys[i];
  if (voxel_run_first(i, key, i > 0u ? sorted_keys[i - 1u] : key)) voxels[key].begin = i;
  if (voxel_run_last(i, count, key, i + 1u < count ? sorted_keys[i + 1u] : key))
    voxels[key].end = i + 1u;
}

// Empties the voxels the previous build filled, those of its sorted keys (out_keys): what a
// build costs then follows the photons, not the grid, whose cells they do not bound.
GROUP_KERNEL void reset_voxels(global const uint* previous_keys, uint count,
                               global VoxelRange* voxels) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = previous_keys[i];
  VoxelRange empty = {0u, 0u};
  if (key != VOXEL_KEY_INVALID) voxels[key] = empty;
}
