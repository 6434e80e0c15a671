// The GL backend as the CLI, the benchmark and the viewer use it: an availability probe, and a
// renderer that runs the paper's four passes as compute shaders, every frame, with nothing read
// back between them.
//
//   gl::HeadlessContext::create({})   (or a window's context, current)
//   gl::Renderer renderer(scene, settings);       // checks the GPU's limits, then allocates
//   FrameResult r = renderer.render_frame({.sort = SortMethod::counting});
//
// A viewer instead calls update() with the moved scene, then submit_frame(), which waits for
// nothing; the pass times of earlier frames come from poll_times() as their queries complete.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/frame.h"
#include "core/image.h"
#include "core/scene.h"
#include "core/settings.h"
#include "gl/context.h"
#include "gl/external_builder.h"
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

// The passes that trace a scene of at most MAX_FLAT_PRIMITIVES bounded shapes and no mesh test
// its shapes one by one, without the BVH (shared/intersect.h's SCENE_FLAT_PRIMITIVES): how
// many, or -1 where they walk the BVH.
int64_t flat_primitive_count(const Scene& scene);

// The ray stack pass 4 is compiled with for paths of `max_depth` segments (shared/trace.h's
// TRACE_STACK_SIZE, which needs max_depth + 1): 6, 9 or 17 entries, so that a depth within one
// of those needs no new compile. The stack lives in local memory, and its size, used or not,
// sets pass 4's speed: 17 entries at depth 5 made the room with the vase's pass 4 twice as slow.
uint32_t trace_stack_size(uint32_t max_depth);

struct FrameOptions {
  SortMethod sort = SortMethod::counting;  // voxel gather: any; lexicographic: radix or bitonic
  // GATHER_*, instead of the settings' (same scene and sizes).
  std::optional<uint32_t> gather = std::nullopt;
  bool fuse_histogram = true;  // counting sort: pass 1 builds the histogram as it traces
  bool read_image = true;      // copy the image back into FrameResult::image
  bool raster = false;  // passes 1 and 4 as fragment shaders over PX x PY and W x H rectangles,
                        // the paper's structure (the same shader functions; slower on GPUs
                        // with few graphics units)
  // Passes 2 and 3 by this builder instead of the GL ones (`sort` and `fuse_histogram` are then
  // unused): the OpenCL engine, through src/interop. Voxel gather only; sized for this
  // renderer's photons and grid(). Not owned.
  ExternalBuilder* external = nullptr;
  // Compute pass 4: the gathers in passes of their own after the ray trees (render.comp's
  // DEFERRED_GATHER), where a pixel with a gather visiting more than `shared_gather_visits`
  // photons has its gathers shared by a work group (0: every pixel's are; UINT32_MAX: none's):
  // a wide group (gl/shaders/layout.h) where one visits more than `wide_gather_visits` too
  // (0: every shared pixel's), else a narrow one. False: each gather is made where its ray
  // tree meets the diffuse surface, in the ray-tree pass.
  bool deferred_gather = true;
  uint32_t shared_gather_visits = kDefaultSharedGatherVisits;
  uint32_t wide_gather_visits = kDefaultWideGatherVisits;
  // At most this many pixels listed for shared gathers, the rest gathered by one invocation
  // each (0: the device's limit on work groups, which is what a frame needs). For tests.
  uint32_t shared_gather_list = 0;
  // At most this many gather points in the overflow (a pixel's points past GATHER_SLOTS), the
  // pixels of the rest traced again (the default: GATHER_OVERFLOW_PLANES per pixel). For
  // tests.
  uint32_t gather_overflow = UINT32_MAX;
  // At most this many planes of one point per pixel for the deferred gather's points
  // (render.comp's DEFERRED_PLANES): the renderer keeps as many as the most points a pixel had
  // in its frames so far (GATHER_SLOTS + GATHER_OVERFLOW_PLANES at first; a frame whose pixels
  // have more traces those again, DEFERRED_TAIL), within the device's storage-block limit.
  // Where a pixel needed more, or at GATHER_SLOTS or fewer, the ray trees
  // chain a pixel's points past GATHER_SLOTS in the overflow (DEFERRED_GATHER), a kernel whose
  // code for the chain slows every ray tree (docs/benchmarks.md, "Planes for every point").
  uint32_t gather_planes = kDefaultGatherPlanes;
};

