// Counting sort, last step (pass 3): every valid photon to its place, its voxel's begin plus its
// rank within the voxel (from the histogram), and its key beside it, which the next frame's
// reset reads. The invalid photons (not stored: 73% of the paper's scene at 1M photons) are not
// written at all: no gather reads the map past the valid ones, and placing each there took an
// atomic on one counter, half of this pass (docs/benchmarks.md, "Gathers shared by a warp").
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
  // The next voxel build resets the voxels of the sorted keys written here.
  if (i == 0u) counters.keyed_photons = counters.valid_photons;
  if (i >= FRAME.emitted_photons) return;
  Photon photon = PHOTON(i);
  uint key = photon_sort_key(photon);
  if (key == VOXEL_KEY_INVALID) return;
  uint slot = VOXEL(key).begin + ranks[i];
  sorted_photons[slot] = photon;
  sorted_keys[slot] = key;
}
