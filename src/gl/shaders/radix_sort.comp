// One digit (RADIX_BITS bits from `dispatch.shift`) of the LSD radix sort of (key, index)
// pairs, in two dispatches over tiles of RADIX_TILE pairs (Satish, Harris and Garland 2009):
//   RADIX_STAGE 0: each tile's digit histogram, digit-major into scan_data[digit * tiles + tile],
//                  so that its exclusive scan (scan.comp) is each (digit, tile)'s first slot;
//   RADIX_STAGE 1: each tile sorts itself by the digit in shared memory, stably (one 1-bit split
//                  per bit), then writes every pair to its digit's slot plus its place in the
//                  tile's run of that digit: stable, so that the passes compose.
#define WITHOUT_GEOMETRY
#define USE_PAIRS
#define USE_PAIRS_OUT
#define USE_SCAN
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"
#define GROUP_SCAN_SIZE RADIX_GROUP_SIZE
#include "group_scan.glsl"

layout(local_size_x = RADIX_GROUP_SIZE) in;

uint digit_of(uint key) { return (key >> dispatch.shift) & (RADIX_DIGITS - 1u); }

#if RADIX_STAGE == 0

shared uint histogram[RADIX_DIGITS];

void main() {
  uint t = gl_LocalInvocationID.x;
  if (t < RADIX_DIGITS) histogram[t] = 0u;
  group_sync();
  uint base = gl_WorkGroupID.x * RADIX_TILE;
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint i = base + k * RADIX_GROUP_SIZE + t;
    if (i < dispatch.count) atomicAdd(histogram[digit_of(pairs[i].x)], 1u);
  }
  group_sync();
  if (t < RADIX_DIGITS) scan_data[t * gl_NumWorkGroups.x + gl_WorkGroupID.x] = histogram[t];
}

#else

shared uvec2 tile[RADIX_TILE];
shared uint digit_start[RADIX_DIGITS];

void main() {
  uint t = gl_LocalInvocationID.x;
  uint base = gl_WorkGroupID.x * RADIX_TILE;
  uint tile_count = min(RADIX_TILE, dispatch.count - base);
  // Invocation t holds the tile's pairs t * RADIX_ITEMS + k: consecutive, so that the order in
  // the tile is the input order. Past the end, pairs of all-ones keys, which sort last.
  uvec2 items[RADIX_ITEMS];
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint i = t * RADIX_ITEMS + k;
    items[k] = i < tile_count ? pairs[base + i] : uvec2(0xffffffffu);
  }
  for (uint bit = 0u; bit < RADIX_BITS; ++bit) {
    uint b = dispatch.shift + bit;
    uint zeros = 0u;
    for (uint k = 0u; k < RADIX_ITEMS; ++k) zeros += 1u - ((items[k].x >> b) & 1u);
    uint total_zeros;
    uint zeros_before = group_exclusive_scan(zeros, total_zeros);
    for (uint k = 0u; k < RADIX_ITEMS; ++k) {
      uint position = t * RADIX_ITEMS + k;
      if (((items[k].x >> b) & 1u) == 0u) {
        tile[zeros_before] = items[k];
        zeros_before++;
      } else {
        tile[total_zeros + position - zeros_before] = items[k];  // ones before = position - zeros
      }
    }
    group_sync();
    for (uint k = 0u; k < RADIX_ITEMS; ++k) items[k] = tile[t * RADIX_ITEMS + k];
    group_sync();
  }
  // The tile is sorted by digit; each digit's run starts where the digit changes.
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint position = t * RADIX_ITEMS + k;
    uint d = digit_of(items[k].x);
    if (position == 0u || digit_of(tile[position - 1u].x) != d) digit_start[d] = position;
  }
  group_sync();
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint position = t * RADIX_ITEMS + k;
    if (position >= tile_count) continue;  // the padding, all at the end of the tile
    uint d = digit_of(items[k].x);
    uint slot = scan_data[d * gl_NumWorkGroups.x + gl_WorkGroupID.x] + position - digit_start[d];
    pairs_out[slot] = items[k];
  }
}

#endif
