// What a frame of any backend reports: its passes' times and its counts. The CPU reference, the
// GL pipeline and the Renderer interface over both (src/render) share these.
#pragma once

#include <cstdint>

#include "core/image.h"
#include "core/settings.h"

namespace caustics {

// A frame's times per pass, ms: wall clock on the CPU, timer queries on the GPU.
struct PassTimes {
  double trace_ms = 0;   // pass 1 (GL counting sort: with the fused histogram)
  double sort_ms = 0;    // pass 2: keys and sort (counting: bucket sums, scan, ranges)
  double build_ms = 0;   // pass 3: the voxel array (counting: the scatter)
  double render_ms = 0;  // pass 4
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

}  // namespace caustics
