// Exclusive prefix sum of the first `dispatch.count` elements of scan_data, in place, in three
// dispatches (reduce, then scan, the classic GPU scan that needs no inter-group
// synchronisation):
//   SCAN_STAGE 0: each group sums its block of SCAN_BLOCK elements into scan_blocks[group];
//   SCAN_STAGE 1: one group scans the block sums in place (scan_data bound to them, count =
//                 the blocks, in chunks), and writes their total right after them;
//   SCAN_STAGE 2: each group scans its block, starting from its block's offset.
#define WITHOUT_GEOMETRY
#define USE_SCAN
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"
#define GROUP_SCAN_SIZE SCAN_GROUP_SIZE
#include "group_scan.glsl"

layout(local_size_x = SCAN_GROUP_SIZE) in;

// Scans the chunk of SCAN_BLOCK elements from `base`, adding `offset`; returns the chunk's sum.
// Each invocation owns SCAN_ITEMS consecutive elements.
uint scan_chunk(uint base, uint offset) {
  uint first = base + gl_LocalInvocationID.x * SCAN_ITEMS;
  uint items[SCAN_ITEMS];
  uint sum = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    items[k] = first + k < dispatch.count ? scan_data[first + k] : 0u;
    sum += items[k];
  }
  uint total;
  uint running = offset + group_exclusive_scan(sum, total);
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    if (first + k < dispatch.count) scan_data[first + k] = running;
    running += items[k];
  }
  return total;
}

void main() {
#if SCAN_STAGE == 0
  uint first = gl_WorkGroupID.x * SCAN_BLOCK + gl_LocalInvocationID.x * SCAN_ITEMS;
  uint sum = 0u;
  for (uint k = 0u; k < SCAN_ITEMS; ++k) {
    if (first + k < dispatch.count) sum += scan_data[first + k];
  }
  uint total;
  group_exclusive_scan(sum, total);
  if (gl_LocalInvocationID.x == 0u) scan_blocks[gl_WorkGroupID.x] = total;
#elif SCAN_STAGE == 1
  uint carry = 0u;
  for (uint base = 0u; base < dispatch.count; base += SCAN_BLOCK) {
    carry += scan_chunk(base, carry);
  }
  if (gl_LocalInvocationID.x == 0u) scan_data[dispatch.count] = carry;
#else
  scan_chunk(gl_WorkGroupID.x * SCAN_BLOCK, scan_blocks[gl_WorkGroupID.x]);
#endif
}
