// The paper's bitonic sort, O(n log^2 n), of (key, index) pairs padded to a power of two n.
// Stage k (k = 2, 4, ..., n) merges runs of k/2 into runs of k with steps of distance j = k/2,
// k/4, ..., 1. Steps of distance below BITONIC_TILE stay inside one work group's tile and run in
// local memory, all in one dispatch (bitonic_tile); longer ones are a dispatch each
// (bitonic_step). Pairs compare by key, then by index: the order is total, and so the same as a
// stable sort's, which is what lets the result equal the CPU reference's.
#include "common.cl"

#define BITONIC_TILE (2u * GROUP_SIZE)  // one compare-exchange per work item per step

// The lower element of the pair that work item t compares at distance j: pairs (i, i + j) with
// bit j of i clear.
uint bitonic_lower(uint t, uint j) { return 2u * t - (t & (j - 1u)); }

// Whether the pairs at i (the lower element) and i + j must be swapped in stage k: runs whose
// bit k is clear sort ascending, the others descending.
bool bitonic_swap(uint i, uint k, uint key_a, uint index_a, uint key_b, uint index_b) {
  bool a_after_b = key_a > key_b || (key_a == key_b && index_a > index_b);
  return a_after_b == ((i & k) == 0u);
}

// One step of distance j >= BITONIC_TILE in stage k: one work item per pair, n / 2 items.
GROUP_KERNEL void bitonic_step(global uint* keys, global uint* order, uint k, uint j) {
  uint a = bitonic_lower(get_global_id(0), j);
  uint b = a + j;
  uint key_a = keys[a], key_b = keys[b], index_a = order[a], index_b = order[b];
  if (bitonic_swap(a, k, key_a, index_a, key_b, index_b)) {
    keys[a] = key_b;
    keys[b] = key_a;
    order[a] = index_b;
    order[b] = index_a;
  }
}

// The steps of distance below BITONIC_TILE, in local memory: with stage == 0, every stage up to
// the tile's size (each tile sorted); else the rest of that stage after its global steps.
GROUP_KERNEL void bitonic_tile(global uint* keys, global uint* order, uint stage) {
  local uint tile_keys[BITONIC_TILE];
  local uint tile_order[BITONIC_TILE];
  uint base = get_group_id(0) * BITONIC_TILE;
  uint t = get_local_id(0);
  for (uint e = t; e < BITONIC_TILE; e += GROUP_SIZE) {
    tile_keys[e] = keys[base + e];
    tile_order[e] = order[base + e];
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  uint k_first = stage == 0u ? 2u : stage;
  uint k_last = stage == 0u ? BITONIC_TILE : stage;
  for (uint k = k_first; k <= k_last; k <<= 1u) {
    for (uint j = min(k, BITONIC_TILE) >> 1u; j > 0u; j >>= 1u) {
      uint a = bitonic_lower(t, j);
      uint b = a + j;
      uint key_a = tile_keys[a], key_b = tile_keys[b];
      uint index_a = tile_order[a], index_b = tile_order[b];
      if (bitonic_swap(base + a, k, key_a, index_a, key_b, index_b)) {
        tile_keys[a] = key_b;
        tile_keys[b] = key_a;
        tile_order[a] = index_b;
        tile_order[b] = index_a;
      }
      barrier(CLK_LOCAL_MEM_FENCE);
    }
  }
  for (uint e = t; e < BITONIC_TILE; e += GROUP_SIZE) {
    keys[base + e] = tile_keys[e];
    order[base + e] = tile_order[e];
  }
}
