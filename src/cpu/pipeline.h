// The CPU reference pipeline: the paper's four passes, multithreaded, on the shared code of
// src/shared. It is the ground truth the GPU passes are tested against, and the renderer where
// no GPU is available.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <vector>

#include "core/frame.h"
#include "core/image.h"
#include "core/scene.h"
#include "core/settings.h"

namespace caustics::cpu {

// The scene's arrays (shared/types.h's CAUSTICS_SCENE_ARRAYS), uploaded as-is (a view, like
// the GPU's storage blocks).
SceneBuffers scene_buffers(const Scene& scene, const FrameParams& frame);

// Pass 1: one entry per emitted photon (frame.emitted_photons), invalid where the photon left
// the scene, was absorbed, or never met a specular surface (unless FRAME_STORE_DIRECT).
std::vector<Photon> trace_photons(const SceneBuffers& scene, unsigned threads);
// The same into `map`, whose memory a renderer keeps from frame to frame.
void trace_photons(const SceneBuffers& scene, unsigned threads, std::vector<Photon>& map);

// A photon map in gather order: the valid photons first, sorted, then the invalid ones.
struct SortedMap {
  std::vector<Photon> photons;
  std::vector<uint> keys;  // voxel keys (voxel sort) or empty (lexicographic)
  uint valid_count = 0;
};

// Pass 2: sort by voxel key (formula 4), a stable LSD radix sort of the photons that have a
// voxel; the others follow in the map's order.
SortedMap sort_by_voxel(const std::vector<Photon>& map, const VoxelGrid& grid, unsigned threads);
// The same into `out`, reusing its memory (and the scratch vectors') from the last frame.
struct SortScratch {
  std::vector<std::vector<uint>> part_keys, part_index, part_unkeyed;
  std::vector<uint> keys, order, next_keys, next_order;
};
void sort_by_voxel(const std::vector<Photon>& map, const VoxelGrid& grid, unsigned threads,
                   SortedMap& out, SortScratch& scratch);
// The lexicographic alternative: sort by (x, y, z).
SortedMap sort_lexicographic(const std::vector<Photon>& map, unsigned threads);

// The voxel array, in zeroed memory from calloc: a zero cell is an empty one, and pages that no
// photon's voxel falls in are never touched, so a 16M-cell grid (128 MB) costs what its
// photons cost, not what its size does.
class VoxelArray {
 public:
  explicit VoxelArray(uint64_t cells)
      : cells_(static_cast<VoxelRange*>(std::calloc(cells ? cells : 1, sizeof(VoxelRange)))),
        size_(cells) {
    if (!cells_) throw std::bad_alloc();
  }
  uint64_t size() const { return size_; }
  VoxelRange* data() { return cells_.get(); }
  const VoxelRange* data() const { return cells_.get(); }
  VoxelRange& operator[](uint64_t i) { return cells_.get()[i]; }
  const VoxelRange& operator[](uint64_t i) const { return cells_.get()[i]; }
  const VoxelRange* begin() const { return data(); }
  const VoxelRange* end() const { return data() + size_; }
  // Empties the cells of the first `count` of `keys` (keys past the end skipped): what a
  // frame's build set from its sorted map's valid photons, so that the next frame's build starts
  // from an empty array without touching the pages no photon's voxel falls in.
  void clear(const std::vector<uint>& keys, size_t count) {
    for (size_t i = 0; i < count && i < keys.size(); ++i)
      if (keys[i] < size_) cells_.get()[keys[i]] = VoxelRange{0u, 0u};
  }

