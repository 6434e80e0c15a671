// Pass 4: ray tracing with the photon gather (shared/trace.h's shade_pixel), one invocation per
// pixel, into an rgba32f image; y = 0 is the top row, as in the CPU's Image.
//
// DEFERRED_GATHER: the ray trees record their first GATHER_SLOTS diffuse points per pixel
// instead of gathering there, and gather.comp makes those gathers after this pass, each
// invocation one pixel's: the gathers then run side by side, not wherever a ray tree happens to
// meet a diffuse surface, and the heaviest can be shared by a work group.
//
// A pixel one of whose points finds the overflow full (SharedGathersHeader) is listed to be
// traced again, and its ray tree goes on without that caustic: the deferred kernel never
// gathers, so it compiles without any gather code.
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

#if defined(DEFERRED_GATHER) || defined(RETRACE_LIST)
layout(std430, binding = BINDING_SHARED_GATHERS) buffer SharedGatherBlock {
  SharedGathersHeader shared_header;
  uint shared_pixels[];
};
#endif

#ifdef DEFERRED_GATHER
#define GATHER_POINTS_ACCESS writeonly
#include "gather_points.glsl"

uint deferred_pixel = 0u;   // this invocation's pixel, y * width + x
uint deferred_points = 0u;  // points it recorded so far
uint deferred_last = 0u;    // the index of the last of them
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
#elif defined(WITHOUT_CAUSTIC)
#define DEFER_GATHER(p, weight) true  // no caustic: nothing to gather, here or later
#endif

#include "shared/trace.h"

layout(local_size_x = RENDER_TILE, local_size_y = RENDER_TILE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform writeonly image2D image;

void main() {
#ifdef RETRACE_LIST
  uint listed = gl_WorkGroupID.x * RETRACE_GROUP + gl_LocalInvocationIndex;
  if (listed >= shared_header.retraced) return;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint index = shared_pixels[pixels + listed];
  uvec2 pixel = uvec2(index % FRAME.image_size.x, index / FRAME.image_size.x);
#else
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= FRAME.image_size.x || pixel.y >= FRAME.image_size.y) return;
#endif
#ifdef DEFERRED_GATHER
  deferred_pixel = pixel.y * FRAME.image_size.x + pixel.x;
#endif
  imageStore(image, ivec2(pixel), vec4(shade_pixel(SCENE pixel), 1.0f));
#ifdef DEFERRED_GATHER
  gather_counts[deferred_pixel] = deferred_points;
#endif
}
