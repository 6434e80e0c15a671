// Between pass 1 and the build of a GRID_PHOTONS frame: lays the frame's voxel grid over the box
// of the photons pass 1 stored (shared/grid.h's photon_grid, which the CPU reference runs too),
// and writes it into the frame block that the build and pass 4 read. One invocation.
#define WITHOUT_GEOMETRY
#define USE_STATS
#include "bindings.glsl"
#include "build.glsl"
#include "dispatch.glsl"
#include "shared/grid.h"

layout(local_size_x = 1) in;

layout(std430, binding = BINDING_FRAME_WRITE) buffer FrameWriteBlock { FrameParams frame_write; };

void main() {
  vec3 lo = vec3(float_from_order_key(stats.box_lo.x), float_from_order_key(stats.box_lo.y),
                 float_from_order_key(stats.box_lo.z));
  vec3 hi = vec3(float_from_order_key(stats.box_hi.x), float_from_order_key(stats.box_hi.y),
                 float_from_order_key(stats.box_hi.z));
  if (stats.stored_photons == 0u) {
    lo = vec3(1.0f);  // empty: fit_grid's one cell at the origin
    hi = vec3(0.0f);
  }
  GridFit g = photon_grid(lo, hi, dispatch.bounds_lo, dispatch.bounds_hi, FRAME.min_cell,
                          dispatch.max_cells);
  frame_write.grid_origin = g.origin;
  frame_write.cell = g.cell;
  frame_write.grid_dims = g.dims;
  stats.grid_fit = g.fit;
}
