#include "gl/map_builder.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "gl/shaders/layout.h"

namespace caustics::gl {
namespace {

constexpr size_t kCounterWord = sizeof(uint32_t);

uint32_t bitonic_size(uint32_t photons) {
  return std::max<uint32_t>(std::bit_ceil(std::max<uint32_t>(photons, 1u)), BITONIC_TILE);
}

uint32_t scan_block_count(uint64_t count) {
  return group_count(count, SCAN_BLOCK);
}

std::string mib(uint64_t bytes) {
  return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

}  // namespace

// ---- Sizes and limits ------------------------------------------------------------------------

uint64_t MapBuilder::memory_bytes(uint32_t photons, uint64_t cells) {
  const uint64_t n = photons;
  const uint64_t buckets = (cells + BUCKET_CELLS - 1) / BUCKET_CELLS;
  const uint64_t tiles = group_count(n, RADIX_TILE);
  return n * sizeof(Photon)                             // sorted photons
         + n * 4 * 2                                    // sorted keys, ranks
         + uint64_t(bitonic_size(photons)) * 8 + n * 8  // pairs, pairs_out
         + cells * (sizeof(VoxelRange) + 4)             // voxels, cell counts
         + buckets * 4 * 3                              // marks, sums, touched list
         + tiles * RADIX_DIGITS * 4                     // radix table
         + (scan_block_count(std::max(tiles * RADIX_DIGITS, buckets)) + 1) * 4;
}

void MapBuilder::check_limits(const DeviceInfo& device, uint32_t photons, uint64_t cells) {
  auto refuse = [](const std::string& what) { throw InputError(what); };
  const uint64_t block = uint64_t(device.max_storage_block_size);
  const uint64_t max_groups = uint64_t(device.max_group_count[0]);
  auto check_block = [&](const char* name, uint64_t bytes) {
    if (bytes > block) {
      refuse(std::string(name) + " needs " + mib(bytes) + " in one storage buffer, more than " +
             "GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + mib(block) + ") of " + device.renderer);
    }
  };
  auto check_groups = [&](const char* name, uint64_t groups) {
    if (groups > max_groups) {
      refuse(std::string(name) + " needs " + std::to_string(groups) + " work groups, more than " +
             "GL_MAX_COMPUTE_WORK_GROUP_COUNT (" + std::to_string(max_groups) + ") of " +
             device.renderer);
    }
  };
  if (cells >= VOXEL_KEY_INVALID) {
    refuse("a voxel grid of " + std::to_string(cells) + " cells does not fit 32-bit voxel keys");
  }
  const std::string photon_note = "the photon map of " + std::to_string(photons) + " photons";
  check_block(photon_note.c_str(), uint64_t(photons) * sizeof(Photon));
  check_block("the bitonic sort's pairs", uint64_t(bitonic_size(photons)) * 8);
  const std::string voxel_note = "the voxel array of " + std::to_string(cells) + " cells";
  check_block(voxel_note.c_str(), cells * sizeof(VoxelRange));
  check_groups(photon_note.c_str(), group_count(photons, PHOTON_GROUP_SIZE));
  check_groups("the bitonic sort", uint64_t(bitonic_size(photons)) / 2 / BITONIC_GROUP_SIZE);
  check_groups("the counting sort's buckets", (cells + BUCKET_CELLS - 1) / BUCKET_CELLS);
}

// ---- Construction
// --------------------------------------------------------------------------------

MapBuilder::MapBuilder(uint32_t photon_capacity, uint64_t cell_count, uint32_t direct_buckets)
    : capacity_(photon_capacity),
      cell_count_(cell_count),
      buckets_(uint32_t((cell_count + BUCKET_CELLS - 1) / BUCKET_CELLS)),
      bitonic_capacity_(bitonic_size(photon_capacity)),
      radix_tiles_(group_count(photon_capacity, RADIX_TILE)),
      direct_buckets_(std::min(direct_buckets, 65535u)),
      sorted_photons_(size_t(photon_capacity) * sizeof(Photon)),
      sorted_keys_(size_t(photon_capacity) * 4),
      voxels_(size_t(cell_count) * sizeof(VoxelRange)),
      counters_(sizeof(BuildCounters)),
      pairs_(size_t(bitonic_capacity_) * 8),
      pairs_out_(size_t(photon_capacity) * 8),
      ranks_(size_t(photon_capacity) * 4),
      cell_counts_(size_t(cell_count) * 4),
      bucket_marks_(size_t(buckets_) * 4),
      bucket_sums_(size_t(buckets_) * 4),
      touched_(size_t(buckets_) * 4),
      scan_table_(size_t(radix_tiles_) * RADIX_DIGITS * 4),
      scan_blocks_((size_t(scan_block_count(
                        std::max<uint64_t>(uint64_t(radix_tiles_) * RADIX_DIGITS, buckets_))) +
                    1) *
                   4) {
  const char* steps = std::getenv("CAUSTICS_BUILD_STEPS");
  marks_on_ = steps != nullptr && std::string(steps) == "1";
  // The states the frames keep: every voxel empty, every count zero, no keys to reset.
  voxels_.fill_u32(0u);  // begin == end: empty
  cell_counts_.fill_u32(0u);
  sorted_keys_.fill_u32(VOXEL_KEY_INVALID);
  const BuildCounters start = {0u, 1u, 1u, 0u, 0u, 0u, 0u, 0u};
  counters_.upload(&start, sizeof start);
}

ComputeKernel& MapBuilder::kernel(const std::string& path, const Defines& defines) {
  std::string key = path;
  for (const Define& d : defines) key += " " + d.name + "=" + d.value;
  auto it = kernels_.find(key);
  if (it == kernels_.end()) it = kernels_.emplace(key, ComputeKernel(path, defines)).first;
  return it->second;
}

void MapBuilder::bind_all() const {
  sorted_photons_.bind_storage(BINDING_SORTED_PHOTONS);
  sorted_keys_.bind_storage(BINDING_SORTED_KEYS);
  voxels_.bind_storage(BINDING_VOXELS);
  counters_.bind_storage(BINDING_COUNTERS);
  (pairs_swapped_ ? pairs_out_ : pairs_).bind_storage(BINDING_PAIRS);
  (pairs_swapped_ ? pairs_ : pairs_out_).bind_storage(BINDING_PAIRS_OUT);
  bind_histogram();
}

void MapBuilder::bind_histogram() const {
  ranks_.bind_storage(BINDING_RANKS);
  cell_counts_.bind_storage(BINDING_CELL_COUNTS);
  bucket_marks_.bind_storage(BINDING_BUCKET_MARKS);
  touched_.bind_storage(BINDING_TOUCHED);
  counters_.bind_storage(BINDING_COUNTERS);
}

// ---- The frame
// -------------------------------------------------------------------------------------

void MapBuilder::begin(MapOrder order, SortMethod sort, uint32_t photons) {
  if (photons > capacity_) {
    throw InputError("map builder: " + std::to_string(photons) + " photons, capacity " +
                     std::to_string(capacity_));
  }
  if (order == MapOrder::lexicographic && sort == SortMethod::counting) {
    throw SettingError("sort", "the counting sort builds the voxel map only; the lexicographic "
                               "map needs radix or bitonic");
  }
  order_ = order;
  sort_ = sort;
  photons_ = photons;
  pairs_swapped_ = false;
  print_marks();
  mark("start");
  bind_all();
  if (order == MapOrder::voxel) {
    kernel("gl/shaders/voxel_reset.comp", {}).dispatch(group_count(capacity_, PHOTON_GROUP_SIZE));
    shader_write_barrier();
    mark("voxel_reset");
  }
  // Restart the per-frame counters (touched_buckets; valid_photons .. voxels_used), not the
  // indirect dispatch's constant y and z, nor keyed_photons.
  counters_.fill_u32(0u, offsetof(BuildCounters, touched_buckets), kCounterWord);
  counters_.fill_u32(0u, offsetof(BuildCounters, valid_photons), 3 * kCounterWord);
  mark("counter_clears");
  if (sort == SortMethod::counting) {
    bucket_marks_.fill_u32(0u);
    bucket_sums_.fill_u32(0u);
    mark("bucket_clears");
  }
}

void MapBuilder::mark(const char* step) {
  if (!marks_on_) return;
  if (marks_used_ == mark_queries_.size()) {
    GLuint id = 0;
    glCreateQueries(GL_TIMESTAMP, 1, &id);
    mark_queries_.emplace_back(id);
    mark_steps_.emplace_back();
  }
  glQueryCounter(mark_queries_[marks_used_].id(), GL_TIMESTAMP);
  mark_steps_[marks_used_] = step;
  ++marks_used_;
}

void MapBuilder::print_marks() {
  if (!marks_on_ || marks_used_ < 2) {
    marks_used_ = 0;
    return;
  }
  std::string line = "caustics: build steps (ms):";
  GLuint64 before = 0;
  for (size_t i = 0; i < marks_used_; ++i) {
    GLuint64 t = 0;
    glGetQueryObjectui64v(mark_queries_[i].id(), GL_QUERY_RESULT, &t);
    if (i > 0) {
      char value[32];
      std::snprintf(value, sizeof value, " %.4f", double(t - before) * 1e-6);
      line += " " + mark_steps_[i] + value;
    }
    before = t;
  }
  std::fprintf(stderr, "%s\n", line.c_str());
  marks_used_ = 0;
}

void MapBuilder::compile(MapOrder order, SortMethod sort) {
  if (order == MapOrder::lexicographic && sort == SortMethod::counting) return;  // begin() refuses
  const Defines lexicographic =
      order == MapOrder::lexicographic ? Defines{{"LEXICOGRAPHIC"}} : Defines{};
  if (order == MapOrder::voxel) kernel("gl/shaders/voxel_reset.comp", {});
  for (const char* stage : {"0", "1", "2"}) kernel("gl/shaders/scan.comp", {{"SCAN_STAGE", stage}});
  switch (sort) {
    case SortMethod::counting:
      kernel("gl/shaders/photon_keys.comp", {{"COUNTING_SORT"}});
      for (const char* stage : {"0", "1"}) bucket_kernel(stage);
      kernel("gl/shaders/count_scatter.comp", {});
      return;
    case SortMethod::radix:
      kernel("gl/shaders/radix_sort.comp", {{"RADIX_STAGE", "0"}});
      kernel("gl/shaders/radix_sort.comp", {{"RADIX_STAGE", "1"}});
      break;
    case SortMethod::bitonic:
      for (const char* stage : {"0", "1", "2"}) {
        kernel("gl/shaders/bitonic_sort.comp", {{"BITONIC_STAGE", stage}});
      }
      break;
  }
  kernel("gl/shaders/photon_keys.comp", lexicographic);
  kernel("gl/shaders/voxel_fill.comp", lexicographic);
}

void MapBuilder::compute_keys() {
  Defines defines;
  if (sort_ == SortMethod::counting) defines.push_back({"COUNTING_SORT"});
  if (order_ == MapOrder::lexicographic) defines.push_back({"LEXICOGRAPHIC"});
  const uint32_t pairs = sort_ == SortMethod::bitonic ? bitonic_capacity_ : photons_;
  const uint32_t invocations = sort_ == SortMethod::counting ? photons_ : pairs;
  DispatchParams params{};
  params.count = pairs;
  mark("pass_1");
  kernel("gl/shaders/photon_keys.comp", defines)
      .dispatch(params, group_count(invocations, PHOTON_GROUP_SIZE));
  shader_write_barrier();
  mark("keys");
}

void MapBuilder::sort() {
  // Pass 1 ends here, unless compute_keys() marked it and the keys after it.
  if (marks_used_ == 0 || mark_steps_[marks_used_ - 1] != "keys") mark("pass_1");
  switch (sort_) {
    case SortMethod::counting: {
      // Photons per touched bucket, their scan over all buckets (a few thousand words), then
      // the voxel ranges of each touched bucket.
      DispatchParams grid_cells{};
      grid_cells.count = uint32_t(cell_count_);
      bucket_sums_.bind_storage(BINDING_BUCKET_SUMS);
      bucket_pass("0", grid_cells);
      shader_write_barrier();
      mark("bucket_sums");
      exclusive_scan(bucket_sums_, buckets_);
      copy_buffer(scan_blocks_, size_t(scan_block_count(buckets_)) * 4, counters_,
                  offsetof(BuildCounters, valid_photons), kCounterWord);
      mark("total_copy");
      bind_all();
      bucket_sums_.bind_storage(BINDING_BUCKET_SUMS);
      bucket_pass("1", grid_cells);
      shader_write_barrier();
      mark("voxel_ranges");
      break;
    }
    case SortMethod::radix:
      sort_radix();
      break;
    case SortMethod::bitonic:
      sort_bitonic();
      break;
  }
}

// count_buckets.comp's stage: over every bucket of the grid where they fit one dispatch
// (EVERY_BUCKET), else over those on the touched list.
ComputeKernel& MapBuilder::bucket_kernel(const char* stage) {
  Defines defines{{"BUCKET_STAGE", stage}};
  if (every_bucket()) defines.push_back({"EVERY_BUCKET"});
  return kernel("gl/shaders/count_buckets.comp", defines);
}

// A pass of count_buckets.comp over the buckets that hold photons: a group for each bucket of
// the grid, or for each on the touched list (an indirect dispatch), as bucket_kernel says.
void MapBuilder::bucket_pass(const char* stage, const DispatchParams& params) {
  if (every_bucket()) {
    bucket_kernel(stage).dispatch(params, buckets_);
  } else {
    bucket_kernel(stage).dispatch_indirect(params, counters_,
                                           offsetof(BuildCounters, touched_buckets));
  }
}

uint32_t MapBuilder::radix_key_bits() const {
  // Voxel keys are below cell_count and invalid ones all ones: bit_width(cell_count) bits
  // order them. Lexicographic keys use all 32.
  if (order_ == MapOrder::lexicographic) return 32;
  return std::max<uint32_t>(1, uint32_t(std::bit_width(cell_count_)));
}

void MapBuilder::sort_radix() {
  const uint32_t tiles = group_count(photons_, RADIX_TILE);
  const uint32_t table = tiles * RADIX_DIGITS;
  ComputeKernel& histogram = kernel("gl/shaders/radix_sort.comp", {{"RADIX_STAGE", "0"}});
  ComputeKernel& scatter = kernel("gl/shaders/radix_sort.comp", {{"RADIX_STAGE", "1"}});
  DispatchParams digit{};
  digit.count = photons_;
  for (uint32_t shift = 0; shift < radix_key_bits(); shift += RADIX_BITS) {
    digit.shift = shift;
    bind_all();
    scan_table_.bind_storage(BINDING_SCAN_DATA);
    histogram.dispatch(digit, tiles);
    shader_write_barrier();
    mark("radix_histogram");
    exclusive_scan(scan_table_, table);
    bind_all();
    scan_table_.bind_storage(BINDING_SCAN_DATA);
    scatter.dispatch(digit, tiles);
    shader_write_barrier();
    mark("radix_scatter");
    pairs_swapped_ = !pairs_swapped_;
  }
  bind_all();
}

void MapBuilder::sort_bitonic() {
  const uint32_t n = bitonic_capacity_;
  const uint32_t tiles = n / BITONIC_TILE;
  kernel("gl/shaders/bitonic_sort.comp", {{"BITONIC_STAGE", "0"}}).dispatch(tiles);
  shader_write_barrier();
  ComputeKernel& global_step = kernel("gl/shaders/bitonic_sort.comp", {{"BITONIC_STAGE", "1"}});
  ComputeKernel& local_merge = kernel("gl/shaders/bitonic_sort.comp", {{"BITONIC_STAGE", "2"}});
  DispatchParams step{};
  for (uint32_t k = 2 * BITONIC_TILE; k <= n; k <<= 1) {
    step.k = k;
    for (uint32_t j = k / 2; j >= BITONIC_TILE; j >>= 1) {
      step.j = j;
      global_step.dispatch(step, n / 2 / BITONIC_GROUP_SIZE);
      shader_write_barrier();
    }
    local_merge.dispatch(step, tiles);
    shader_write_barrier();
  }
  mark("bitonic_sort");
}

void MapBuilder::fill() {
  if (sort_ == SortMethod::counting) {
    // (At least one group: its first invocation sets the keys' count for the next reset.)
    kernel("gl/shaders/count_scatter.comp", {})
        .dispatch(group_count(std::max(photons_, 1u), PHOTON_GROUP_SIZE));
  } else {
    Defines defines;
    if (order_ == MapOrder::lexicographic) defines.push_back({"LEXICOGRAPHIC"});
    kernel("gl/shaders/voxel_fill.comp", defines)
        .dispatch(group_count(photons_, PHOTON_GROUP_SIZE));
  }
  shader_write_barrier();
  mark("fill");
  if (order_ == MapOrder::voxel && sort_ != SortMethod::counting) {
    // The next voxel build resets the voxels of these keys (count_scatter.comp sets the count
    // itself: a copy after a barrier took 0.02 ms on the H100).
    copy_buffer(counters_, offsetof(BuildCounters, valid_photons), counters_,
                offsetof(BuildCounters, keyed_photons), kCounterWord);
    mark("keys_copy");
  }
}

void MapBuilder::publish_photon_count(const Buffer& frame_block) const {
  copy_buffer(counters_, offsetof(BuildCounters, valid_photons), frame_block,
              offsetof(FrameParams, photon_count), kCounterWord);
}

void MapBuilder::bind_for_gather() const {
  sorted_photons_.bind_storage(BINDING_PHOTONS);
  voxels_.bind_storage(BINDING_VOXELS);
}

BuildCounters MapBuilder::read_counters() const {
  return counters_.read<BuildCounters>(1)[0];
}

// ---- Exclusive scan
// ---------------------------------------------------------------------------------

void MapBuilder::exclusive_scan(const Buffer& data, uint32_t count) {
  const uint32_t blocks = scan_block_count(count);
  DispatchParams elements{};
  elements.count = count;
  DispatchParams block_sums{};
  block_sums.count = blocks;
  data.bind_storage(BINDING_SCAN_DATA);
  scan_blocks_.bind_storage(BINDING_SCAN_BLOCKS);
  kernel("gl/shaders/scan.comp", {{"SCAN_STAGE", "0"}}).dispatch(elements, blocks);
  shader_write_barrier();
  mark("scan_0");
  scan_blocks_.bind_storage(BINDING_SCAN_DATA);  // stage 1 scans the block sums themselves
  kernel("gl/shaders/scan.comp", {{"SCAN_STAGE", "1"}}).dispatch(block_sums, 1);
  shader_write_barrier();
  mark("scan_1");
  data.bind_storage(BINDING_SCAN_DATA);
  kernel("gl/shaders/scan.comp", {{"SCAN_STAGE", "2"}}).dispatch(elements, blocks);
  shader_write_barrier();
  mark("scan_2");
}

}  // namespace caustics::gl
