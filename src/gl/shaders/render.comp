// Pass 4: ray tracing with the photon gather (shared/trace.h's shade_pixel), one invocation per
// pixel, into an rgba32f image; y = 0 is the top row, as in the CPU's Image.
//
// DEFERRED_GATHER: the ray trees record their diffuse points per pixel instead of gathering
// there, and gather.comp makes those gathers after this pass, each invocation one pixel's: the
// gathers then run side by side, not wherever a ray tree happens to meet a diffuse surface, and
// the heaviest can be shared by a work group. A pixel's first GATHER_SLOTS points go to planes
// of one point per pixel, its later ones to the overflow, each chained from the one before
// (SharedGathersHeader). A pixel one of whose points finds the overflow full is listed for
// RETRACE_LIST, and its ray tree goes on without that caustic. The kernel never gathers, so it
// compiles without any gather code.
//
// DEFERRED_PLANES: the same, with every point a pixel keeps in a plane (DEFERRED_PLANES of
// them, compiled in; SharedGathersHeader's `planes`) and no overflow: the kernel has no code for
// the chain, its atomics and its list, which made the ray trees of the paper's scene 0.97 ms
// instead of 0.77 on the H100, the pool's 1.76 instead of 1.36 and the room with the vase's 12.8
// instead of 11.8 (docs/benchmarks.md, "Planes for every point"). A pixel with more points than
// planes is listed for DEFERRED_TAIL. The renderer (gl/backend.cpp) runs it while the planes it
// can afford hold the most points a pixel had in the frames before.
//
// DEFERRED_TAIL: the pixels DEFERRED_PLANES listed, traced again for their points past the
// planes, which go to the overflow chained from the last plane's, as DEFERRED_GATHER's; the
// image already holds their colour. It records the most points such a pixel had, for the next
// frame's planes. A costly kernel for its pixels (incoherent ray trees, a few hundred groups):
// 30K pixels of the paper's took 0.45 ms, so it is for the frame where a pixel first has more
// points than planes, not for every frame.
//
// RETRACE_LIST: those listed pixels traced again, each ray tree gathering where it meets its
// diffuse points, over the image that the deferred passes made (after gather_shared.comp).
//
// WITHOUT_CAUSTIC: the frames of --gather none, compiled without any gather code (a gather
// that the frame's FRAME.gather merely skips still takes its registers and local memory).
#define BVH_STACK_PACKED     // shared/intersect.h: the traversal's stack, four entries a slot
#define METABALL_PLAIN_WALK  // shared/intersect.h: the walk NVIDIA compiles well in pass 4
#include "bindings.glsl"
#include "layout.h"

#if defined(DEFERRED_GATHER) || defined(DEFERRED_PLANES) || defined(DEFERRED_TAIL) || \
    defined(RETRACE_LIST)
layout(std430, binding = BINDING_SHARED_GATHERS) buffer SharedGatherBlock {
  SharedGathersHeader shared_header;
  uint shared_pixels[];
};
#endif

#if defined(DEFERRED_GATHER) || defined(DEFERRED_PLANES) || defined(DEFERRED_TAIL)
#define GATHER_POINTS_ACCESS writeonly
#include "gather_points.glsl"

uint deferred_pixel = 0u;   // this invocation's pixel, y * width + x
uint deferred_points = 0u;  // points its ray tree met so far
#endif
#ifdef DEFERRED_GATHER
uint deferred_last = 0u;        // the index of the last of them
bool deferred_retrace = false;  // the pixel is listed to be traced again

// Records the point; always true: a point that finds no place lists the pixel for RETRACE_LIST.
bool defer_gather(vec3 p, vec3 weight) {
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint at;
  if (deferred_points < GATHER_SLOTS) {
    at = deferred_points * pixels + deferred_pixel;
  } else {
    if (deferred_retrace) return true;
    uint place = atomicAdd(shared_header.overflow_wanted, 1u);
    if (place >= shared_header.overflow_capacity) {
      deferred_retrace = true;
      uint k = atomicAdd(shared_header.retraced, 1u);
      shared_pixels[pixels + k] = deferred_pixel;
      if (k % RETRACE_GROUP == 0u) atomicAdd(shared_header.retrace_groups_x, 1u);
      return true;
    }
    at = GATHER_SLOTS * pixels + place;
    gather_points[deferred_last].next = at;
  }
  gather_points[at].position = p;
  gather_points[at].weight = weight;
  deferred_last = at;
  deferred_points++;
  return true;
}
#define DEFER_GATHER(p, weight) defer_gather(p, weight)
#elif defined(DEFERRED_PLANES)
const uint deferred_planes = DEFERRED_PLANES;  // shared_header.planes, compiled in

