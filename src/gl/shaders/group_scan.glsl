// Prefix sums over the invocations of one work group, in shared memory (Hillis-Steele: log2(n)
// steps). Every invocation of the group must call these, in uniform control flow.
#ifndef CAUSTICS_GL_GROUP_SCAN_GLSL
#define CAUSTICS_GL_GROUP_SCAN_GLSL

#include "group_sync.glsl"

#ifndef GROUP_SCAN_SIZE
#define GROUP_SCAN_SIZE 256u  // the including shader's local_size_x
#endif

shared uint group_scan_shared[GROUP_SCAN_SIZE];


// Sum of `value` over the invocations before this one; `total` = over all of them.
uint group_exclusive_scan(uint value, out uint total) {
  uint t = gl_LocalInvocationID.x;
  group_scan_shared[t] = value;
  group_sync();
  for (uint offset = 1u; offset < GROUP_SCAN_SIZE; offset <<= 1u) {
    uint add = t >= offset ? group_scan_shared[t - offset] : 0u;
    group_sync();
    group_scan_shared[t] += add;
    group_sync();
  }
  uint inclusive = group_scan_shared[t];
  total = group_scan_shared[GROUP_SCAN_SIZE - 1u];
  group_sync();  // the next call may overwrite the array
  return inclusive - value;
}

#endif  // CAUSTICS_GL_GROUP_SCAN_GLSL
