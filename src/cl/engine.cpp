#include "cl/engine.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <deque>
#include <map>
#include <utility>

#include "cl/clhpp.h"
#include "cl/program.h"
#include "core/error.h"

namespace caustics::cl {
namespace {

uint64_t groups_for(uint64_t items, uint64_t per_group) {
  return (items + per_group - 1) / per_group;
}

enum class Stage { upload, keys, sort, gather, voxels, download };

// The commands of one sort_and_build, and their device times once the queue has finished.
class Timeline {
 public:
  ocl::Event* add(Stage stage, std::string name) {
    entries_.push_back({stage, std::move(name), ocl::Event()});
    return &entries_.back().event;
  }

  StageTimes times() const {
    StageTimes t;
    cl_ulong first = ~cl_ulong(0), last = 0;
    std::map<std::string, size_t> command_index;
    for (const Entry& e : entries_) {
      cl_ulong start = e.event.getProfilingInfo<CL_PROFILING_COMMAND_START>();
      cl_ulong end = e.event.getProfilingInfo<CL_PROFILING_COMMAND_END>();
      first = std::min(first, start);
      last = std::max(last, end);
      double ms = double(end - start) * 1e-6;
      *stage_field(&t, e.stage) += ms;
      auto [it, added] = command_index.try_emplace(e.name, t.commands.size());
      if (added) t.commands.push_back({e.name, 0, 0.0});
      t.commands[it->second].calls += 1;
      t.commands[it->second].ms += ms;
    }
    if (!entries_.empty()) t.device_ms = double(last - first) * 1e-6;
    return t;
  }

 private:
  struct Entry {
    Stage stage;
    std::string name;
    ocl::Event event;
  };
  static double* stage_field(StageTimes* t, Stage stage) {
    switch (stage) {
      case Stage::upload:
        return &t->upload_ms;
      case Stage::keys:
        return &t->keys_ms;
      case Stage::sort:
        return &t->sort_ms;
      case Stage::gather:
        return &t->gather_ms;
      case Stage::voxels:
        return &t->voxels_ms;
      case Stage::download:
        return &t->download_ms;
    }
    return &t->sort_ms;
  }
  std::deque<Entry> entries_;  // a deque: add()'s pointers stay valid as entries are added
};

// A device buffer that grows to the largest size asked for and is reused below that.
class Scratch {
 public:
  const ocl::Buffer& at_least(const ocl::Context& context, uint64_t bytes) {
    bytes = std::max<uint64_t>(bytes, 4);  // OpenCL refuses empty buffers
    if (bytes > bytes_) {
      buffer_ = ocl::Buffer();  // free the old one first: both may not fit
      buffer_ = ocl::Buffer(context, CL_MEM_READ_WRITE, size_t(bytes));
      bytes_ = bytes;
      generation_ = ++allocations_;
    }
    return buffer_;
  }
  const ocl::Buffer& get() const { return buffer_; }
  // Which allocation the buffer is, unique in the process (0: none yet): a new buffer may get
  // the handle of a freed one, so handles do not tell.
  uint64_t generation() const { return generation_; }
  uint64_t bytes() const { return bytes_; }

 private:
  ocl::Buffer buffer_;
  uint64_t bytes_ = 0;
  uint64_t generation_ = 0;
  static inline uint64_t allocations_ = 0;
};

// The sizes of one call.
struct Sizes {
  uint n = 0;       // photons
  uint padded = 0;  // pairs sorted: n, or the bitonic sort's power of two
  uint cells = 0;   // voxels; also the invalid photons' key
  uint radix_tiles = 0;
  uint buckets = 0;  // counting sort: cells in buckets of kScanBlock (counting.cl's BUCKET_CELLS)
  SortMethod kind = SortMethod::radix;
};

// The program, built for one device; RuntimeError with the compiler's log on failure.
ocl::Program build_program(const ocl::Context& context, const ocl::Device& device,
                           const DeviceInfo& info) {
  const std::string options = build_options(info);
  try {
    ocl::Program program(context, program_source());
    program.build({device}, options.c_str());
    return program;
  } catch (const ocl::BuildError& e) {
    std::string log;
    for (const auto& [_, text] : e.getBuildLog()) log += text;
    throw RuntimeError("OpenCL: cannot build the kernels for " + info.device_name + " (" + options +
                       "):\n" + log);
  } catch (const ocl::Error& e) {
    throw_runtime_error(e, "building the kernels for " + info.device_name);
  }
}

std::string mib(uint64_t bytes) {
  return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

}  // namespace

// ---- The engine ---------------------------------------------------------------------------------

struct Engine::Impl {
  DeviceInfo info;
  ocl::Platform platform;
  ocl::Device device;
  ocl::Context context;
  ocl::CommandQueue queue;
  ocl::Program program;
  std::map<std::string, ocl::Kernel> kernels;

