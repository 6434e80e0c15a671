// Pass 4's deferred gather (render.comp's DEFERRED_GATHER): adds the caustic of the diffuse
// points pass 4's ray trees recorded to the image, one invocation per pixel, an 8 x 8 tile of
// pixels per work group. Two ways:
// - tiled (the voxel gather of a dense grid, a pixel's first GATHER_SLOTS points): the tile's
//   points of one slot find the box of cells that all their gathers walk; where it is small
//   (TILE_GATHER_COLUMNS columns, TILE_GATHER_CELLS cells) and holds at most
//   dispatch.tile_visits photons, the group reads its photons once into shared memory, the
//   box's columns end to end, TILE_GATHER_CHUNK photons at a time (a window), and each
//   invocation sums the photons of its own gather's runs there. Neighbouring pixels' gathers
//   walk mostly the same cells: for a box of 4 x 4 x 3 cells, the tile reads 48 voxel entries
//   and their photons once, where 64 walks read 64 x 27 = 1,728 entries and each its photons.
//   Each invocation reads its runs in the order the walk below does, from the same cells: the
//   same sums, bit for bit. (docs/benchmarks.md, "The tiled gather": the first version, each
//   invocation testing every photon of the box, was slower than the walk on the ring's dense
//   caustic; this one is not yet timed on a GPU);
// - per pixel, elsewhere: each invocation walks its own gathers' runs. A pixel one of whose
//   gathers would visit more than dispatch.shared_visits photons is left to
//   gather_shared.comp, where a work group shares each gather: one invocation walking 100,000
//   photons (a focused caustic) would hold its whole tile, and the pass, for as long. (Where
//   the list of such pixels is full, at the device's limit on work groups, the pixel's gathers
//   are made here after all.)
#define WITHOUT_GEOMETRY
#include "bindings.glsl"
#include "dispatch.glsl"
#include "group_sync.glsl"
#include "layout.h"
#include "shared/gather.h"

