// Passes 2 and 3 by another API between the GL passes: the paper's division of the frame, where
// OpenCL sorts the photon map and fills the voxel array (src/interop gives the OpenCL engine this
// shape). The renderer keeps passes 1 and 4:
//
//   pass 1 traces into traced_photons();  barrier;  build(photons, the frame's grid);
//   FrameParams.photon_count <- valid_count() (a GPU-side copy);  pass 4 gathers from
//   sorted_photons() at BINDING_PHOTONS and voxels() at BINDING_VOXELS.
//
// build() is called in the renderer's command stream: whatever it does to hand the map over and
// back (a fence, a semaphore, a copy through the host) happens between pass 1 and pass 4, so the
// frame's timer queries count it in the sort and build times. Voxel gather only
// (check_external_passes, core/settings.h).
#pragma once

#include <cstdint>
#include <string>

#include "core/settings.h"
#include "gl/objects.h"

namespace caustics::gl {

class ExternalBuilder {
 public:
  virtual ~ExternalBuilder() = default;

  // What pass 1 writes: room for the renderer's emitted photons.
  virtual const Buffer& traced_photons() const = 0;
  // Passes 2 and 3 on the first `photons` records of traced_photons(), whose writes pass 1 has
  // made visible (glMemoryBarrier with every bit), over `grid` (of at most the renderer's
  // voxel_capacity() cells). On return, GL commands issued next see the results. Throws
  // RuntimeError where the other API fails.
  virtual void build(uint32_t photons, const VoxelGrid& grid) = 0;

  // The results, for pass 4.
  virtual const Buffer& sorted_photons() const = 0;  // the map in gather order
  virtual const Buffer& voxels() const = 0;          // the grid's VoxelRange runs
  virtual const Buffer& valid_count() const = 0;     // one uint: the valid photons

  // One line for logs and the bench: "opencl counting on <device>, external_memory".
  virtual std::string describe() const = 0;
};

}  // namespace caustics::gl
