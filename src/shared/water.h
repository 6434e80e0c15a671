// Water surfaces: the height and normal of a vertex of a WaterSurface grid at a time, written
// once for the CPU (scene loading, the CPU renderer's frames) and the GL pass that moves the
// vertices each frame (gl/shaders/water.comp).
#ifndef CAUSTICS_SHARED_WATER_H
#define CAUSTICS_SHARED_WATER_H

#include "types.h"

CAUSTICS_BEGIN

// Where vertex `i` of the surface lies at rest, in x and z.
INLINE vec2 water_rest_xz(WaterSurface s, uint i) {
  uint ix = i % (s.cells_x + 1u);
  uint iz = i / (s.cells_x + 1u);
  return vec2(s.corner.x + s.size_x * (float(ix) / float(s.cells_x)),
              s.corner.z + s.size_z * (float(iz) / float(s.cells_z)));
}

// One wave's height at (x, z) and time t, and its slopes d/dx and d/dz.
INLINE vec3 wave_height_slope(Wave w, vec2 xz, float time) {
  float a = w.k * (w.dir_x * xz.x + w.dir_z * xz.y) - w.omega * time + w.phase;
  float slope = w.amplitude * w.k * cos(a);
  return vec3(w.amplitude * sin(a), slope * w.dir_x, slope * w.dir_z);
}

// The vertex from the sum of its waves' wave_height_slope: the point at that height over its
// rest place, with the heightfield's normal (-dh/dx, 1, -dh/dz), up out of the water.
INLINE Vertex water_vertex(WaterSurface s, vec2 xz, vec3 height_slope) {
  Vertex v;
  v.position = vec3(xz.x, s.corner.y + height_slope.x, xz.y);
  v.pad0 = 0.0f;
  v.normal = normalize(vec3(-height_slope.y, 1.0f, -height_slope.z));
  v.pad1 = 0.0f;
  return v;
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_WATER_H
