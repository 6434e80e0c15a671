// Bitonic sort of (key, index) pairs, the sort the paper ran (O(n log^2 n)), over a power-of-two
// count; ties in the key are broken by the index, so the result equals a stable sort's. The
// compare-exchange steps (k, j): element i pairs with i ^ j, ascending where (i & k) == 0.
//   BITONIC_STAGE 0: each tile of BITONIC_TILE pairs sorts itself in shared memory (all k up
//                    to the tile size);
//   BITONIC_STAGE 1: one step (k, j) with j >= BITONIC_TILE, in global memory;
//   BITONIC_STAGE 2: the steps j < BITONIC_TILE of one k, in shared memory.
#define WITHOUT_GEOMETRY
#define USE_PAIRS
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"

layout(local_size_x = BITONIC_GROUP_SIZE) in;

bool pair_greater(uvec2 a, uvec2 b) { return a.x > b.x || (a.x == b.x && a.y > b.y); }

// Invocation t's pair for distance `dist`: (lower index, its partner).
uint lower_index(uint t, uint dist) { return 2u * dist * (t / dist) + t % dist; }

#if BITONIC_STAGE == 1

void main() {
  uint lo = lower_index(gl_GlobalInvocationID.x, dispatch.j);
  uint hi = lo + dispatch.j;
  uvec2 a = pairs[lo];
  uvec2 b = pairs[hi];
  bool ascending = (lo & dispatch.k) == 0u;
  if (pair_greater(a, b) == ascending) {
    pairs[lo] = b;
    pairs[hi] = a;
  }
}

#else

shared uvec2 tile[BITONIC_TILE];

void compare_exchange_local(uint size, uint dist) {
  uint t = gl_LocalInvocationID.x;
  uint lo = lower_index(t, dist);
  uint hi = lo + dist;
  uint global_lo = gl_WorkGroupID.x * BITONIC_TILE + lo;
  uvec2 a = tile[lo];
  uvec2 b = tile[hi];
  bool ascending = (global_lo & size) == 0u;
  if (pair_greater(a, b) == ascending) {
    tile[lo] = b;
    tile[hi] = a;
  }
  memoryBarrierShared();
  barrier();
}

void main() {
  uint t = gl_LocalInvocationID.x;
  uint base = gl_WorkGroupID.x * BITONIC_TILE;
  tile[t] = pairs[base + t];
  tile[t + BITONIC_GROUP_SIZE] = pairs[base + t + BITONIC_GROUP_SIZE];
  memoryBarrierShared();
  barrier();
#if BITONIC_STAGE == 0
  for (uint size = 2u; size <= BITONIC_TILE; size <<= 1u) {
    for (uint dist = size >> 1u; dist > 0u; dist >>= 1u) compare_exchange_local(size, dist);
  }
#else
  for (uint dist = BITONIC_TILE >> 1u; dist > 0u; dist >>= 1u) {
    compare_exchange_local(dispatch.k, dist);
  }
#endif
  pairs[base + t] = tile[t];
  pairs[base + t + BITONIC_GROUP_SIZE] = tile[t + BITONIC_GROUP_SIZE];
}

#endif