  Scratch photons, sorted_photons, keys, order, keys_alt, order_alt, out_keys, voxels;
  Scratch radix_counts, cell_counts, ranks, invalid_before, valid_count;
  Scratch bucket_marks, touched, touched_count, bucket_sums;  // the counting sort's buckets

  // What lets a build skip the work the grid's size would cost: the counting sort's cell counts
  // are zero after each build (write_ranges clears what it reads), and the voxel array holds
  // exactly the previous build's runs, which reset_voxels empties by its keys (out_keys).
  uint64_t zero_counts = 0;  // cell_counts' generation while it is all zero
  struct LastBuild {
    uint64_t voxels = 0;  // the voxel array it wrote: its generation, or kExternal
    uint64_t keys = 0;    // out_keys' generation, its sorted keys
    uint cells = 0;     // the array's cells that hold nothing but its runs (the rest zero)
    uint photons = 0;   // its keys
  } last;
  static constexpr uint64_t kExternal = ~uint64_t(0);  // the caller's (DeviceMap::voxels_kept)
  std::deque<Scratch> scan_sums;  // one per level of the recursive scan (a deque: growing it
                                  // keeps the outer levels' references valid)

  Timeline timeline;

  explicit Impl(const EngineOptions& options)
      : info(select_device(list_devices(), options.device)) {
    try {
      std::vector<ocl::Platform> platforms;
      ocl::Platform::get(&platforms);
      std::vector<ocl::Device> devices;
      platforms.at(info.platform_index).getDevices(CL_DEVICE_TYPE_ALL, &devices);
      device = devices.at(info.device_index);
      std::vector<cl_context_properties> properties = options.context_properties;
      properties.push_back(CL_CONTEXT_PLATFORM);
      properties.push_back(cl_context_properties(platforms.at(info.platform_index)()));
      properties.push_back(0);
      context = ocl::Context(device, properties.data());
      platform = platforms.at(info.platform_index);
      queue = ocl::CommandQueue(context, device, CL_QUEUE_PROFILING_ENABLE);
    } catch (const ocl::Error& e) {
      throw_runtime_error(e, "setting up " + info.summary());
    }
    program = build_program(context, device, info);
    try {
      std::vector<ocl::Kernel> all;
      program.createKernels(&all);
      for (ocl::Kernel& k : all) {
        std::string name = k.getInfo<CL_KERNEL_FUNCTION_NAME>();
        name.erase(std::find(name.begin(), name.end(), '\0'), name.end());
        // The kernels require kGroupSize items per group; a device may allow fewer for one of them
        // (registers, local memory), which nothing else could fix.
        size_t most = k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device);
        if (most < kGroupSize)
          throw RuntimeError("OpenCL: kernel " + name + " runs at most " + std::to_string(most) +
                             " work items per group on " + info.device_name + ", it needs " +
                             std::to_string(kGroupSize));
        kernels.emplace(name, std::move(k));
      }
    } catch (const ocl::Error& e) {
      throw_runtime_error(e, "creating the kernels");
    }
  }

