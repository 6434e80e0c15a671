// Pass 1 as the paper ran it: a rectangle of `raster_width` x rows fragments (the light's
// PX x PY photon grid), each tracing its photon into the map; the same trace_photon() as
// trace.comp. No colour output: the fragment writes the storage buffer itself.
#define PHOTON_MAP_ACCESS
#define USE_STATS
#include "bindings.glsl"
#include "build.glsl"
#include "shared/trace.h"

uniform uint raster_width;

void main() {
  uint i = uint(gl_FragCoord.y) * raster_width + uint(gl_FragCoord.x);
  if (i >= FRAME.emitted_photons) return;
  Photon photon = trace_photon(SCENE i);
  PHOTON(i) = photon;
  if ((photon.flags & PHOTON_VALID) != 0u) atomicAdd(stats.stored_photons, 1u);
}