// FrameResult (core/frame.h): its image is empty unless FrameOptions::read_image, and with an
// external builder voxels_used is 0 (not counted: read_voxels() has them).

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

  // Issues the four passes and returns without waiting or reading anything back (a viewer's
  // frame, overlapping the GPU's work on earlier ones). FrameOptions::read_image is ignored.
  void submit_frame(const FrameOptions& options = {});
  // The times of the latest submitted frame whose timer queries have completed, if one has
  // since the last call; never waits. Times of frames more than kTimedFrames behind are lost.
  std::optional<PassTimes> poll_times();
  static constexpr int kTimedFrames = 4;

  // Whether update() can take this scene and these settings: the allocations are sized by the
  // photon grids, the voxel capacity (--max-voxels; with GRID_BOUNDS the bounds' grid: bounds
  // and eps), the grid mode and the scene's array lengths, so a change of any of these needs a
  // new Renderer.
  bool accepts(const Scene& scene, const RenderSettings& settings) const;
  // Takes the scene's values (moved blobs and lights, the camera, materials) and the settings'
  // kernel, depth, gather, flags, seed and image size for the next frames, without re-creating
  // anything but the image where its size changed. InputError where !accepts() or a new image
  // size exceeds the limits.
  void update(const Scene& scene, const RenderSettings& settings);

  // Readback of the last frame's buffers (synchronising; for tests).
  std::vector<Photon> read_traced_photons() const;  // pass 1's map, in emission order
  std::vector<Photon> read_gather_map() const;      // the map pass 4 read, in its order
  // The last deferred gather's points past its pixels' GATHER_SLOTS that asked for a place in
  // the overflow (a pixel with one past FrameOptions::gather_overflow is traced again, with its
  // gathers inline: render.comp's RETRACE_LIST); 0 where no frame deferred its gathers.
  uint32_t read_gather_overflow() const;
  // The last frame's shared gathers (SharedGatherCounts); empty where it did not defer its
  // gathers.
  std::optional<SharedGatherCounts> read_shared_gathers() const;
  std::vector<VoxelRange> read_voxels() const;      // the voxel array over frame_grid()
  Image read_image() const;

  // The rgba32f image pass 4 writes (row 0 = the top row), for a viewer to draw without a
  // readback.
  GLuint image_texture() const;

  const DeviceInfo& device() const { return device_; }
  const FrameParams& frame_params() const { return frame_; }
  // The grid the voxel arrays are sized for (voxel_capacity() cells): with GRID_BOUNDS every
  // frame's grid; with GRID_PHOTONS each frame lays its own, of at most as many cells, on the
  // GPU (frame_grid() reads it back).
  const VoxelGrid& grid() const { return grid_; }
  uint64_t voxel_capacity() const { return sizes_.cells; }
  VoxelGrid frame_grid() const;  // the last frame's grid (synchronising)
  uint32_t photon_capacity() const { return frame_.emitted_photons; }

  // Bytes of GPU memory a renderer of these sizes allocates.
  static uint64_t memory_bytes(uint32_t photons, uint64_t cells, uint32_t width, uint32_t height);
  // The checks the constructor makes; throws InputError.
  static void check_limits(const DeviceInfo& device, uint32_t photons, uint64_t cells,
                           uint32_t width, uint32_t height, uint32_t gather);

 private:
  struct Gpu;
  // What the allocations are sized by (see accepts()).
  struct Sizes {
    uint32_t photons = 0;
    uint32_t raster_width = 0;  // rasterised pass 1: the photon rectangle's width (PX)
    size_t shapes = 0, materials = 0, blobs = 0, lights = 0, vertices = 0, prims = 0, nodes = 0;
    // The scene's shape and material types (shared/types.h's SCENE_SHAPE_TYPES and
    // SCENE_MATERIAL_TYPES): the passes that trace are compiled for them.
    uint32_t shape_types = 0, material_types = 0;
    int64_t flat_prims = -1;   // flat_primitive_count
    uint32_t trace_stack = 0;  // trace_stack_size: pass 4's TRACE_STACK_SIZE
    uint32_t grid_mode = GRID_PHOTONS;
    uint64_t cells = 0;  // voxel capacity
    vec3 grid_origin{0.0f};  // GRID_BOUNDS only: its fixed grid
    float eps = 0.0f;
    uvec3 grid_dims{0u};
    bool operator==(const Sizes&) const = default;
  };
  static Sizes sizes_of(const Scene& scene, const RenderSettings& settings);
  void prepare_builder(uint32_t gather);
  void prepare_raster();
  Defines scene_defines(Defines defines = {}) const;  // `defines` and the scene's types
  void prepare_deferred_gather(uint32_t planes);  // for DEFERRED_PLANES, or the chain
  void learn_planes();  // the most points a pixel had, from the frames whose counts are back
  void allocate_image(uint32_t width, uint32_t height);
  void animate(const FrameParams& frame);  // animated geometry to the frame's time
  PassTimes read_times(int slot, bool wait) const;  // of timed frame `slot`
  DeviceInfo device_;
  Sizes sizes_;
  VoxelGrid grid_;
  vec3 bounds_lo_{0.0f}, bounds_hi_{0.0f};  // the scene's, where grid.comp cuts a box down
  uint32_t raster_width_ = 0;   // rasterised pass 1: the photon rectangle's width (PX) ...
  uint32_t raster_height_ = 0;  // ... and height (PY)
  uint64_t submitted_ = 0;      // frames submitted so far
  uint64_t unpolled_ = 0;       // the first frame whose times poll_times() has not returned
  uint32_t last_gather_ = GATHER_NONE;
  ExternalBuilder* last_external_ = nullptr;  // the last frame's, for read_gather_map/voxels
  bool last_deferred_ = false;                // the last frame deferred its gathers
  FrameParams frame_{};
  std::unique_ptr<Gpu> gpu_;
};

}  // namespace caustics::gl
