// Pass 4's deferred gather (render.comp's DEFERRED_GATHER): one invocation per pixel adds the
// caustic of the diffuse points its ray tree recorded to the image. A pixel one of whose gathers
// would visit more than dispatch.shared_visits photons is left to gather_shared.comp, where a
// work group shares each gather: one invocation walking 100,000 photons (a focused caustic)
// would hold its whole tile, and the pass, for as long. (Where the list of such pixels is full,
// at the device's limit on work groups, the pixel's gathers are made here after all.)
#define WITHOUT_GEOMETRY
#include "bindings.glsl"
#include "dispatch.glsl"
#include "layout.h"
#include "shared/gather.h"

layout(local_size_x = RENDER_TILE, local_size_y = RENDER_TILE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform image2D image;
#include "gather_points.glsl"
layout(std430, binding = BINDING_SHARED_GATHERS) buffer SharedGatherBlock {
  SharedGathersHeader shared_header;
  uint shared_pixels[];
};

// Lists the pixel for gather_shared.comp; false where the list is full.
bool list_shared(uint index) {
  uint place = atomicAdd(shared_header.wanted, 1u);
  if (place >= dispatch.count) return false;
  shared_pixels[place] = index;
  atomicMax(shared_header.groups_x, place + 1u);  // the places taken are 0 .. groups_x - 1
  return true;
}

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= FRAME.image_size.x || pixel.y >= FRAME.image_size.y) return;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint index = pixel.y * FRAME.image_size.x + pixel.x;
  uint n = gather_counts[index];
  if (n == 0u) return;
  vec3 sum = vec3(0.0f);
  uint point_at = index;  // point 0, in plane 0
  for (uint j = 0u; j < n; ++j) {
    GatherPoint point = gather_points[point_at];
    point_at = next_gather_point(j, index, pixels, point);
    GatherRuns runs = gather_runs(point.position);
    if (gather_visits(runs) > dispatch.shared_visits && list_shared(index))
      return;  // all of this pixel's gathers are made there
    sum += point.weight * caustic_irradiance_of(runs, point.position);
  }
  ivec2 at = ivec2(pixel);
  imageStore(image, at, imageLoad(image, at) + vec4(sum, 0.0f));
}
