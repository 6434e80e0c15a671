// Pass 4's deferred gather, the heavy part: one work group for each pixel gather.comp listed,
// each of its gathers shared by the group's SHARED_GATHER_SIZE invocations (invocation i takes
// photons i, i + SIZE, ... of each run) and summed in shared memory. Compiled twice: the narrow
// groups (SHARED_GATHER_NARROW invocations, a warp on NVIDIA) for the list's pixels, and with
// WIDE_GATHER the wide groups (SHARED_GATHER_WIDE) for the wide list's. (Not persistent groups
// that fetch pixel after pixel: llvmpipe ends any invocation's loops after 65,535 iterations in
// all.)
#define WITHOUT_GEOMETRY
#include "bindings.glsl"
#include "group_sync.glsl"
#include "layout.h"
#include "shared/gather.h"

#ifdef WIDE_GATHER
#define SHARED_GATHER_SIZE SHARED_GATHER_WIDE
#else
#define SHARED_GATHER_SIZE SHARED_GATHER_NARROW
#endif
layout(local_size_x = SHARED_GATHER_SIZE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform image2D image;
#include "gather_points.glsl"
layout(std430, binding = BINDING_SHARED_GATHERS) buffer SharedGatherBlock {
  SharedGathersHeader shared_header;
  uint shared_pixels[];
};

shared vec3 partial[SHARED_GATHER_SIZE];

void main() {
  uint lane = gl_LocalInvocationID.x;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  float normalization = kernel_normalization(FRAME.gather_kernel, FRAME.eps);
#ifdef WIDE_GATHER
  uint index = shared_pixels[2u * pixels + gl_WorkGroupID.x];  // the third list (layout.h)
#else
  uint index = shared_pixels[gl_WorkGroupID.x];
#endif
  uint n = gather_counts[index];
  uint planes = shared_header.planes;  // where the pixel's points are (render.comp)
  vec3 total = vec3(0.0f);
  uint point_at = index;  // point 0, in plane 0
  for (uint j = 0u; j < n; ++j) {
    GatherPoint point = gather_points[point_at];
    point_at = next_gather_point(j, index, pixels, planes, point);
    GatherRuns runs = gather_runs(point.position);
    vec3 sum = vec3(0.0f);
    for (uint r = 0u; r < GATHER_RUNS; ++r) {
      RunColumn column = run_column(runs, r);
      for (uint i = runs.begin[r] + lane; i < runs.end[r]; i += SHARED_GATHER_SIZE)
        sum += run_photon_contribution(i, column, point.position);
    }
    partial[lane] = sum;
    group_sync();
    for (uint half_size = SHARED_GATHER_SIZE / 2u; half_size > 0u; half_size /= 2u) {
      if (lane < half_size) partial[lane] += partial[lane + half_size];
      group_sync();
    }
    if (lane == 0u) total += point.weight * (partial[0] * normalization);
    group_sync();  // partial[0] is read before the next gather writes it
  }
  if (lane == 0u) {
    ivec2 at = ivec2(int(index % FRAME.image_size.x), int(index / FRAME.image_size.x));
    imageStore(image, at, imageLoad(image, at) + vec4(total, 0.0f));
  }
}