  // Enqueues kernel `name` over `groups` work groups with `args` in order, timed under `stage`.
  template <class... Args>
  void launch(Stage stage, const char* name, uint64_t groups, const Args&... args) {
    if (groups == 0) return;
    ocl::Kernel& k = kernels.at(name);
    cl_uint index = 0;
    (k.setArg(index++, args), ...);
    queue.enqueueNDRangeKernel(k, ocl::NullRange, ocl::NDRange(size_t(groups) * kGroupSize),
                               ocl::NDRange(kGroupSize), nullptr, timeline.add(stage, name));
  }
  // The same with one work item per element of `items`.
  template <class... Args>
  void launch_items(Stage stage, const char* name, uint64_t items, const Args&... args) {
    launch(stage, name, groups_for(items, kGroupSize), args...);
  }

  void fill_zero(Stage stage, const ocl::Buffer& buffer, uint64_t bytes) {
    if (bytes == 0) return;
    queue.enqueueFillBuffer(buffer, cl_uint(0), 0, size_t(bytes), nullptr,
                            timeline.add(stage, "fill"));
  }

  // Exclusive prefix sum of `count` uints of `data`, in place (scan.cl).
  void scan(Stage stage, const ocl::Buffer& data, uint count, size_t level = 0) {
    uint blocks = uint(groups_for(count, kScanBlock));
    if (scan_sums.size() <= level) scan_sums.resize(level + 1);
    const ocl::Buffer& sums = scan_sums[level].at_least(context, uint64_t(blocks) * 4);
    launch(stage, "scan_blocks", blocks, data, count, sums);
    if (blocks > 1) {
      scan(stage, sums, blocks, level + 1);
      launch_items(stage, "add_block_offsets", count, data, count, sums);
    }
  }

  // Every buffer a call of these sizes uses, with its size in bytes.
  struct Need {
    Scratch* buffer;
    const char* what;
    uint64_t bytes;
  };
  // `external`: the map, the sorted map, the voxel array and the count are the caller's.
  std::vector<Need> needs(const Sizes& s, bool external) {
    uint64_t n = s.n, pairs = s.padded, cells = s.cells;
    std::vector<Need> list = {
        {&keys, "the sort keys", pairs * 4},
        {&order, "the sort indices", pairs * 4},
        {&out_keys, "the sorted keys", n * 4},
    };
    if (!external) {
      list.push_back({&photons, "the photon map", n * sizeof(Photon)});
      list.push_back({&sorted_photons, "the sorted photon map", n * sizeof(Photon)});
      list.push_back({&voxels, "the voxel array", cells * sizeof(VoxelRange)});
      list.push_back({&valid_count, "the valid count", 4});
    }
    if (s.kind != SortMethod::bitonic) {  // the radix sort's other half, the counting sort's output
      list.push_back({&keys_alt, "the second key buffer", pairs * 4});
      list.push_back({&order_alt, "the second index buffer", pairs * 4});
    }
    if (s.kind == SortMethod::radix)
      list.push_back(
          {&radix_counts, "the radix digit counts", uint64_t(s.radix_tiles) * kRadixDigits * 4});
    if (s.kind == SortMethod::counting) {
      list.push_back({&cell_counts, "the voxel counts", cells * 4});
      list.push_back({&ranks, "the ranks in voxels", n * 4});
      list.push_back({&invalid_before, "the invalid photons' places", n * 4});
      list.push_back({&bucket_marks, "the bucket marks", uint64_t(s.buckets) * 4});
      list.push_back({&touched, "the touched buckets", uint64_t(s.buckets) * 4});
      list.push_back({&touched_count, "the touched count", 4});
      list.push_back({&bucket_sums, "the bucket sums", (uint64_t(s.buckets) + 1) * 4});
    }
    return list;
  }

  // InputError, naming the buffer, the limit and the numbers, before anything is allocated.
  void check_limits(const Sizes& s, const std::vector<Need>& list) const {
    uint64_t total = 0;
    for (const Need& need : list) {
      if (need.bytes > info.max_allocation)
        throw InputError("OpenCL: " + std::string(need.what) + " needs " + mib(need.bytes) +
                         " in one buffer, more than the " + mib(info.max_allocation) + " that " +
                         info.device_name + " allows (CL_DEVICE_MAX_MEM_ALLOC_SIZE)");
      total += need.bytes;
    }
    if (total > info.global_memory)
      throw InputError("OpenCL: the " + std::string(name_of(s.kind)) + " sort of " +
                       std::to_string(s.n) + " photons over " + std::to_string(s.cells) +
                       " voxels needs " + mib(total) + ", more than the " +
                       mib(info.global_memory) + " of " + info.device_name);
  }

