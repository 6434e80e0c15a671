// The voxel grid of passes 2-4: cubic voxels of side `cell` (the gather radius eps, or more)
// over a box, and how that box is chosen.
#ifndef CAUSTICS_SHARED_VOXEL_H
#define CAUSTICS_SHARED_VOXEL_H

#include "hash.h"
#include "types.h"

CAUSTICS_BEGIN

// Formula (4): integer voxel coordinates of point p (may fall outside the grid).
INLINE_ALWAYS ivec3 voxel_coords(vec3 p, vec3 origin, float cell) {
  // Clamped (beyond the grid either way) before the conversion, which has no value out of range.
  return ivec3(clamp(floor((p - origin) / cell), -1.0f, 2147483520.0f));
}

// The hashed grid (FRAME_HASHED_GRID, GRID_HASHED): cells of side eps over all space, from the
// frame's origin, each a slot of a table whose size follows the photon count (a power of two),
// so that its memory does not grow as the gather radius shrinks. A cell's slot is
//   (hash(x, y) + z) mod table
// so that the three cells (x, y, z-1..z+1) are three consecutive slots, as in the dense grid,
// and a gather still reads 9 runs. Cells that share a slot are told apart by the gather
// (gather.h: each photon counts only in the run of its own (x, y)). The table has at least 64
// slots (a column's three never wrap twice). Coordinates beyond +-2^30
// cells are clamped: such a far photon still sorts, its neighbourhood is never asked for.
INLINE ivec3 hashed_voxel_coords(vec3 p, vec3 origin, float cell) {
  return ivec3(clamp(floor((p - origin) / cell), -1073741824.0f, 1073741824.0f));
}
INLINE uint hashed_row_slot(int x, int y, uint table) {
  return hash2_u32(uint(x), uint(y)) & (table - 1u);
}
INLINE uint hashed_voxel_key(ivec3 v, uint table) {
  return (hashed_row_slot(v.x, v.y, table) + uint(v.z)) & (table - 1u);
}

INLINE bool voxel_in_grid(ivec3 v, uvec3 dims) {
  return v.x >= 0 && v.y >= 0 && v.z >= 0 && uint(v.x) < dims.x && uint(v.y) < dims.y &&
         uint(v.z) < dims.z;
}

// Linear index that orders voxels lexicographically by (x, y, z): z varies fastest, so the
// three voxels (x, y, z-1..z+1) are consecutive keys and their photons one contiguous run.
INLINE uint voxel_index(uvec3 v, uvec3 dims) { return (v.x * dims.y + v.y) * dims.z + v.z; }

// Sort key of a photon: its voxel's index (a hashed grid: its slot), or VOXEL_KEY_INVALID for an
// invalid photon or one outside the grid (those sort to the end of the map).
INLINE uint photon_voxel_key(vec3 position, uint flags, vec3 origin, float cell, uvec3 dims,
                             bool hashed) {
  if ((flags & PHOTON_VALID) == 0u) return VOXEL_KEY_INVALID;
  if (hashed) return hashed_voxel_key(hashed_voxel_coords(position, origin, cell), dims.x);
  ivec3 v = voxel_coords(position, origin, cell);
  if (!voxel_in_grid(v, dims)) return VOXEL_KEY_INVALID;
  return voxel_index(uvec3(v), dims);
}

// Pass 3: element i of the sorted keys starts its voxel's run where the previous key differs
// (it writes begin = i), and ends it where the next one does (it writes end = i + 1). Each voxel
// has exactly one of each, so the parallel writes never collide.
INLINE bool voxel_run_first(uint i, uint key, uint prev_key) {
  return key != VOXEL_KEY_INVALID && (i == 0u || prev_key != key);
}
INLINE bool voxel_run_last(uint i, uint count, uint key, uint next_key) {
  return key != VOXEL_KEY_INVALID && (i + 1u == count || next_key != key);
}

// The occupancy of the dense grid by blocks of 4 x 4 x 4 voxels, one bit a block (the CPU
// reference's pass 4 reads it before the voxel array: more than half of its gathers find no
// photon, and their nine reads of the voxel array missed the cache; a 251^3 grid's blocks fit
// in 32 KB). Bit b of word b / 32 is the block of index b, numbered as voxel_index numbers
// voxels. A gather's box spans at most 3 voxels an axis (gather_cell_span), 2 blocks.
CONST uint VOXEL_BLOCK_SHIFT = 2u;
INLINE uvec3 voxel_block_dims(uvec3 dims) {
  return (dims + ((1u << VOXEL_BLOCK_SHIFT) - 1u)) >> VOXEL_BLOCK_SHIFT;
}
INLINE uint voxel_block_of_key(uint key, uvec3 dims) {
  uint z = key % dims.z;
  uint y = (key / dims.z) % dims.y;
  uint x = key / dims.z / dims.y;
  uvec3 blocks = voxel_block_dims(dims);
  return ((x >> VOXEL_BLOCK_SHIFT) * blocks.y + (y >> VOXEL_BLOCK_SHIFT)) * blocks.z +
         (z >> VOXEL_BLOCK_SHIFT);
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_VOXEL_H
