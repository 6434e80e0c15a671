// Counting sort, last step (pass 3): every photon to its place, its voxel's begin plus
// its rank within the voxel (from the histogram); invalid photons after the valid ones, in no
// particular order. Also writes the sorted keys, which the next frame's reset reads.
#define WITHOUT_GEOMETRY
#define USE_SORTED_PHOTONS
#define USE_SORTED_KEYS
#define USE_RANKS
#define USE_COUNTERS
#include "bindings.glsl"
#include "build.glsl"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= FRAME.emitted_photons) return;
  Photon photon = PHOTON(i);
  uint key = photon_sort_key(photon);
  uint slot = key != VOXEL_KEY_INVALID
                  ? VOXEL(key).begin + ranks[i]
                  : counters.valid_photons + atomicAdd(counters.invalid_cursor, 1u);
  sorted_photons[slot] = photon;
  sorted_keys[slot] = key;
}
