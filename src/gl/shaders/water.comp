// Animated geometry, step 1: the vertices of water surface `dispatch.first` where its waves are
// at the frame's time (shared/water.h, as the CPU renderer's animate_scene places them).
#define GEOMETRY_ACCESS
#include "bindings.glsl"
#include "dispatch.glsl"
#include "shared/water.h"

layout(local_size_x = 256) in;

layout(std430, binding = BINDING_WATERS) readonly buffer WaterBlock { WaterSurface waters[]; };
layout(std430, binding = BINDING_WAVES) readonly buffer WaveBlock { Wave waves[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= dispatch.count) return;
  WaterSurface w = waters[dispatch.first];
  vec2 xz = water_rest_xz(w, i);
  vec3 h = vec3(0.0f);
  for (uint k = w.first_wave; k < w.first_wave + w.wave_count; ++k)
    h += wave_height_slope(waves[k], xz, FRAME.time);
  VERTEX(w.first_vertex + i) = water_vertex(w, xz, h);
}