  // The sorts leave (sorted keys, input index of each) in these buffers.
  struct Pairs {
    const ocl::Buffer* keys;
    const ocl::Buffer* order;
  };

  Pairs sort_bitonic(const Sizes& s) {
    launch(Stage::sort, "bitonic_tile", s.padded / kBitonicTile, keys.get(), order.get(), 0u);
    for (uint k = 2 * kBitonicTile; k != 0 && k <= s.padded; k <<= 1) {
      for (uint j = k / 2; j >= kBitonicTile; j >>= 1)
        launch_items(Stage::sort, "bitonic_step", s.padded / 2, keys.get(), order.get(), k, j);
      launch(Stage::sort, "bitonic_tile", s.padded / kBitonicTile, keys.get(), order.get(), k);
    }
    return {&keys.get(), &order.get()};
  }

  Pairs sort_radix(const Sizes& s) {
    // Keys run from 0 to cells (the invalid photons' key): as many digits as that needs.
    uint bits = uint(std::bit_width(s.cells));
    Pairs from{&keys.get(), &order.get()}, to{&keys_alt.get(), &order_alt.get()};
    const ocl::Buffer& counts = radix_counts.get();
    for (uint shift = 0; shift < bits; shift += kRadixBits) {
      launch(Stage::sort, "radix_count", s.radix_tiles, *from.keys, s.n, shift, counts);
      scan(Stage::sort, counts, s.radix_tiles * kRadixDigits);
      launch(Stage::sort, "radix_scatter", s.radix_tiles, *from.keys, *from.order, s.n, shift,
             counts, *to.keys, *to.order);
      std::swap(from, to);
    }
    return from;
  }

  // Pass 3 and the counting sort's voxel ranges write into `voxels_out`: it must hold the runs
  // of the last build (in `last`), or be cleared whole.
  // Empties the voxel array for this build: the last build's voxels by its keys, where the
  // array holds only those (its keys index this same buffer whatever its grid was, so they
  // empty it even where this build's grid differs: a GRID_PHOTONS frame lays a grid of its own)
  // and this grid lies within the part known to be clean; else the grid's cells, whole.
  // Returns the cells now known to be empty but for this build's runs.
  uint prepare_voxels(const Sizes& s, const ocl::Buffer& voxels_out, uint64_t voxels_id) {
    if (voxels_id != 0 && last.voxels == voxels_id && last.keys == out_keys.generation() &&
        s.cells <= last.cells) {
      launch_items(Stage::voxels, "reset_voxels", last.photons, out_keys.get(), last.photons,
                   voxels_out);
      return last.cells;
    }
    fill_zero(Stage::voxels, voxels_out, uint64_t(s.cells) * sizeof(VoxelRange));
    return s.cells;
  }

  Pairs sort_counting(const Sizes& s, const ocl::Buffer& voxels_out) {
    const ocl::Buffer& counts = cell_counts.get();
    if (zero_counts != cell_counts.generation())  // the whole buffer: a larger grid may follow
      fill_zero(Stage::sort, counts, cell_counts.bytes());
    zero_counts = 0;  // until write_ranges has cleared them again
    fill_zero(Stage::sort, bucket_marks.get(), uint64_t(s.buckets) * 4);
    fill_zero(Stage::sort, touched_count.get(), 4);
    fill_zero(Stage::sort, bucket_sums.get(), (uint64_t(s.buckets) + 1) * 4);
    launch_items(Stage::sort, "count_cells", s.n, keys.get(), s.n, s.cells, counts, ranks.get(),
                 invalid_before.get(), bucket_marks.get(), touched.get(), touched_count.get());
    // The touched buckets, at most one per valid photon: the groups stride over the list.
    const uint64_t groups = std::min<uint64_t>({s.buckets, groups_for(s.n, kGroupSize), 4096});
    launch(Stage::sort, "sum_buckets", groups, counts, s.cells, touched.get(), touched_count.get(),
           bucket_sums.get());
    scan(Stage::sort, bucket_sums.get(), s.buckets + 1);  // starts; [buckets]: the valid total
    scan(Stage::sort, invalid_before.get(), s.n);
    launch(Stage::voxels, "write_ranges", groups, counts, s.cells, touched.get(),
           touched_count.get(), bucket_sums.get(), voxels_out);
    zero_counts = cell_counts.generation();
    // keys_alt: sorted keys; order_alt: arrival order in each voxel; order: the final order.
    launch_items(Stage::sort, "scatter_cells", s.n, keys.get(), s.n, s.cells, voxels_out,
                 bucket_sums.get(), s.buckets, ranks.get(), invalid_before.get(), keys_alt.get(),
                 order_alt.get(), order.get());
    launch_items(Stage::sort, "order_runs", s.n, keys_alt.get(), order_alt.get(), s.n, s.cells,
                 voxels_out, order.get());
    return {&keys_alt.get(), &order.get()};
  }

