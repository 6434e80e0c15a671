// Animated geometry, step 2: the BVH refitted to the moved vertices, one level of the refit
// order per dispatch (core/bvh.h's BvhLevels): first every leaf from its primitives' boxes,
// then the interior nodes deepest first, each from its two children, done a dispatch before.
#define GEOMETRY_ACCESS
#include "bindings.glsl"
#include "dispatch.glsl"
#include "shared/intersect.h"

layout(local_size_x = 256) in;

layout(std430, binding = BINDING_REFIT_ORDER) readonly buffer RefitBlock { uint refit_order[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= dispatch.count) return;
  uint index = refit_order[dispatch.first + i];
  BvhNode node = NODE(index);
  vec3 lo = vec3(T_INFINITY);
  vec3 hi = vec3(-T_INFINITY);
  if (node.count > 0u) {
    for (uint p = node.first; p < node.first + node.count; ++p) {
      vec3 a;
      vec3 b;
      primitive_bounds(SCENE p, a, b);
      lo = min(lo, a);
      hi = max(hi, b);
    }
  } else {
    BvhNode left = NODE(index + 1u);
    BvhNode right = NODE(node.first);
    lo = min(left.lo, right.lo);
    hi = max(left.hi, right.hi);
  }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
}
