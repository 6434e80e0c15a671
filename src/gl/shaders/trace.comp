// Pass 1: photon emission and tracing (shared/trace.h's trace_photon), one invocation per
// emitted photon, into the photon map (emission order). Counts the stored photons, one atomic
// per group. COUNT_PHOTONS fuses the counting sort's histogram (count_photon) into the pass:
// the key is made while the photon is still in registers, so the map is not read again.
#define PHOTON_MAP_ACCESS  // written here; read-write, since the gather code in trace.h reads it
#define USE_STATS
#ifdef COUNT_PHOTONS
#define USE_HISTOGRAM
#endif
#include "bindings.glsl"
#include "build.glsl"
#include "group_scan.glsl"
#include "shared/trace.h"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

shared uint group_stored;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (gl_LocalInvocationID.x == 0u) group_stored = 0u;
  group_sync();
  if (i < FRAME.emitted_photons) {
    Photon photon = trace_photon(SCENE i);
    PHOTON(i) = photon;
    if ((photon.flags & PHOTON_VALID) != 0u) atomicAdd(group_stored, 1u);
#ifdef COUNT_PHOTONS
    count_photon(i, photon_sort_key(photon));
#endif
  }
  group_sync();
  if (gl_LocalInvocationID.x == 0u && group_stored > 0u) {
    atomicAdd(stats.stored_photons, group_stored);
  }
}
