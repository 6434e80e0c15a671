// Test kernel (tests/gl_intersect_test.cpp): the shared intersect_scene() on a list of rays.
#include "bindings.glsl"
#include "dispatch.glsl"
#include "shared/intersect.h"

layout(local_size_x = 64) in;

struct RayResult {
  Hit hit;
  uint found;
  uint pad0;
  uint pad1;
  uint pad2;
};

layout(std430, binding = 10) readonly buffer RayBlock { Ray rays[]; };
layout(std430, binding = 11) writeonly buffer ResultBlock { RayResult results[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= dispatch.count) return;
  Hit hit;
  bool found = intersect_scene(SCENE rays[i], hit);
  results[i].hit = hit;
  results[i].found = found ? 1u : 0u;
}
