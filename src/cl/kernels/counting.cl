// Counting sort by voxel, where the work follows the photons, not the grid: the voxels are
// grouped in buckets of SCAN_BLOCK consecutive cells, and only the buckets photons fall in (the
// "touched" list the histogram builds) are summed, scanned and written. The cell counts are
// cleared as they are read, so they are zero again for the next build; the voxel array's cells
// outside the touched buckets are left as they are (reset_voxels empties the previous build's).
//
// The histogram's atomics rank the photons of a voxel in arrival order, which changes from run
// to run. The scatter is made stable afterwards (order_runs): each photon's place in its voxel's
// run is the number of photons of that run with a smaller index, which costs the run's length
// per photon, the sum of the squared runs in all. Invalid photons, often most of the map, are
// placed by a prefix sum over them instead (stable at no such cost).
#include "common.cl"

#define BUCKET_CELLS (GROUP_SIZE * SCAN_ITEMS)  // = scan.cl's SCAN_BLOCK, the engine's kScanBlock

// cell_counts (zero before) gets each voxel's photons; ranks[i] is the photon's arrival rank in
// its voxel, and invalid_before[i] is 1 for an invalid photon, to be scanned into the invalid
// photons' places. The first photon of a voxel puts its bucket on the touched list, once
// (bucket_marks, zero before: cleared for every build, a word per bucket).
GROUP_KERNEL void count_cells(global const uint* keys, uint count, uint cell_count,
                              global uint* cell_counts, global uint* ranks,
                              global uint* invalid_before, global uint* bucket_marks,
                              global uint* touched, global uint* touched_count) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = keys[i];
  bool valid = key != cell_count;
  uint rank = 0u;
  if (valid) {
    rank = atomic_inc(&cell_counts[key]);
    if (rank == 0u) {
      uint bucket = key / BUCKET_CELLS;
      if (atomic_xchg(&bucket_marks[bucket], 1u) == 0u) touched[atomic_inc(touched_count)] = bucket;
    }
  }
  ranks[i] = rank;
  invalid_before[i] = valid ? 0u : 1u;
}

// This work item's SCAN_ITEMS cells of `bucket`, their counts, and their sum's exclusive prefix
// over the group; *total gets the bucket's photons.
uint bucket_prefix(global const uint* cell_counts, uint cell_count, uint bucket, local uint* scratch,
                   uint* counts, uint* total) {
  uint first = bucket * BUCKET_CELLS + get_local_id(0) * SCAN_ITEMS;
  uint sum = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    counts[k] = first + k < cell_count ? cell_counts[first + k] : 0u;
    sum += counts[k];
  }
  return group_exclusive_scan(sum, scratch, total);
}

// bucket_sums[b] = the photons of each touched bucket b (the others stay zero), for the scan of
// the buckets' starts. The groups stride over the touched list.
GROUP_KERNEL void sum_buckets(global const uint* cell_counts, uint cell_count,
                              global const uint* touched, global const uint* touched_count,
                              global uint* bucket_sums) {
  local uint scratch[GROUP_SIZE];
  uint touched_total = *touched_count;
  for (uint t = get_group_id(0); t < touched_total; t += get_num_groups(0)) {
    uint bucket = touched[t];
    uint counts[SCAN_ITEMS], total;
    bucket_prefix(cell_counts, cell_count, bucket, scratch, counts, &total);
    if (get_local_id(0) == 0u) bucket_sums[bucket] = total;
  }
}

// The voxel array in each touched bucket from its start (bucket_starts, the scanned sums) and the
// scan of its cell counts: [begin, end) where a voxel holds photons. The counts are cleared for
// the next build.
GROUP_KERNEL void write_ranges(global uint* cell_counts, uint cell_count,
                               global const uint* touched, global const uint* touched_count,
                               global const uint* bucket_starts, global VoxelRange* voxels) {
  local uint scratch[GROUP_SIZE];
  uint touched_total = *touched_count;
  for (uint t = get_group_id(0); t < touched_total; t += get_num_groups(0)) {
    uint bucket = touched[t];
    uint counts[SCAN_ITEMS], total;
    uint next = bucket_starts[bucket] +
                bucket_prefix(cell_counts, cell_count, bucket, scratch, counts, &total);
    uint first = bucket * BUCKET_CELLS + get_local_id(0) * SCAN_ITEMS;
    for (uint k = 0u; k < SCAN_ITEMS; ++k) {
      if (counts[k] == 0u) continue;
      VoxelRange range = {next, next + counts[k]};
      voxels[first + k] = range;
      cell_counts[first + k] = 0u;
      next += counts[k];
    }
  }
}

// Every photon to its run: valid ones in arrival order (arrival_order, fixed by order_runs),
// invalid ones after all valid photons (bucket_starts[bucket_count], the valid total) in their
// own order.
GROUP_KERNEL void scatter_cells(global const uint* keys, uint count, uint cell_count,
                                global const VoxelRange* voxels,
                                global const uint* bucket_starts, uint bucket_count,
                                global const uint* ranks,
                                global const uint* invalid_before, global uint* sorted_keys,
                                global uint* arrival_order, global uint* order) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = keys[i];
  if (key != cell_count) {
    uint place = voxels[key].begin + ranks[i];
    arrival_order[place] = i;
    sorted_keys[place] = key;
  } else {
    uint place = bucket_starts[bucket_count] + invalid_before[i];
    order[place] = i;
    sorted_keys[place] = key;
  }
}

// The valid photons' places in input order within their runs, as a stable sort leaves them.
GROUP_KERNEL void order_runs(global const uint* sorted_keys, global const uint* arrival_order,
                             uint count, uint cell_count, global const VoxelRange* voxels,
                             global uint* order) {
  uint p = get_global_id(0);
  if (p >= count) return;
  uint key = sorted_keys[p];
  if (key == cell_count) return;
  uint begin = voxels[key].begin, end = voxels[key].end;
  uint index = arrival_order[p];
  uint before = 0u;
  for (uint q = begin; q < end; ++q) before += arrival_order[q] < index ? 1u : 0u;
  order[begin + before] = index;
}
