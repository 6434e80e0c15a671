// Counting sort by voxel: a histogram of the keys over the cells, its exclusive prefix sum (the
// cells' starts, which are the voxel array's ranges directly, so no fill pass), and a scatter.
//
// The histogram's atomics rank the photons of a voxel in arrival order, which changes from run
// to run. The scatter is made stable afterwards (order_runs): each photon's place in its voxel's
// run is the number of photons of that run with a smaller index, which costs the run's length
// per photon, the sum of the squared runs in all. Invalid photons, often most of the map, are
// placed by a prefix sum over them instead (stable at no such cost).
#include "common.cl"

// cell_counts (cell_count + 1 entries, zero before) gets each voxel's photons; ranks[i] is the
// photon's arrival rank in its voxel, and invalid_before[i] is 1 for an invalid photon, to be
// scanned into the invalid photons' places.
GROUP_KERNEL void count_cells(global const uint* keys, uint count, uint cell_count,
                              global uint* cell_counts, global uint* ranks,
                              global uint* invalid_before) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = keys[i];
  bool valid = key != cell_count;
  ranks[i] = valid ? atomic_inc(&cell_counts[key]) : 0u;
  invalid_before[i] = valid ? 0u : 1u;
}

// The voxel array from the scanned counts: cell c holds [starts[c], starts[c + 1]), or zero
// (empty, as a zeroed array is) when no photon fell in it.
GROUP_KERNEL void write_ranges(global const uint* cell_starts, uint cell_count,
                               global VoxelRangeData* voxels) {
  uint c = get_global_id(0);
  if (c >= cell_count) return;
  uint begin = cell_starts[c], end = cell_starts[c + 1u];
  VoxelRangeData range = {begin < end ? begin : 0u, begin < end ? end : 0u};
  voxels[c] = range;
}

// Every photon to its run: valid ones in arrival order (arrival_order, fixed by order_runs),
// invalid ones after all valid photons (cell_starts[cell_count]) in their own order.
GROUP_KERNEL void scatter_cells(global const uint* keys, uint count, uint cell_count,
                                global const uint* cell_starts, global const uint* ranks,
                                global const uint* invalid_before, global uint* sorted_keys,
                                global uint* arrival_order, global uint* order) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = keys[i];
  if (key != cell_count) {
    uint place = cell_starts[key] + ranks[i];
    arrival_order[place] = i;
    sorted_keys[place] = key;
  } else {
    uint place = cell_starts[cell_count] + invalid_before[i];
    order[place] = i;
    sorted_keys[place] = key;
  }
}

// The valid photons' places in input order within their runs, as a stable sort leaves them.
GROUP_KERNEL void order_runs(global const uint* sorted_keys, global const uint* arrival_order,
                             uint count, uint cell_count, global const uint* cell_starts,
                             global uint* order) {
  uint p = get_global_id(0);
  if (p >= count) return;
  uint key = sorted_keys[p];
  if (key == cell_count) return;
  uint begin = cell_starts[key], end = cell_starts[key + 1u];
  uint index = arrival_order[p];
  uint before = 0u;
  for (uint q = begin; q < end; ++q) before += arrival_order[q] < index ? 1u : 0u;
  order[begin + before] = index;
}
