// The GL backend's own buffers (sort keys and scratch, counters, per-dispatch parameters), their
// binding points and the work-group sizes of its passes, shared by the host code (C++) and the
// shaders (GLSL) in the common subset of shared/prelude.h. The scene, photon and voxel layouts
// are in shared/types.h.
#ifndef CAUSTICS_GL_LAYOUT_H
#define CAUSTICS_GL_LAYOUT_H

#include "shared/types.h"

CAUSTICS_BEGIN

// Binding points after the scene's (BINDING_FRAME .. BINDING_IMAGE).
CONST uint BINDING_SORTED_PHOTONS = 10u;  // the photon map in gather order (pass 3 writes it)
CONST uint BINDING_SORTED_KEYS = 11u;     // voxel key of each sorted photon; the next frame
                                         // resets exactly these voxels
CONST uint BINDING_PAIRS = 12u;          // (key, photon index) being sorted
CONST uint BINDING_PAIRS_OUT = 13u;      // radix sort: the other buffer of the ping-pong
CONST uint BINDING_RANKS = 14u;          // counting sort: photon's place within its voxel
CONST uint BINDING_CELL_COUNTS = 15u;    // counting sort: photons per voxel (all zero between
                                         // frames: the pass that reads them clears them)
CONST uint BINDING_BUCKET_MARKS = 16u;   // counting sort: 1 where a bucket is on the touched list
CONST uint BINDING_BUCKET_SUMS = 17u;    // counting sort: photons per bucket, then (scanned)
                                         // the index of the bucket's first photon
CONST uint BINDING_TOUCHED = 18u;        // counting sort: the buckets holding photons
CONST uint BINDING_COUNTERS = 19u;       // BuildCounters
CONST uint BINDING_SCAN_DATA = 20u;      // the array an exclusive scan works on, in place
CONST uint BINDING_SCAN_BLOCKS = 21u;    // its per-block sums
CONST uint BINDING_STATS = 22u;          // FrameStats
CONST uint BINDING_FRAME_WRITE = 23u;    // the frame block as a storage block: grid.comp lays
                                         // the frame's grid in it
CONST uint BINDING_DISPATCH = 24u;       // uniform block: DispatchParams
CONST uint BINDING_GATHER_POINTS = 25u;  // deferred gather: the diffuse points pass 4's ray
                                         // trees met (GatherPoint: its planes, its overflow)
CONST uint BINDING_GATHER_COUNTS = 26u;  // deferred gather: points recorded per pixel
CONST uint BINDING_SHARED_GATHERS = 27u;  // deferred gather: SharedGathersHeader, then the
                                          // pixels whose gathers a whole work group makes
CONST uint BINDING_WATERS = 28u;       // animated geometry: the scene's WaterSurface entries
CONST uint BINDING_WAVES = 29u;        // ... and their Wave entries
CONST uint BINDING_REFIT_ORDER = 30u;  // core/bvh.h's BvhLevels: the nodes, leaves first and
                                       // then by depth, deepest first

// A scene of at most this many bounded shapes, and no mesh, is traced without its BVH: the
// passes that trace are compiled to test them one by one (SCENE_FLAT_PRIMITIVES,
// shared/intersect.h).
CONST uint MAX_FLAT_PRIMITIVES = 8u;

// Work-group sizes. All fit llvmpipe's limits (1024 invocations, 32 KiB of shared memory).
CONST uint PHOTON_GROUP_SIZE = 256u;  // one invocation per photon: pass 1 and the build
CONST uint RENDER_TILE = 8u;          // pass 4: 8 x 8 pixels per group (neighbouring rays
                                      // take similar paths)
CONST uint SCAN_GROUP_SIZE = 256u;    // exclusive scan: SCAN_ITEMS consecutive items each
CONST uint SCAN_ITEMS = 4u;
CONST uint SCAN_BLOCK = SCAN_GROUP_SIZE * SCAN_ITEMS;  // elements one group scans

// Pass 4's deferred gather (render.comp, gather.comp, gather_shared.comp): the ray trees record
// a pixel's diffuse points, in planes of one point per pixel and an overflow (GatherPoint); one
// invocation per pixel gathers them, unless one of them visits more photons than a threshold
// (DispatchParams::shared_visits): then a work group for the pixel shares each of its gathers,
// SHARED_GATHER_NARROW invocations, or SHARED_GATHER_WIDE where one of its gathers visits more
// than DispatchParams::wide_visits (a focused caustic's 100,000 photons). A group's invocations
// each repeat the gather's fixed work (its voxel reads, the sum's reduction), so the group is as
// small as the gather allows (docs/benchmarks.md, "Gathers shared by a warp").
CONST uint GATHER_SLOTS = 2u;  // planes before the chain of DEFERRED_GATHER's ray trees
CONST uint GATHER_OVERFLOW_PLANES = 1u;  // places for further points: this many per pixel
CONST uint SHARED_GATHER_NARROW = 32u;
CONST uint SHARED_GATHER_WIDE = 256u;

