// LSD radix sort of (key, index) pairs, RADIX_BITS of the key per pass (the paper's "better
// choice", O(n) per pass). Each pass: radix_count (digits per tile), an exclusive scan of those
// counts in digit-major order (scan.cl), radix_scatter. Stable, so the passes compose and the
// result is the CPU reference's order exactly.
#include "common.cl"

#define RADIX_DIGITS (1u << RADIX_BITS)
#define RADIX_TILE (GROUP_SIZE * RADIX_ITEMS)  // keys one work group ranks

// Counts the digits of this item's RADIX_ITEMS consecutive keys into its column of `table`
// (table[digit * GROUP_SIZE + item]) and returns them in `digits` (RADIX_DIGITS past the end of
// the keys). Items hold consecutive keys, so the table read in digit-major order lists the
// tile's keys by digit and, within a digit, in their order: what makes the sort stable.
void count_tile_digits(global const uint* keys, uint count, uint shift, local uint* table,
                       uint* digits) {
  uint item = get_local_id(0);
  for (uint d = 0u; d < RADIX_DIGITS; ++d) table[d * GROUP_SIZE + item] = 0u;
  uint first = get_group_id(0) * RADIX_TILE + item * RADIX_ITEMS;
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    digits[k] = RADIX_DIGITS;
    if (first + k < count) {
      digits[k] = (keys[first + k] >> shift) & (RADIX_DIGITS - 1u);
      table[digits[k] * GROUP_SIZE + item] += 1u;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
}

// tile_counts[digit * tiles + tile]: keys of each digit in each tile. Scanned in this order, the
// entry becomes the place of the tile's first key of that digit in the pass's output.
GROUP_KERNEL void radix_count(global const uint* keys, uint count, uint shift,
                              global uint* tile_counts) {
  local uint table[RADIX_DIGITS * GROUP_SIZE];
  uint digits[RADIX_ITEMS];
  count_tile_digits(keys, count, shift, table, digits);
  uint d = get_local_id(0);
  if (d < RADIX_DIGITS) {  // a digit's row: faster here than the scatter's whole-table scan
    uint sum = 0u;
    for (uint item = 0u; item < GROUP_SIZE; ++item) sum += table[d * GROUP_SIZE + item];
    tile_counts[d * get_num_groups(0) + get_group_id(0)] = sum;
  }
}

GROUP_KERNEL void radix_scatter(global const uint* keys, global const uint* values, uint count,
                                uint shift, global const uint* tile_offsets,
                                global uint* keys_out, global uint* values_out) {
  local uint table[RADIX_DIGITS * GROUP_SIZE];
  local uint scratch[GROUP_SIZE];
  uint digits[RADIX_ITEMS];
  count_tile_digits(keys, count, shift, table, digits);

  // Exclusive scan of the table in digit-major order (each item sums RADIX_DIGITS consecutive
  // entries, then one group scan): table[d * GROUP_SIZE + item] becomes the number of the tile's
  // keys with a smaller digit, or with digit d in an earlier item.
  uint item = get_local_id(0);
  local uint* mine = table + item * RADIX_DIGITS;
  uint sum = 0u;
  for (uint e = 0u; e < RADIX_DIGITS; ++e) sum += mine[e];
  uint total;
  uint running = group_exclusive_scan(sum, scratch, &total);
  for (uint e = 0u; e < RADIX_DIGITS; ++e) {
    uint c = mine[e];
    mine[e] = running;
    running += c;
  }
  barrier(CLK_LOCAL_MEM_FENCE);

  uint first = get_group_id(0) * RADIX_TILE + item * RADIX_ITEMS;
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint d = digits[k];
    if (d == RADIX_DIGITS) continue;
    uint earlier = 0u;  // keys of the same digit before this one in this item
    for (uint j = 0u; j < k; ++j) earlier += digits[j] == d ? 1u : 0u;
    uint rank = table[d * GROUP_SIZE + item] - table[d * GROUP_SIZE] + earlier;
    uint dst = tile_offsets[d * get_num_groups(0) + get_group_id(0)] + rank;
    keys_out[dst] = keys[first + k];
    values_out[dst] = values[first + k];
  }
}
