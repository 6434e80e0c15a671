// Pass 4's deferred gather (render.comp's DEFERRED_GATHER): adds the caustic of the diffuse
// points pass 4's ray trees recorded to the image, one invocation per pixel, an 8 x 8 tile of
// pixels per work group. A pixel one of whose gathers would visit more than
// dispatch.shared_visits photons is left to gather_shared.comp, where a work group shares each
// gather: one invocation walking 100,000 photons (a focused caustic) would hold its whole tile,
// and the pass, for as long, and one walking a few hundred holds its warp. The pixel is listed
// for the wide groups where one of its gathers visits more than dispatch.wide_visits, else for
// the narrow ones. (Where the list is full, at the device's limit on work groups, the pixel's
// gathers are made here after all.)
//
// Until 2026-12-22 a tile also read the photons of the few cells that all its gathers walked
// into shared memory once (the tiled gather); with gathers of more than 128 photons shared by
// a warp it was slower in every scene measured (docs/benchmarks.md, "Gathers shared by a
// warp"), and was removed.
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

// Lists pixel `index` for gather_shared.comp's wide groups or its narrow ones; false where that
// list is full.
bool list_shared(bool wide, uint index, uint pixels) {
  uint place = wide ? atomicAdd(shared_header.wide_wanted, 1u)
                    : atomicAdd(shared_header.wanted, 1u);
  if (place >= dispatch.count) return false;
  // The places taken are 0 .. groups_x - 1.
  if (wide) {
    shared_pixels[2u * pixels + place] = index;
    atomicMax(shared_header.wide_groups_x, place + 1u);
  } else {
    shared_pixels[place] = index;
    atomicMax(shared_header.groups_x, place + 1u);
  }
  return true;
}

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= FRAME.image_size.x || pixel.y >= FRAME.image_size.y) return;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint index = pixel.y * FRAME.image_size.x + pixel.x;
  uint n = gather_counts[index];
  if (n == 0u) return;
  uint planes = shared_header.planes;  // where the pixel's points are (render.comp)
  // The pixel's gathers in order, summed while each visits at most shared_visits photons; past
  // the first that visits more, only their counts, until one visits more than `wide` (a shared
  // pixel's threshold for the wide groups).
  uint wide = max(dispatch.wide_visits, dispatch.shared_visits);
  vec3 sum = vec3(0.0f);
  uint heaviest = 0u;
  uint point_at = index;  // point 0, in plane 0
  for (uint j = 0u; j < n && heaviest <= wide; ++j) {
    GatherPoint point = gather_points[point_at];
    point_at = next_gather_point(j, index, pixels, planes, point);
    GatherRuns runs = gather_runs(point.position);
    heaviest = max(heaviest, gather_visits(runs));
    if (heaviest <= dispatch.shared_visits)
      sum += point.weight * caustic_irradiance_of(runs, point.position);
  }
  if (heaviest > dispatch.shared_visits) {
    if (list_shared(heaviest > wide, index, pixels)) return;
    // The list is full: every gather here, from the first.
    sum = vec3(0.0f);
    point_at = index;
    for (uint j = 0u; j < n; ++j) {
      GatherPoint point = gather_points[point_at];
      point_at = next_gather_point(j, index, pixels, planes, point);
      sum += point.weight * caustic_irradiance_of(gather_runs(point.position), point.position);
    }
  }
  if (sum == vec3(0.0f)) return;  // no photon within eps: the texel stays as it is
  ivec2 at = ivec2(pixel);
  imageStore(image, at, imageLoad(image, at) + vec4(sum, 0.0f));
}