// Counting sort: the voxels are grouped in buckets of BUCKET_CELLS consecutive keys. Only the
// buckets that photons fall in are scanned, so that the cost follows the photons, not the grid.
CONST uint BUCKET_CELLS = 1024u;  // = SCAN_BLOCK: one work group scans one bucket

// LSD radix sort: RADIX_BITS per pass; a work group ranks a tile of RADIX_TILE pairs.
CONST uint RADIX_BITS = 4u;
CONST uint RADIX_DIGITS = 16u;  // 1 << RADIX_BITS
CONST uint RADIX_GROUP_SIZE = 256u;
CONST uint RADIX_ITEMS = 4u;
CONST uint RADIX_TILE = RADIX_GROUP_SIZE * RADIX_ITEMS;

// Bitonic sort: a work group sorts (or finishes merging) a tile of BITONIC_TILE pairs in shared
// memory; longer compare distances are one dispatch each.
CONST uint BITONIC_GROUP_SIZE = 512u;
CONST uint BITONIC_TILE = 2u * BITONIC_GROUP_SIZE;

// Counters written on the GPU during the build. The first three words are the indirect dispatch
// arguments of the per-bucket passes (one work group per touched bucket).
struct BuildCounters {
  uint touched_buckets;  // groups x of the indirect dispatch
  uint groups_y;         // 1
  uint groups_z;         // 1
  uint valid_photons;    // photons with a voxel key: FrameParams.photon_count of the gather
  uint pad0;
  uint voxels_used;      // voxels holding photons
  uint keyed_photons;    // valid entries of the sorted keys: what the next voxel build resets
                         // (kept across frames; the other counters restart every frame)
  uint pad1;
};

// A diffuse point of pass 4's ray tree whose gather is deferred: the caustic irradiance at
// `position` adds to its pixel times `weight` (the path's weight times albedo / pi). A pixel's
// first points are in planes of one point per pixel (SharedGathersHeader's `planes`: as many as
// the most points a pixel had, render.comp's DEFERRED_PLANES, or GATHER_SLOTS, its
// DEFERRED_GATHER); its further points go to the overflow after the planes
// (GATHER_OVERFLOW_PLANES x W x H places, taken in the order the ray trees ask), each linked
// from the one before by `next`: the ray tree of a pixel that sees a focused caustic through
// glass may meet it as its third or fourth diffuse point, and that gather, of 100,000 photons in
// the glass sphere, must reach the work groups of gather_shared.comp too (docs/benchmarks.md,
// "The GPU regression found").
struct GatherPoint {
  VEC3(position);
  uint next;  // where this is the pixel's last slot or in the overflow: its next point's index
  VEC3(weight);
  uint pad1;
};