 private:
  struct Free {
    void operator()(VoxelRange* p) const { std::free(p); }
  };
  std::unique_ptr<VoxelRange, Free> cells_;
  uint64_t size_;
};

// Pass 3: each voxel's run [begin, end) in the sorted map, filled as the paper does: every
// element looks at its neighbours' keys.
VoxelArray build_voxel_array(const std::vector<uint>& sorted_keys, uint64_t cell_count,
                             unsigned threads);
// The same into `voxels`, whose cells must be empty but for those of sorted_keys.
void fill_voxel_array(const std::vector<uint>& sorted_keys, unsigned threads, VoxelArray& voxels);

// The block mask of the dense grid `dims` (shared/voxel.h) from the first `count` of the sorted
// voxel keys: a bit for each block of 4^3 voxels that holds one of their photons. Pass 4 reads
// it before the voxel array (SceneBuffers::voxel_blocks).
void fill_voxel_blocks(const std::vector<uint>& sorted_keys, uint count, uvec3 dims,
                       std::vector<uint32_t>& blocks);

// Pass 4: ray trace the image, gathering the caustic at diffuse hits. `progress` (may be empty)
// is called with the fraction done.
Image render(const SceneBuffers& scene, unsigned threads,
             const std::function<void(double)>& progress = {});
// The same into `image` (resized to the frame's size where it differs; every pixel written).
void render(const SceneBuffers& scene, unsigned threads,
            const std::function<void(double)>& progress, Image& image);

// Passes 2 and 3 done by another engine (the OpenCL one: `--sort-engine opencl`): the traced
// map and the grid in; the map in voxel order, its keys and its voxel array out, in the CPU
// reference's layout, with the engine's own times (ms).
struct VoxelBuild {
  std::vector<Photon> photons;
  std::vector<uint> keys;
  std::vector<VoxelRange> voxels;
  uint valid_count = 0;
  double sort_ms = 0, build_ms = 0;
};
using VoxelBuilder = std::function<VoxelBuild(const std::vector<Photon>& map, const VoxelGrid& grid)>;

// The stored photons' bounding box (lo > hi where none is stored): where a GRID_PHOTONS frame
// lays its grid.
void stored_photon_box(const std::vector<Photon>& map, vec3& lo, vec3& hi);

// Passes 1-3 of a frame: the map in gather order and its voxel array, the SceneBuffers that
// pass 4 reads (pointing into these members and into the scene, which must outlive it), and
// the result's counts and pass 1-3 times. Movable: the views stay valid.
struct PreparedFrame {
  SceneBuffers buffers;
  std::vector<Photon> map;  // pass 1's, in emission order
  SortedMap sorted;
  SortScratch sort_scratch;
  VoxelArray voxels{0};
  bool voxels_from_sorted = false;  // voxels holds the runs of sorted.keys (to clear them)
  std::vector<uint32_t> voxel_blocks;  // the dense grid's block mask (fill_voxel_blocks)
  VoxelBuild external;  // passes 2-3 by the builder
  FrameResult result;
};
PreparedFrame prepare_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                            const VoxelBuilder& builder = {});
// The same into `f`, reusing the memory of its last frame: the map, the sort's arrays and the
// voxel array (whose last frame's cells are emptied, not the whole array): fresh memory costs
// a page fault at its first touch, and a new voxel array of the paper's 251^3 cells is 126 MB
// (docs/benchmarks.md, "The CPU frame").
void prepare_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                   const VoxelBuilder& builder, PreparedFrame& f);

// Pass 4's work on a prepared frame (src/cpu/pass4_work.cpp): pass 4 again, counting what it
// reads instead of shading. Slower than pass 4 itself.
Pass4Work count_pass4_work(const SceneBuffers& scene, unsigned threads);

// The whole frame (core/frame.h) with the wall-clock times of each pass. `builder`, where
// given, does passes 2 and 3 of a voxel-gather frame instead of the CPU.
FrameResult render_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                         const std::function<void(double)>& progress = {},
                         const VoxelBuilder& builder = {});

// What a renderer keeps from frame to frame: the prepared frame's buffers and the image.
struct FrameWorkspace {
  PreparedFrame frame;
  Image image;
};
// The whole frame in `workspace`: the result without its image, which is workspace.image.
FrameResult render_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                         const std::function<void(double)>& progress, const VoxelBuilder& builder,
                         FrameWorkspace& workspace);

}  // namespace caustics::cpu
