// First step of a voxel build: empties the voxels the previous build filled (those of its
// sorted keys), so that a frame never clears the whole grid, whose size the photons do not
// bound.
#define WITHOUT_GEOMETRY
#define USE_SORTED_KEYS
#define USE_COUNTERS
#define VOXEL_ARRAY_ACCESS writeonly
#include "bindings.glsl"
#include "build.glsl"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= counters.keyed_photons) return;
  uint key = sorted_keys[i];
  VoxelRange empty = {0u, 0u};
  if (key != VOXEL_KEY_INVALID) VOXEL(key) = empty;
}