// The pixels whose gathers are shared by a work group: gather.comp appends them to one of two
// lists, the narrow groups' and the wide groups', and gather_shared.comp runs one group for each
// listed pixel, an indirect dispatch of the list's first three words. Each list holds at most
// DispatchParams::count pixels (the device's limit on groups): gather.comp makes the gathers of
// those beyond itself. The buffer holds, after this header, four lists of a place per pixel:
// the narrow groups' pixels, the pixels to trace again with their gathers inline (render.comp's
// RETRACE_LIST, an indirect dispatch of the retrace_groups words: those with a point past the
// overflow's capacity, whose ray trees the deferred kernels therefore left without their
// caustic), the wide groups' pixels, and the pixels with points past their planes (render.comp's
// DEFERRED_TAIL, the tail_groups words), which DEFERRED_PLANES lists. The deferred kernels have
// no gather code at all (docs/benchmarks.md, "One traversal a ray tree": with its in-tree
// gathers for such points its ray trees took 14.22 against 12.82 ms in the room with the vase,
// 2.11 against 1.76 in the pool, and the same in the paper's scene, on the H100).
struct SharedGathersHeader {
  uint groups_x;  // narrow groups: pixels listed, min(wanted, the list's capacity)
  uint groups_y;  // 1
  uint groups_z;  // 1
  uint wanted;    // pixels that asked for a place in the narrow groups' list
  uint wide_groups_x;  // the same for the wide groups' list
  uint wide_groups_y;
  uint wide_groups_z;
  uint wide_wanted;
  uint overflow_wanted;    // gather points that asked for a place in the overflow
  uint overflow_capacity;  // its places: a pixel with a point beyond them is traced again
  uint retraced;          // pixels to trace again (from shared_pixels[W x H] on)
  uint tailed;            // pixels with points past the planes (from shared_pixels[3 W x H] on)
  uint retrace_groups_x;  // groups of RETRACE_GROUP pixels to trace again
  uint retrace_groups_y;  // 1
  uint retrace_groups_z;  // 1
  uint planes;            // planes of a pixel's points: GATHER_SLOTS, or DEFERRED_PLANES' more
  uint tail_groups_x;  // groups of RETRACE_GROUP pixels whose later points DEFERRED_TAIL records
  uint tail_groups_y;  // 1
  uint tail_groups_z;  // 1
  uint tail_points;    // the most points of a pixel DEFERRED_TAIL traced (0: none)
};
CONST uint RETRACE_GROUP = RENDER_TILE * RENDER_TILE;  // render.comp's work group

// What pass 1 counts as it traces, and how the frame's grid was laid (grid.comp).
struct FrameStats {
  uvec3 box_lo;         // the stored photons' bounding box, as shared/grid.h's float_order_key
  uint stored_photons;  // photons stored on a diffuse surface (PHOTON_VALID)
  uvec3 box_hi;         // (box_lo starts at all ones, box_hi at zero: an empty box)
  uint grid_fit;        // GRID_FIT_* of the frame's grid (GRID_PHOTONS frames)
};

// What changes from one dispatch (or draw) of a pass to the next, where the frame block stays:
// the host writes the whole struct before each dispatch (gl/kernel.h's DispatchBlock), and each
// shader reads the fields noted for it below (gl/shaders/dispatch.glsl). A uniform block: every
// invocation reads the same values. Its std140 layout is std430's, since each vec3 is followed
// by a scalar and the size is a multiple of 16.
struct DispatchParams {
  uint count;         // the items the dispatch covers (invocations past them do nothing): the
                      // elements to scan (scan.comp), the pairs to sort (radix_sort.comp) or
                      // to write (photon_keys.comp: the bitonic sort's padded power of two),
                      // the voxels of the grid (count_buckets.comp: the last bucket may be
                      // partial), the rays (test_intersect.comp); the places in the list of
                      // shared gathers (gather.comp)
  uint shift;         // radix_sort.comp: lowest bit of this pass's digit
  uint k;             // bitonic_sort.comp, stages 1 and 2: size of the sequences being merged
  uint j;             // bitonic_sort.comp, stage 1: compare distance
  VEC3(bounds_lo);    // grid.comp: the scene's bounds, around which a box too large is cut down
  float max_cells;    // grid.comp: the voxel arrays' capacity
  VEC3(bounds_hi);
  float exposure;     // tonemap.comp: factor on the linear image before the sRGB curve
  uint raster_width;  // trace.frag: fragments per row of the photon rectangle
  uint shared_visits; // gather.comp: a pixel one of whose gathers visits more photons than
                      // this goes to gather_shared.comp's narrow groups
  float keep;         // accumulate.comp: factor on the running sum before the image is added
  uint first;         // water.comp: the water surface; refit.comp: the level's first entry in
                      // the refit order
  uint wide_visits;   // gather.comp: ... and more than this, to its wide groups
  uint pad0;
  uint pad1;
  uint pad2;
};

CAUSTICS_END

#ifndef GLSL
namespace caustics {
static_assert(sizeof(BuildCounters) == 32 && sizeof(FrameStats) == 32);
static_assert(sizeof(GatherPoint) == 32 && offsetof(GatherPoint, weight) == 16);
static_assert(sizeof(SharedGathersHeader) == 80);
static_assert(sizeof(DispatchParams) == 80 && offsetof(DispatchParams, bounds_lo) == 16 &&
              offsetof(DispatchParams, bounds_hi) == 32 &&
              offsetof(DispatchParams, raster_width) == 48);
static_assert(BUCKET_CELLS == SCAN_BLOCK && RADIX_DIGITS == (1u << RADIX_BITS));
}  // namespace caustics
#endif

#endif  // CAUSTICS_GL_LAYOUT_H
