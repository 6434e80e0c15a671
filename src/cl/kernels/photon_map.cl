// The photon map in and out of pass 2: the keys to sort by, and the map gathered in sorted order.
#include "common.cl"

// Each photon's sort key (formula 4) and its index, the payload every sort permutes. Entries from
// `count` to `padded_count` (the bitonic sort's power of two) get the invalid key: with their
// indices, all above the real ones, they sort after every photon.
GROUP_KERNEL void photon_keys(global const Photon* photons, uint count, uint padded_count,
                              float4 grid_origin, float cell, uint4 grid_dims, uint cell_count,
                              global uint* keys, global uint* order) {
  uint i = get_global_id(0);
  if (i >= padded_count) return;
  keys[i] = i < count ? photon_sort_key(&photons[i], grid_origin, cell, grid_dims, cell_count)
                      : cell_count;
  order[i] = i;
}

// The map in gather order: the photon and its key (VOXEL_KEY_INVALID again for the invalid ones)
// at each sorted place, and the count of valid photons, which is where the invalid ones start
// (written by the last valid photon, or by the first if none is; 0 left in place if count is 0).
GROUP_KERNEL void gather_sorted(global const Photon* photons, global const uint* sorted_keys,
                                global const uint* order, uint count, uint cell_count,
                                global Photon* sorted_photons, global uint* out_keys,
                                global uint* valid_count) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint key = sorted_keys[i];
  bool valid = key != cell_count;
  sorted_photons[i] = photons[order[i]];
  out_keys[i] = valid ? key : VOXEL_KEY_INVALID;
  bool next_valid = i + 1u < count && sorted_keys[i + 1u] != cell_count;
  if (valid && !next_valid) *valid_count = i + 1u;
  if (i == 0u && !valid) *valid_count = 0u;
}
