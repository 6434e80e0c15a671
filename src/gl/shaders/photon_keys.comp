// Pass 2, first step: the sort key of every photon of the map (PHOTON(i), as pass 1 wrote it).
//   COUNTING_SORT: counts photons per voxel (count_photon) for the counting sort; pass 1 does
//                  this itself when it is fused with it, and this pass is then skipped.
//   otherwise:     writes (key, index) pairs for the comparison sorts, padded to `dispatch.count`
//                  with pairs that sort last (bitonic sort needs a power of two).
//   LEXICOGRAPHIC: the key is the photon's x (for the lexicographic map), not its voxel.
#define WITHOUT_GEOMETRY
#ifdef COUNTING_SORT
#define USE_HISTOGRAM
#else
#define USE_PAIRS
#endif
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
#ifdef COUNTING_SORT
  if (i < FRAME.emitted_photons) count_photon(i, photon_sort_key(PHOTON(i)));
#else
  if (i >= dispatch.count) return;
  pairs[i] = i < FRAME.emitted_photons ? uvec2(photon_sort_key(PHOTON(i)), i)
                                       : uvec2(VOXEL_KEY_INVALID, VOXEL_KEY_INVALID);
#endif
}
