// Passes 2 and 3 on the GPU: the photon map put in gather order, and the voxel array.
//
// Three sorts, selectable:
//   counting: a histogram of the voxel keys (atomics), a prefix sum, a scatter. It gives each
//             voxel's range directly, so no separate fill pass. Work follows the photons, not
//             the grid: voxels are grouped in buckets and only buckets that hold photons are
//             scanned; the counts are cleared as they are read, and the next frame empties only
//             the voxels this one filled. Not stable: photons of one voxel come in any order.
//   radix:    LSD radix sort of (key, index) pairs, RADIX_BITS per pass, as many passes as the
//             key range needs (the paper's "better choice"); stable.
//   bitonic:  the paper's sort, O(n log^2 n), over the pairs padded to a power of two.
// The comparison sorts are followed by the paper's first/last fill (voxel_fill.comp).
//
// Everything stays on the GPU: the gather's photon count is copied into the frame block by the
// GPU (publish_photon_count), never read back.
//
// A diagnosis, with CAUSTICS_BUILD_STEPS=1 in the environment: a GL_TIMESTAMP after each of the
// build's commands (a dispatch, a clear, a copy), and at the next frame's begin() one line on
// stderr with each step's milliseconds since the one before. Off, it costs nothing.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/names.h"
#include "gl/context.h"
#include "gl/kernel.h"
#include "gl/objects.h"
#include "gl/shaders/layout.h"

namespace caustics::gl {


// Which order the map is built in: by voxel (GATHER_VOXEL) or by x (GATHER_LEXICOGRAPHIC).
enum class MapOrder : uint32_t { voxel, lexicographic };

class MapBuilder {
 public:
  // Buffers for up to `photon_capacity` photons over a grid of `cell_count` voxels. Programs
  // are compiled on first use. check_limits() first. The counting sort's bucket passes take a
  // group for every bucket of the grid where it has at most `direct_buckets` (GL guarantees
  // 65,535 groups in x), else one for each bucket that holds photons (an indirect dispatch).
  MapBuilder(uint32_t photon_capacity, uint64_t cell_count, uint32_t direct_buckets = 65535u);

  // Bytes of GPU memory the builder allocates for these sizes.
  static uint64_t memory_bytes(uint32_t photons, uint64_t cells);
  // Throws InputError naming the limit and the numbers where these sizes exceed the device's
  // limits (storage block size, work-group counts).
  static void check_limits(const DeviceInfo& device, uint32_t photons, uint64_t cells);

  // One frame, in this order, with FRAME and the traced map (BINDING_PHOTONS) bound, and
  // FRAME.emitted_photons == `photons`:
  //   begin();  [pass 1 with COUNT_PHOTONS, binding its buffers: fused with the histogram]
  //   compute_keys() unless pass 1 counted;  sort();  fill();  publish_photon_count().
  void begin(MapOrder order, SortMethod sort, uint32_t photons);
  // Compiles the programs of this order and sort now, so that a timed frame does not.
  void compile(MapOrder order, SortMethod sort);
  // Binds what count_photon() (build.glsl) writes, for a pass 1 that counts as it traces.
  void bind_histogram() const;
  void compute_keys();
  void sort();
  void fill();
  // FrameParams.photon_count in `frame_block` = the valid photons (a GPU-side copy).
  void publish_photon_count(const Buffer& frame_block) const;

  // Binds the map in gather order (BINDING_PHOTONS) and the voxel array (BINDING_VOXELS).
  void bind_for_gather() const;

  // The results, for tests and readback.
  const Buffer& sorted_photons() const { return sorted_photons_; }
  const Buffer& sorted_keys() const { return sorted_keys_; }
  const Buffer& voxels() const { return voxels_; }
  BuildCounters read_counters() const;  // synchronising: valid photons, voxels used
  uint64_t cell_count() const { return cell_count_; }
  uint32_t photon_capacity() const { return capacity_; }

 private:
  ComputeKernel& kernel(const std::string& path, const Defines& defines);
  void exclusive_scan(const Buffer& data, uint32_t count);  // in place; total at scan_total()
  ComputeKernel& bucket_kernel(const char* stage);                    // count_buckets.comp's
  void bucket_pass(const char* stage, const DispatchParams& params);  // ... dispatched
  bool every_bucket() const { return buckets_ <= direct_buckets_; }
  void mark(const char* step);  // CAUSTICS_BUILD_STEPS: a time stamp after the commands so far
  void print_marks();           // ... and the last frame's steps, on stderr
  void sort_radix();
  void sort_bitonic();
  void bind_all() const;
  uint32_t radix_key_bits() const;

  uint32_t capacity_;
  uint64_t cell_count_;
  uint32_t buckets_;
  uint32_t bitonic_capacity_;  // power of two >= capacity, >= BITONIC_TILE
  uint32_t radix_tiles_;
  uint32_t direct_buckets_;

  MapOrder order_ = MapOrder::voxel;
  SortMethod sort_ = SortMethod::counting;
  uint32_t photons_ = 0;
  bool pairs_swapped_ = false;  // radix: the sorted pairs ended in pairs_out_

  Buffer sorted_photons_;
  Buffer sorted_keys_;
  Buffer voxels_;
  Buffer counters_;
  Buffer pairs_;
  Buffer pairs_out_;
  Buffer ranks_;
  Buffer cell_counts_;
  Buffer bucket_marks_;
  Buffer bucket_sums_;
  Buffer touched_;
  Buffer scan_table_;   // radix: digit histograms of the tiles
  Buffer scan_blocks_;  // per-block sums of a scan, their total after them

  std::map<std::string, ComputeKernel> kernels_;  // by path and defines; references stay valid

  bool marks_on_ = false;            // CAUSTICS_BUILD_STEPS
  std::vector<Query> mark_queries_;  // made as needed, reused each frame
  std::vector<std::string> mark_steps_;
  size_t marks_used_ = 0;
};

}  // namespace caustics::gl