  // The sizes of a build of `n` photons over a grid of `cells` voxels, checked against the
  // 32-bit keys and indices and, before anything is allocated, against the device; then the
  // buffers allocated.
  Sizes plan(size_t n, uint64_t cells, SortMethod kind, bool external, bool allocate = true) {
    // Keys are uints with one value past the voxels for the invalid photons; indices are uints,
    // and the bitonic sort's power of two must be one too.
    if (cells >= VOXEL_KEY_INVALID)
      throw InputError("OpenCL: a grid of " + std::to_string(cells) +
                       " voxels has more than 32-bit keys can index");
    if (n > (size_t(1) << 31))
      throw InputError("OpenCL: " + std::to_string(n) +
                       " photons are more than the 2^31 the sorts index");
    Sizes s;
    s.kind = kind;
    s.n = uint(n);
    s.cells = uint(cells);
    s.padded = kind == SortMethod::bitonic ? std::max(std::bit_ceil(s.n), kBitonicTile) : s.n;
    s.radix_tiles = uint(groups_for(s.n, kRadixTile));
    s.buckets = uint(groups_for(s.cells, kScanBlock));
    std::vector<Need> buffers = needs(s, external);
    check_limits(s, buffers);
    if (allocate && s.n > 0)
      for (const Need& need : buffers) need.buffer->at_least(context, need.bytes);
    return s;
  }

  // Passes 2 and 3: `in` (s.n photons) to `sorted`, `voxels_out` and `count`, all on the device.
  // `voxels_id` names the voxel array for the next build (0: unknown, cleared whole).
  void enqueue(const Sizes& s, const VoxelGrid& grid, const ocl::Buffer& in,
               const ocl::Buffer& sorted, const ocl::Buffer& voxels_out, const ocl::Buffer& count,
               uint64_t voxels_id) {
    if (s.n == 0) {  // nothing to sort: every voxel empty, no photon valid
      fill_zero(Stage::voxels, voxels_out, uint64_t(s.cells) * sizeof(VoxelRange));
      fill_zero(Stage::gather, count, 4);
      last = {voxels_id, out_keys.generation(), s.cells, 0u};
      return;
    }
    // Before the keys of the last build are overwritten; `last` is unknown until this build's
    // keys and runs are all enqueued.
    const uint clean = prepare_voxels(s, voxels_out, voxels_id);
    last = {};
    cl_float4 origin = {{grid.origin.x, grid.origin.y, grid.origin.z, 0.0f}};
    cl_uint4 dims = {{grid.dims.x, grid.dims.y, grid.dims.z, grid.hashed() ? 1u : 0u}};
    launch_items(Stage::keys, "photon_keys", s.padded, in, s.n, s.padded, origin,
                 cl_float(grid.cell), dims, s.cells, keys.get(), order.get());

    Pairs pairs = s.kind == SortMethod::bitonic ? sort_bitonic(s)
                  : s.kind == SortMethod::radix ? sort_radix(s)
                                              : sort_counting(s, voxels_out);
    launch_items(Stage::gather, "gather_sorted", s.n, in, *pairs.keys, *pairs.order, s.n, s.cells,
                 sorted, out_keys.get(), count);
    if (s.kind != SortMethod::counting)  // the paper's pass 3 over the sorted keys
      launch_items(Stage::voxels, "fill_voxels", s.n, out_keys.get(), s.n, voxels_out);
    last = {voxels_id, out_keys.generation(), clean, s.n};
  }

