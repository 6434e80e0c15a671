// The GL backend as the CLI, the benchmark and the viewer use it: an availability probe, and a
// renderer that runs the paper's four passes as compute shaders, every frame, with nothing read
// back between them.
//
//   gl::HeadlessContext::create({})   (or a window's context, current)
//   gl::Renderer renderer(scene, settings);       // checks the GPU's limits, then allocates
//   gl::FrameResult r = renderer.render_frame({.sort = gl::SortMethod::counting});
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/scene.h"
#include "core/settings.h"
#include "gl/context.h"
#include "gl/map_builder.h"

namespace caustics::gl {

// Whether this machine can run the GL backend, without keeping a context.
struct Availability {
  bool available = false;
  bool software = false;  // a software rasteriser: correct but slow (auto picks the CPU then)
  std::string device;     // DeviceInfo::summary() where available
  std::string reason;     // why not, where not
};
Availability probe();

// The sort a gather method uses unless told otherwise: counting for the voxel map (the fastest),
// radix for the lexicographic one (counting sorts voxels only).
SortMethod default_sort(uint32_t gather);

struct FrameOptions {
  SortMethod sort = SortMethod::counting;  // voxel gather: any; lexicographic: radix or bitonic
  std::optional<uint32_t> gather;  // GATHER_*, instead of the settings' (same scene and sizes)
  bool fuse_histogram = true;      // counting sort: pass 1 builds the histogram as it traces
  bool read_image = true;          // copy the image back into FrameResult::image
  bool raster = false;  // passes 1 and 4 as fragment shaders over PX x PY and W x H rectangles,
                        // the paper's structure (the same shader functions; slower on GPUs
                        // with few graphics units)
};

// One frame, as cpu::FrameResult reports it. Times are GPU times from timer queries, ms.
struct FrameResult {
  Image image;            // empty unless FrameOptions::read_image
  uint32_t emitted = 0;   // photons traced
  uint32_t stored = 0;    // of those, stored on a diffuse surface
  uint32_t gathered = 0;  // in the gather's map (FrameParams.photon_count)
  uint64_t voxels_used = 0;
  double trace_ms = 0;   // pass 1 (with the fused histogram)
  double sort_ms = 0;    // pass 2: keys, sort (counting: bucket sums, scan, ranges)
  double build_ms = 0;   // pass 3: voxel fill (counting: the scatter)
  double render_ms = 0;  // pass 4
  double total_ms = 0;   // first pass start to last pass end
};

class Renderer {
 public:
  // For the current context. Throws InputError, before allocating anything, where the photon
  // map, the voxel grid or the image exceeds the GPU's limits (naming the limit and the
  // numbers); RuntimeError where a shader fails to compile. A frame with another gather than
  // the settings' allocates what that gather needs on first use, after the same checks.
  Renderer(const Scene& scene, const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Runs the four passes, waits for them, and reports their times.
  FrameResult render_frame(const FrameOptions& options = {});

  // Readback of the last frame's buffers (synchronising; for tests).
  std::vector<Photon> read_traced_photons() const;  // pass 1's map, in emission order
  std::vector<Photon> read_gather_map() const;      // the map pass 4 read, in its order
  std::vector<VoxelRange> read_voxels() const;      // the voxel array (after a voxel frame)
  Image read_image() const;

  // The rgba32f image pass 4 writes (row 0 = the top row), for a viewer to draw without a
  // readback.
  GLuint image_texture() const;

  const DeviceInfo& device() const { return device_; }
  const FrameParams& frame_params() const { return frame_; }

  // Bytes of GPU memory a renderer of these sizes allocates.
  static uint64_t memory_bytes(uint32_t photons, uint64_t cells, uint32_t width, uint32_t height);
  // The checks the constructor makes; throws InputError.
  static void check_limits(const DeviceInfo& device, uint32_t photons, uint64_t cells,
                           uint32_t width, uint32_t height, uint32_t gather);

 private:
  struct Gpu;
  void prepare_builder(uint32_t gather);
  void prepare_raster();
  DeviceInfo device_;
  uint64_t cells_ = 0;          // voxels of the grid
  uint32_t raster_width_ = 0;   // rasterised pass 1: the photon rectangle's width (PX) ...
  uint32_t raster_height_ = 0;  // ... and height (PY)
  uint32_t last_gather_ = GATHER_NONE;
  FrameParams frame_{};
  std::unique_ptr<Gpu> gpu_;
};

}  // namespace caustics::gl
