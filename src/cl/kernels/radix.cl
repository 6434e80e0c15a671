// LSD radix sort of (key, index) pairs, RADIX_BITS of the key per pass (the paper's "better
// choice", O(n) per pass). Each pass: radix_count (digits per tile), an exclusive scan of those
// counts in digit-major order (scan.cl), radix_scatter. Stable, so the passes compose and the
// result is the CPU reference's order exactly.
#include "common.cl"

#define RADIX_DIGITS (1u << RADIX_BITS)
#define RADIX_TILE (GROUP_SIZE * RADIX_ITEMS)  // keys one work group ranks

// Ranks the work group's tile of keys by digit. Each item takes RADIX_ITEMS consecutive keys and
// counts their digits into its column of `table` (table[digit * GROUP_SIZE + item]); an
// exclusive scan of the table in digit-major order then leaves, at that entry, the number of the
// tile's keys with a smaller digit, or with the same digit in an earlier item. Items hold the
// keys in order, so ranks taken from it are stable. `digits` gets this item's digits
// (RADIX_DIGITS past the end of the keys); the return value is the tile's key count.
uint rank_tile_digits(global const uint* keys, uint count, uint shift, local uint* table,
                      local uint* scratch, uint* digits) {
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
  // The scan: each item sums RADIX_DIGITS consecutive entries, one group scan of those sums.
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
  return total;
}

// tile_counts[digit * tiles + tile]: keys of each digit in each tile. Scanned in this order, the
// entry becomes the place of the tile's first key of that digit in the pass's output.
GROUP_KERNEL void radix_count(global const uint* keys, uint count, uint shift,
                              global uint* tile_counts) {
  local uint table[RADIX_DIGITS * GROUP_SIZE];
  local uint scratch[GROUP_SIZE];
  uint digits[RADIX_ITEMS];
  uint total = rank_tile_digits(keys, count, shift, table, scratch, digits);
  uint d = get_local_id(0);
  if (d < RADIX_DIGITS) {
    uint next = d + 1u < RADIX_DIGITS ? table[(d + 1u) * GROUP_SIZE] : total;
    tile_counts[d * get_num_groups(0) + get_group_id(0)] = next - table[d * GROUP_SIZE];
  }
}

GROUP_KERNEL void radix_scatter(global const uint* keys, global const uint* values, uint count,
                                uint shift, global const uint* tile_offsets,
                                global uint* keys_out, global uint* values_out) {
  local uint table[RADIX_DIGITS * GROUP_SIZE];
  local uint scratch[GROUP_SIZE];
  uint digits[RADIX_ITEMS];
  rank_tile_digits(keys, count, shift, table, scratch, digits);
  uint item = get_local_id(0);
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
