// The OpenCL engine of passes 2 and 3, as the paper divides the work: the photon map's voxel sort
// and the voxel array run as OpenCL kernels, between the GLSL passes that trace the photons and
// render. Three sorts, each giving exactly the CPU reference's map (cpu::sort_by_voxel: stable by
// voxel key, invalid photons last in their input order) and voxel array (cpu::build_voxel_array):
//   bitonic:  the paper's, O(n log^2 n), over (key, index) pairs padded to a power of two, then
//             the paper's first/last fill.
//   radix:    LSD radix sort of the pairs, 4 bits per pass, as many passes as the grid's cell
//             count needs (the paper's "better choice"), then the same fill.
//   counting: a histogram of the keys over the cells, its prefix sum (the voxel ranges
//             directly, no fill) and a scatter made stable by ordering each voxel's run by
//             index, which costs the square of the photons per voxel (see counting.cl).
// docs/opencl.md describes the kernels, the choice of device and the handover from GL.
#pragma once

#include <CL/cl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cl/device.h"
#include "core/names.h"
#include "core/settings.h"

namespace caustics::cl {

struct EngineOptions {
  DeviceSelector device;  // empty: the first GPU, else the first device
  // Extra context properties (pairs, without CL_CONTEXT_PLATFORM or the closing 0): a context
  // shared with GL (cl_khr_gl_sharing: CL_GL_CONTEXT_KHR, CL_EGL_DISPLAY_KHR), src/interop.
  std::vector<cl_context_properties> context_properties;
};

// Buffers on the engine's device that another API shares (src/interop): what enqueue_build reads
// and writes instead of the engine's own. The caller acquires and releases them around the build
// as their kind of sharing requires, on native().queue.
struct DeviceMap {
  cl_mem photons = nullptr;         // read: the traced map, `photons` Photon records
  cl_mem sorted_photons = nullptr;  // written: the map in gather order, as SortResult::photons
  cl_mem voxels = nullptr;          // written: grid.cell_count() VoxelRange runs into it
  cl_mem valid_count = nullptr;     // written: one uint, the gather's photon_count
  // Whether `voxels` holds just what this engine's last enqueue_build wrote into it (the same
  // buffer, written by nothing else since): the build then empties only the voxels that build
  // filled, instead of clearing the whole grid.
  bool voxels_kept = false;
};

// The engine's OpenCL objects, for code that shares buffers or events with it.
struct NativeHandles {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  cl_context context = nullptr;
  cl_command_queue queue = nullptr;  // in order, with profiling
};

// Device time of each stage in milliseconds, from OpenCL profiling events (command start to end).
struct StageTimes {
  double upload_ms = 0;  // the photon map, host to device
  double keys_ms = 0;    // voxel keys (formula 4)
  double sort_ms = 0;    // pass 2: the (key, index) pairs sorted
  double gather_ms = 0;  // the photons and keys moved into sorted order
  double voxels_ms = 0;  // pass 3: the voxel array (clear and fill, or the counting sort's ranges)
  double download_ms = 0;  // results read back
  double device_ms = 0;    // first command's start to last command's end, gaps included
  double build_ms() const { return keys_ms + sort_ms + gather_ms + voxels_ms; }  // passes 2 + 3

  struct Command {
    std::string name;  // a kernel's name, or "fill", "write", "read"
    unsigned calls = 0;
    double ms = 0;
  };
  std::vector<Command> commands;  // every command by name, in order of first use
};

// What sort_and_build copies back to the host (the valid count always).
struct Readback {
  bool map = true;     // photons and keys
  bool voxels = true;  // the voxel array
};

struct SortResult {
  std::vector<Photon> photons;     // gather order: valid photons by voxel, then the invalid ones
  std::vector<uint> keys;          // each photon's voxel key, VOXEL_KEY_INVALID for the invalid
  std::vector<VoxelRange> voxels;  // grid.cell_count() runs [begin, end) into `photons`
  uint valid_count = 0;            // photons with a voxel: the gather's photon_count
  StageTimes times;
};

// An OpenCL context, queue and built program on one device, with device buffers reused from call
// to call (they grow to the largest map seen). Not thread-safe; one call at a time.
class Engine {
 public:
  // Chooses the device (select_device), builds the kernels (once: drivers cache the binaries on
  // disk, so later processes start fast). Throws RuntimeError when there is no OpenCL platform
  // or the build fails, InputError when no device matches the selector.
  explicit Engine(const EngineOptions& options = {});
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  const DeviceInfo& device() const;

  // Passes 2 and 3 on `photons` (a traced map, as cpu::trace_photons gives it) over `grid`:
  // upload, keys, sort, gather, voxel array, readback of what `readback` asks for. Throws
  // InputError, naming the limit and the numbers, before allocating anything the device cannot
  // hold; RuntimeError when OpenCL fails.
  SortResult sort_and_build(const std::vector<Photon>& photons, const VoxelGrid& grid,
                            SortMethod kind, Readback readback = {});

  // The same passes on buffers that are on the device already (see DeviceMap), enqueued on
  // native().queue without waiting and with nothing copied to or from the host. The engine's
  // own buffers serve only as scratch. Limits and errors as sort_and_build's.
  void enqueue_build(const DeviceMap& map, uint32_t photons, const VoxelGrid& grid, SortMethod kind);
  // The checks enqueue_build and sort_and_build make on these sizes (a grid of `cells` voxels),
  // without allocating: InputError naming the limit and the numbers.
  void check_sizes(uint32_t photons, uint64_t cells, SortMethod kind) const;

  // The device times of the last enqueue_build or sort_and_build; waits for the queue.
  StageTimes last_times();

  NativeHandles native() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace caustics::cl
