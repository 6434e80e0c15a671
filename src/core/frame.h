// What a frame of any backend reports: its passes' times and its counts. The CPU reference, the
// GL pipeline and the Renderer interface over both (src/render) share these.
#pragma once

#include <cstdint>
#include <string>

#include "core/image.h"
#include "core/settings.h"

namespace caustics {

// A frame's times per pass, ms: wall clock on the CPU, timer queries on the GPU.
struct PassTimes {
  double animate_ms = 0;  // before pass 1: moving animated geometry (water) and refitting the
                          // BVH; 0 where nothing moved
  double trace_ms = 0;   // pass 1 (GL counting sort: with the fused histogram)
  double sort_ms = 0;    // pass 2: keys and sort (counting: bucket sums, scan, ranges)
  double build_ms = 0;   // pass 3: the voxel array (counting: the scatter)
  double render_ms = 0;  // pass 4
  double gather_ms = 0;  // of pass 4, its gathers where they run as passes of their own (the
                         // GL backend's deferred gather); 0 where they run in the ray trees
  double total_ms = 0;   // first pass start to last pass end
};

struct FrameResult : PassTimes {
  Image image;               // empty where the frame was not read back
  uint32_t emitted = 0;      // photons traced
  uint32_t stored = 0;       // of those, stored on a diffuse surface
  uint32_t gathered = 0;     // in the gather's map (FrameParams.photon_count)
  uint64_t voxels_used = 0;  // voxels holding photons (voxel gather)
  VoxelGrid grid;            // the voxel gather's grid (voxel gather only)
  GridLoss outside;          // the stored photons that grid left out
};

// The GL pass 4's gather thresholds by default, for PipelineOptions and gl::FrameOptions alike:
// a pixel with a gather visiting more photons than the first is shared by a narrow work group
// (32 invocations), one visiting more than the second by a wide one (256). Measured on an H100
// (docs/benchmarks.md, "Gathers shared by a warp").
inline constexpr uint32_t kDefaultSharedGatherVisits = 128;
inline constexpr uint32_t kDefaultWideGatherVisits = 16384;
// The most planes of one point per pixel the GL pass 4 keeps for its deferred gathers
// (gl::FrameOptions::gather_planes): with the overflow's plane 9 x 32 bytes a pixel, 600 MB at
// 1920 x 1080.
inline constexpr uint32_t kDefaultGatherPlanes = 8;

// The GL backend's deferred gather in the last frame: the pixels whose gathers narrow and wide
// work groups shared (listed; those past a full list are not counted), and the rest, whose
// gathers one invocation each made; the planes of one point per pixel that held each pixel's
// first points, and whether the ray trees chained the later ones (render.comp's DEFERRED_GATHER)
// or counted them (DEFERRED_PLANES); with planes only, the pixels whose ray trees met more
// points than the planes hold (traced a second time for the others, DEFERRED_TAIL); and the
// pixels with a point that found the overflow full (traced again, gathering inline).
struct SharedGatherCounts {
  uint32_t narrow = 0;
  uint32_t wide = 0;
  uint32_t planes = 0;
  bool chained = false;
  uint32_t past_planes = 0;
  uint32_t retraced = 0;
};

// A GL program compiled and linked (gl/shader_loader.h): its source (the path, or both stages',
// and the defines) and the wall time of the compile and link calls, to the link status. A
// driver that keeps a shader cache (NVIDIA's) answers from it on later runs.
struct ProgramBuild {
  std::string what;
  double ms = 0.0;
};

// The work of pass 4, counted by the CPU reference on its own frame of the same scene and
// settings (cpu::count_pass4_work): what the algorithm asks of any backend, to set beside a
// backend's pass-4 time (bytes per second against the memory's bandwidth, photons visited per
// second). The GPU's photon map differs from the CPU's by a few grazing photons only.
struct Pass4Work {
  uint64_t pixels = 0;
  uint64_t rays = 0;          // camera-path segments traced: the nodes of the pixels' ray trees
  uint64_t shadow_rays = 0;   // towards the lights, from the diffuse hits
  uint64_t gathers = 0;       // diffuse hits whose caustic was gathered
  uint64_t visited = 0;       // photons the gathers read (brute: all; voxel: the 9 runs)
  uint64_t within = 0;        // of those, within eps: the ones that add to the sum
  uint64_t voxel_reads = 0;   // VoxelRange entries read (voxel gather)
  uint64_t search_reads = 0;  // photons read by the binary searches (lexicographic gather)
  // The traversals of camera and shadow rays: BVH node boxes tested, and primitives (shapes,
  // triangles; not the planes, tested before the BVH) tested.
  uint64_t node_tests = 0;
  uint64_t primitive_tests = 0;
  // The metaball walk (shared/intersect.h's intersect_metaballs) of those rays: the rays that
  // reach a metaball shape's box, those of them its peak bound turns away, the segments walked
  // where some blob contributes, those of them with one blob alone (solved as its iso sphere),
  // the Bernstein steps of the others' root searches, and the iterations of their root polish.
  uint64_t metaball_tests = 0;
  uint64_t metaball_culled = 0;
  uint64_t metaball_segments = 0;
  uint64_t sphere_segments = 0;
  uint64_t bernstein_steps = 0;
  uint64_t polish_steps = 0;
  // Photons visited per gather: the median, the 99th percentile and the most.
  double visited_p50 = 0, visited_p99 = 0;
  uint64_t visited_max = 0;
  // Gathers past a pixel's second (its third diffuse point and on), which the GL backend's
  // deferred gather keeps in its overflow (gl/shaders/layout.h's GatherPoint), and the photons
  // the heaviest of them visits.
  uint64_t late_gathers = 0;
  uint64_t late_visited_max = 0;
  // Pixels by the diffuse points their ray trees meet (the gathers they make): [k] counts the
  // pixels with k points, the last entry those with kPointBins - 1 or more. What the deferred
  // gather's planes of one point a pixel must hold, and how many pixels go past them.
  static constexpr size_t kPointBins = 9;
  uint64_t pixels_by_points[kPointBins] = {};

  // Bytes the gathers read, as laid out (32-byte Photon, 8-byte VoxelRange): the traffic a
  // perfect cache would leave, not what a GPU's caches actually move.
  uint64_t gather_bytes() const {
    return (visited + search_reads) * sizeof(Photon) + voxel_reads * sizeof(VoxelRange);
  }
};

}  // namespace caustics
