// Pass 1: photon emission and tracing (shared/trace.h's trace_photon), one invocation per
// emitted photon, into the photon map (emission order). Counts the stored photons, one atomic
// per group, and their bounding box (where a GRID_PHOTONS frame lays its grid: grid.comp), a few
// atomics per group. COUNT_PHOTONS fuses the counting sort's histogram (count_photon) into the
// pass: the key is made while the photon is still in registers, so the map is not read again.
#define PHOTON_MAP_ACCESS  // written here; read-write, since the gather code in trace.h reads it
#define USE_STATS
#ifdef COUNT_PHOTONS
#define USE_HISTOGRAM
#endif
#include "bindings.glsl"
#include "build.glsl"
#include "group_scan.glsl"
#include "shared/grid.h"
#include "shared/trace.h"

layout(local_size_x = PHOTON_GROUP_SIZE) in;

shared uint group_stored;
// The group's part of the stored photons' box (float_order_key), merged into stats once.
shared uint group_lo[3];
shared uint group_hi[3];

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint t = gl_LocalInvocationID.x;
  if (t == 0u) group_stored = 0u;
  if (t < 3u) {
    group_lo[t] = 0xffffffffu;
    group_hi[t] = 0u;
  }
  group_sync();
  if (i < FRAME.emitted_photons) {
    Photon photon = trace_photon(SCENE i);
    PHOTON(i) = photon;
    if ((photon.flags & PHOTON_VALID) != 0u) {
      atomicAdd(group_stored, 1u);
      uvec3 k = uvec3(float_order_key(photon.position.x), float_order_key(photon.position.y),
                      float_order_key(photon.position.z));
      atomicMin(group_lo[0], k.x);
      atomicMin(group_lo[1], k.y);
      atomicMin(group_lo[2], k.z);
      atomicMax(group_hi[0], k.x);
      atomicMax(group_hi[1], k.y);
      atomicMax(group_hi[2], k.z);
    }
#ifdef COUNT_PHOTONS
    count_photon(i, photon_sort_key(photon));
#endif
  }
  group_sync();
  if (t == 0u && group_stored > 0u) atomicAdd(stats.stored_photons, group_stored);
  if (t < 3u && group_stored > 0u) {
    atomicMin(stats.box_lo[t], group_lo[t]);
    atomicMax(stats.box_hi[t], group_hi[t]);
  }
}
