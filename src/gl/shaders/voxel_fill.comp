// Pass 3 after a comparison sort: the photons in sorted order, and (unless LEXICOGRAPHIC) the
// paper's voxel fill: element i starts its voxel's run where the previous key differs (begin =
// i), ends it where the next one does (end = i + 1); each voxel has one of each, so the writes
// never collide. The last valid element records how many photons are valid (the gather's
// photon count).
#define WITHOUT_GEOMETRY
#define USE_PAIRS
#define USE_SORTED_PHOTONS
#define USE_SORTED_KEYS
#define USE_COUNTERS
#define VOXEL_ARRAY_ACCESS writeonly
#include "bindings.glsl"
#include "build.glsl"
#include "group_scan.glsl"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

shared uint group_voxels_used;  // one global atomic per group, not per voxel

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint n = FRAME.emitted_photons;
  if (gl_LocalInvocationID.x == 0u) group_voxels_used = 0u;
  group_sync();
  if (i < n) {
    uvec2 pair = pairs[i];
    uint key = pair.x;
    uint prev_key = i > 0u ? pairs[i - 1u].x : key;
    uint next_key = i + 1u < n ? pairs[i + 1u].x : VOXEL_KEY_INVALID;
    sorted_photons[i] = PHOTON(pair.y);
#ifndef LEXICOGRAPHIC
    sorted_keys[i] = key;
    if (voxel_run_first(i, key, prev_key)) {
      VOXEL(key).begin = i;
      atomicAdd(group_voxels_used, 1u);
    }
    if (voxel_run_last(i, n, key, next_key)) VOXEL(key).end = i + 1u;
#endif
    if (key != VOXEL_KEY_INVALID && next_key == VOXEL_KEY_INVALID) counters.valid_photons = i + 1u;
  }
  group_sync();
  if (gl_LocalInvocationID.x == 0u && group_voxels_used > 0u) {
    atomicAdd(counters.voxels_used, group_voxels_used);
  }
}