  SortResult run(const std::vector<Photon>& map, const VoxelGrid& grid, SortMethod kind,
                 Readback readback) {
    const Sizes s = plan(map.size(), grid.cell_count(), kind, false);
    SortResult result;
    if (readback.voxels) result.voxels.assign(s.cells, VoxelRange{0u, 0u});
    timeline = Timeline();
    if (s.n == 0) return result;  // nothing to sort, and every voxel empty

    // Transfers block: the host's vectors are never left in use when an error unwinds this call.
    queue.enqueueWriteBuffer(photons.get(), CL_TRUE, 0, map.size() * sizeof(Photon), map.data(),
                             nullptr, timeline.add(Stage::upload, "write"));
    enqueue(s, grid, photons.get(), sorted_photons.get(), voxels.get(), valid_count.get(),
            voxels.generation());
    queue.enqueueReadBuffer(valid_count.get(), CL_TRUE, 0, 4, &result.valid_count, nullptr,
                            timeline.add(Stage::download, "read"));
    if (readback.map) {
      result.photons.resize(s.n);
      result.keys.resize(s.n);
      queue.enqueueReadBuffer(sorted_photons.get(), CL_TRUE, 0, s.n * sizeof(Photon),
                              result.photons.data(), nullptr,
                              timeline.add(Stage::download, "read"));
      queue.enqueueReadBuffer(out_keys.get(), CL_TRUE, 0, s.n * sizeof(uint), result.keys.data(),
                              nullptr, timeline.add(Stage::download, "read"));
    }
    if (readback.voxels)
      queue.enqueueReadBuffer(voxels.get(), CL_TRUE, 0, result.voxels.size() * sizeof(VoxelRange),
                              result.voxels.data(), nullptr, timeline.add(Stage::download, "read"));
    queue.finish();
    result.times = timeline.times();
    return result;
  }

  void run_external(const DeviceMap& map, uint32_t n, const VoxelGrid& grid, SortMethod kind) {
    const Sizes s = plan(n, grid.cell_count(), kind, true);
    timeline = Timeline();
    // Wrappers that retain the caller's buffers for the call, and release them after.
    enqueue(s, grid, ocl::Buffer(map.photons, true), ocl::Buffer(map.sorted_photons, true),
            ocl::Buffer(map.voxels, true), ocl::Buffer(map.valid_count, true),
            map.voxels_kept ? kExternal : 0);
  }
};

Engine::Engine(const EngineOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Engine::~Engine() = default;
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

const DeviceInfo& Engine::device() const {
  return impl_->info;
}

NativeHandles Engine::native() const {
  return {impl_->platform(), impl_->device(), impl_->context(), impl_->queue()};
}

void Engine::enqueue_build(const DeviceMap& map, uint32_t photons, const VoxelGrid& grid,
                           SortMethod kind) {
  try {
    impl_->run_external(map, photons, grid, kind);
  } catch (const ocl::Error& e) {
    throw_runtime_error(e, std::string(name_of(kind)) + " sort of " +
                               std::to_string(photons) + " shared photons");
  }
}

void Engine::check_sizes(uint32_t photons, uint64_t cells, SortMethod kind) const {
  impl_->plan(photons, cells, kind, false, false);
}

StageTimes Engine::last_times() {
  try {
    impl_->queue.finish();
    return impl_->timeline.times();
  } catch (const ocl::Error& e) {
    throw_runtime_error(e, "finishing the build");
  }
}

SortResult Engine::sort_and_build(const std::vector<Photon>& photons, const VoxelGrid& grid,
                                  SortMethod kind, Readback readback) {
  try {
    return impl_->run(photons, grid, kind, readback);
  } catch (const ocl::Error& e) {
    throw_runtime_error(e, std::string(name_of(kind)) + " sort of " +
                               std::to_string(photons.size()) + " photons");
  }
}

}  // namespace caustics::cl
