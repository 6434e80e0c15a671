// Pass 1 as the paper ran it: a rectangle of `dispatch.raster_width` x rows fragments (the
// light's PX x PY photon grid), each tracing its photon into the map; the same trace_photon() as
// trace.comp. No colour output: the fragment writes the storage buffer itself.
#define PHOTON_MAP_ACCESS
#define USE_STATS
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"
#include "shared/grid.h"
#include "shared/trace.h"

void main() {
  uint i = uint(gl_FragCoord.y) * dispatch.raster_width + uint(gl_FragCoord.x);
  if (i >= FRAME.emitted_photons) return;
  Photon photon = trace_photon(SCENE i);
  PHOTON(i) = photon;
  if ((photon.flags & PHOTON_VALID) == 0u) return;
  atomicAdd(stats.stored_photons, 1u);
  // The stored photons' box, as trace.comp keeps it (a fragment has no shared memory).
  for (int a = 0; a < 3; ++a) {
    uint k = float_order_key(photon.position[a]);
    atomicMin(stats.box_lo[a], k);
    atomicMax(stats.box_hi[a], k);
  }
}
