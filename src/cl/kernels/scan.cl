// Exclusive prefix sum of a uint array in place, for arrays of any length: each work group scans
// a block of SCAN_BLOCK elements and writes the block's total; the host scans the totals the same
// way (recursively) and adds each block's offset back.
#include "common.cl"

#define SCAN_BLOCK (GROUP_SIZE * SCAN_ITEMS)

GROUP_KERNEL void scan_blocks(global uint* data, uint count, global uint* block_sums) {
  local uint scratch[GROUP_SIZE];
  // Each item takes SCAN_ITEMS consecutive elements: items in element order, so one group scan of
  // the items' sums gives every element's prefix.
  uint first = get_group_id(0) * SCAN_BLOCK + get_local_id(0) * SCAN_ITEMS;
  uint values[SCAN_ITEMS];
  uint sum = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    values[k] = first + k < count ? data[first + k] : 0u;
    sum += values[k];
  }
  uint total;
  uint running = group_exclusive_scan(sum, scratch, &total);
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    if (first + k < count) data[first + k] = running;
    running += values[k];
  }
  if (get_local_id(0) == 0u) block_sums[get_group_id(0)] = total;
}

GROUP_KERNEL void add_block_offsets(global uint* data, uint count,
                                    global const uint* block_offsets) {
  uint i = get_global_id(0);
  if (i < count) data[i] += block_offsets[i / SCAN_BLOCK];
}