layout(local_size_x = RENDER_TILE, local_size_y = RENDER_TILE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform image2D image;
#include "gather_points.glsl"
layout(std430, binding = BINDING_SHARED_GATHERS) buffer SharedGatherBlock {
  SharedGathersHeader shared_header;
  uint shared_pixels[];
};

const uint TILE_SIZE = RENDER_TILE * RENDER_TILE;
shared int tile_box[6];   // the cells the slot's gathers walk: lo.xyz, hi.xyz
shared uint tile_photons;
shared uint column_begin[TILE_GATHER_COLUMNS];  // the box's columns: their runs' first photon
shared uint column_place[TILE_GATHER_COLUMNS];  // and its place in the box's sequence
shared uint tile_filled;                        // the columns holding photons, in the sequence:
shared uint filled_place[TILE_GATHER_COLUMNS];  // their places [place, end) and first photon
shared uint filled_end[TILE_GATHER_COLUMNS];
shared uint filled_begin[TILE_GATHER_COLUMNS];
shared uint cell_begin[TILE_GATHER_CELLS];  // its cells' runs, column after column
shared uint cell_end[TILE_GATHER_CELLS];
shared vec4 chunk_position[TILE_GATHER_CHUNK];
shared vec4 chunk_power[TILE_GATHER_CHUNK];

// Lists the pixel for gather_shared.comp; false where the list is full.
bool list_shared(uint index) {
  uint place = atomicAdd(shared_header.wanted, 1u);
  if (place >= dispatch.count) return false;
  shared_pixels[place] = index;
  atomicMax(shared_header.groups_x, place + 1u);  // the places taken are 0 .. groups_x - 1
  return true;
}

// The tiled gather of one slot: every invocation of the group calls it, in uniform control
// flow; `has` says whether this one has a point `p` in the slot. True where the tile made the
// slot's gathers (`irradiance` is then this invocation's), false where the box is too large or
// too full: the caller then walks each gather itself.
bool tile_gather(bool has, vec3 p, out vec3 irradiance) {
  uint lane = gl_LocalInvocationIndex;
  irradiance = vec3(0.0f);
  group_sync();  // the previous slot's box and counts are read by all before they are reset
  if (lane == 0u) {
    for (uint a = 0u; a < 3u; ++a) {
      tile_box[a] = 2147483647;
      tile_box[a + 3u] = -2147483647;
    }
    tile_photons = 0u;
    tile_filled = 0u;
  }
  group_sync();
  CellSpan span;
  span.empty = true;
  if (has) span = gather_cell_span(p);
  bool walks = has && !span.empty;
  if (walks) {
    for (uint a = 0u; a < 3u; ++a) {
      atomicMin(tile_box[a], span.lo[a]);
      atomicMax(tile_box[a + 3u], span.hi[a]);
    }
  }
  group_sync();
  ivec3 lo = ivec3(tile_box[0], tile_box[1], tile_box[2]);
  ivec3 hi = ivec3(tile_box[3], tile_box[4], tile_box[5]);
  if (lo.x > hi.x) return true;  // no point of the slot has a cell: every gather is zero
  uvec3 dims = uvec3(hi - lo + ivec3(1));
  uint columns = dims.x * dims.y;
  if (columns > TILE_GATHER_COLUMNS || columns * dims.z > TILE_GATHER_CELLS) {
    if (lane == 0u) atomicAdd(shared_header.walked_slots, 1u);
    return false;
  }
  // The box's columns (x, y, lo.z .. hi.z): each one run of the map (the dense grid's keys are
  // consecutive along z). Those holding photons are laid end to end, in the order their
  // invocations reach the atomic, as the box's sequence that the group reads a window at a time.
  for (uint c = lane; c < columns; c += TILE_SIZE) {
    uvec3 cell = uvec3(lo) + uvec3(c / dims.y, c % dims.y, 0u);
    uint base = voxel_index(cell, FRAME.grid_dims);
    uint begin = 0u;
    uint end = 0u;
    for (uint k = 0u; k < dims.z; ++k) {
      VoxelRange range = VOXEL(base + k);
      cell_begin[c * dims.z + k] = range.begin;
      cell_end[c * dims.z + k] = range.end;
      extend_run(range, begin, end);
    }
    column_begin[c] = begin;
    column_place[c] = 0u;
    if (begin == end) continue;
    uint place = atomicAdd(tile_photons, end - begin);
    column_place[c] = place;
    uint k = atomicAdd(tile_filled, 1u);
    filled_place[k] = place;
    filled_end[k] = place + (end - begin);
    filled_begin[k] = begin;
  }
  group_sync();
  uint total = tile_photons;
  if (total > dispatch.tile_visits) {
    if (lane == 0u) atomicAdd(shared_header.walked_slots, 1u);
    return false;
  }
  if (lane == 0u && total > 0u) atomicAdd(shared_header.tiled_slots, 1u);
  // This invocation's own runs, as gather_runs lays them (x-major, each from the first to the
  // last of its cells that hold photons), as places in the box's sequence.
  uint run_begin[GATHER_RUNS];
  uint run_end[GATHER_RUNS];
  vec3 run_sum[GATHER_RUNS];
  for (uint r = 0u; r < GATHER_RUNS; ++r) {
    run_begin[r] = 0u;
    run_end[r] = 0u;
    run_sum[r] = vec3(0.0f);
    ivec2 xy = span.lo.xy + ivec2(int(r / 3u), int(r % 3u));
    if (!walks || xy.x > span.hi.x || xy.y > span.hi.y) continue;
    uint c = uint(xy.x - lo.x) * dims.y + uint(xy.y - lo.y);
    uint begin = 0u;
    uint end = 0u;
    for (int z = span.lo.z; z <= span.hi.z; ++z) {
      uint at = c * dims.z + uint(z - lo.z);
      extend_run(VoxelRange(cell_begin[at], cell_end[at]), begin, end);
    }
    run_begin[r] = column_place[c] + (begin - column_begin[c]);
    run_end[r] = run_begin[r] + (end - begin);
  }
  uint filled = tile_filled;
  for (uint first = 0u; first < total; first += TILE_GATHER_CHUNK) {
    group_sync();  // the previous window is consumed
    uint last = min(first + TILE_GATHER_CHUNK, total);
    for (uint place = first + lane; place < last; place += TILE_SIZE) {
      uint k = 0u;
      while (k + 1u < filled && (place < filled_place[k] || place >= filled_end[k])) ++k;
      Photon photon = PHOTON(filled_begin[k] + (place - filled_place[k]));
      chunk_position[place - first] = vec4(photon.position, 0.0f);
      chunk_power[place - first] = vec4(photon.power, 0.0f);
    }
    group_sync();
    for (uint r = 0u; r < GATHER_RUNS; ++r) {
      for (uint place = max(run_begin[r], first); place < min(run_end[r], last); ++place)
        run_sum[r] += power_within_eps(chunk_position[place - first].xyz,
                                       chunk_power[place - first].xyz, p, FRAME.gather_kernel,
                                       FRAME.eps);
    }
  }
  // The runs' sums in the walk's order: the walk's sum, bit for bit.
  for (uint r = 0u; r < GATHER_RUNS; ++r) irradiance += run_sum[r];
  irradiance *= kernel_normalization(FRAME.gather_kernel, FRAME.eps);
  return true;
}

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  bool inside = pixel.x < FRAME.image_size.x && pixel.y < FRAME.image_size.y;
  uint pixels = FRAME.image_size.x * FRAME.image_size.y;
  uint index = pixel.y * FRAME.image_size.x + pixel.x;
  uint n = inside ? gather_counts[index] : 0u;
  // The tiled slots first, in uniform control flow (the whole group runs each; loops of a
  // constant count: llvmpipe miscomputed the walk below after barriers in a loop of the pixels'
  // own count), then each pixel's points in order, the tiled ones added, the others walked.
  bool tiles = dispatch.tile_visits > 0u && FRAME.gather == GATHER_VOXEL &&
               (FRAME.flags & FRAME_HASHED_GRID) == 0u && FRAME.photon_count > 0u;
  bool tiled[GATHER_SLOTS];
  vec3 tiled_irradiance[GATHER_SLOTS];
  for (uint j = 0u; j < GATHER_SLOTS; ++j) {
    tiled[j] = false;
    tiled_irradiance[j] = vec3(0.0f);
    if (!tiles) continue;
    bool has = j < n;
    vec3 p = has ? gather_points[j * pixels + index].position : vec3(0.0f);
    tiled[j] = tile_gather(has, p, tiled_irradiance[j]);
  }
  vec3 sum = vec3(0.0f);
  bool listed = false;
  uint point_at = index;  // point 0, in plane 0
  for (uint j = 0u; j < n && !listed; ++j) {
    GatherPoint point = gather_points[point_at];
    point_at = next_gather_point(j, index, pixels, point);
    if (j < GATHER_SLOTS && tiled[j]) {
      sum += point.weight * tiled_irradiance[j];
      continue;
    }
    GatherRuns runs = gather_runs(point.position);
    if (gather_visits(runs) > dispatch.shared_visits && list_shared(index))
      listed = true;  // all of this pixel's gathers are made there
    else
      sum += point.weight * caustic_irradiance_of(runs, point.position);
  }
  if (!inside || n == 0u || listed) return;
  ivec2 at = ivec2(pixel);
  imageStore(image, at, imageLoad(image, at) + vec4(sum, 0.0f));
}