// Records the point in its plane, or only counts it past the planes; always true.
bool defer_gather(vec3 p, vec3 weight) {
  if (deferred_points < deferred_planes) {
    uint at = deferred_points * (FRAME.image_size.x * FRAME.image_size.y) + deferred_pixel;
    gather_points[at].position = p;
    gather_points[at].weight = weight;
  }
  deferred_points++;
  return true;
}
#define DEFER_GATHER(p, weight) defer_gather(p, weight)
#elif defined(DEFERRED_TAIL)
uint deferred_planes = 0u;      // shared_header.planes, read once
uint deferred_kept = 0u;        // points recorded: the planes' and those chained
uint deferred_last = 0u;        // the index of the last point recorded
bool deferred_retrace = false;  // the pixel is listed to be traced again

// Counts the points in the planes (DEFERRED_PLANES's), chains the others in the overflow as
// DEFERRED_GATHER does; always true: a point that finds no place lists the pixel for
// RETRACE_LIST.
bool defer_gather(vec3 p, vec3 weight) {
  deferred_points++;
  if (deferred_points <= deferred_planes || deferred_retrace) return true;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint place = atomicAdd(shared_header.overflow_wanted, 1u);
  if (place >= shared_header.overflow_capacity) {
    deferred_retrace = true;
    uint k = atomicAdd(shared_header.retraced, 1u);
    shared_pixels[pixels + k] = deferred_pixel;
    if (k % RETRACE_GROUP == 0u) atomicAdd(shared_header.retrace_groups_x, 1u);
    return true;
  }
  uint at = deferred_planes * pixels + place;
  gather_points[deferred_last].next = at;
  gather_points[at].position = p;
  gather_points[at].weight = weight;
  deferred_last = at;
  deferred_kept++;
  return true;
}
#define DEFER_GATHER(p, weight) defer_gather(p, weight)
#elif defined(WITHOUT_CAUSTIC)
#define DEFER_GATHER(p, weight) true  // no caustic: nothing to gather, here or later
#endif

#include "shared/trace.h"

layout(local_size_x = RENDER_TILE, local_size_y = RENDER_TILE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform writeonly image2D image;

#if defined(DEFERRED_TAIL) || defined(RETRACE_LIST)
// A pixel of one of the lists in shared_pixels (from `list` pixels on), `count` of them:
// false for the invocations past them.
bool listed_pixel(uint list, uint count, out uvec2 pixel) {
  uint listed = gl_WorkGroupID.x * RETRACE_GROUP + gl_LocalInvocationIndex;
  if (listed >= count) return false;
  uint index = shared_pixels[list + listed];
  pixel = uvec2(index % FRAME.image_size.x, index / FRAME.image_size.x);
  return true;
}
#endif

void main() {
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uvec2 pixel;
#if defined(RETRACE_LIST)
  if (!listed_pixel(pixels, shared_header.retraced, pixel)) return;
#elif defined(DEFERRED_TAIL)
  if (!listed_pixel(3u * pixels, shared_header.tailed, pixel)) return;
#else
  pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= FRAME.image_size.x || pixel.y >= FRAME.image_size.y) return;
#endif
#if defined(DEFERRED_GATHER) || defined(DEFERRED_PLANES) || defined(DEFERRED_TAIL)
  deferred_pixel = pixel.y * FRAME.image_size.x + pixel.x;
#endif
#ifdef DEFERRED_TAIL
  deferred_planes = shared_header.planes;
  // The first point past the planes is chained from the last plane's. The colour is the one
  // DEFERRED_PLANES wrote; only the points are wanted.
  deferred_last = (deferred_planes - 1u) * pixels + deferred_pixel;
  deferred_kept = deferred_planes;
  shade_pixel(SCENE pixel);
  gather_counts[deferred_pixel] = deferred_kept;
  atomicMax(shared_header.tail_points, deferred_points);
#else
  imageStore(image, ivec2(pixel), vec4(shade_pixel(SCENE pixel), 1.0f));
#endif
#ifdef DEFERRED_GATHER
  gather_counts[deferred_pixel] = deferred_points;
#elif defined(DEFERRED_PLANES)
  gather_counts[deferred_pixel] = min(deferred_points, deferred_planes);
  if (deferred_points > deferred_planes) {
    uint k = atomicAdd(shared_header.tailed, 1u);
    shared_pixels[3u * pixels + k] = deferred_pixel;
    if (k % RETRACE_GROUP == 0u) atomicAdd(shared_header.tail_groups_x, 1u);
  }
#endif
}
