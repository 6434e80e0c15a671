#include "cpu/pipeline.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <mutex>
#include <numeric>

#include "cpu/parallel.h"
#include "shared/trace.h"

namespace caustics::cpu {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Stable LSD radix sort of `keys` (values below `key_limit`) carrying `order` along: on return
// order[i] is the payload of the i-th smallest key, equal keys in their input order. Each pass
// sorts one digit with per-thread histograms, so it stays stable in parallel; the digits are as
// few as 12 bits each allow (two passes for a 256^3 grid's 24-bit keys).
void radix_sort(std::vector<uint>& keys, std::vector<uint>& order, std::vector<uint>& next_keys,
                std::vector<uint>& next, uint64_t key_limit, unsigned threads) {
  size_t n = keys.size();
  uint bits = 0;
  while (bits < 32 && (uint64_t(1) << bits) < key_limit) ++bits;
  if (n < 2 || bits == 0) return;
  const uint passes = (bits + 11) / 12;
  const uint digit_bits = (bits + passes - 1) / passes;
  const uint buckets = 1u << digit_bits;
  next.resize(n);
  next_keys.resize(n);
  unsigned parts = unsigned(std::clamp<size_t>(n / 65536, 1, resolve_threads(threads)));
  std::vector<std::vector<size_t>> offsets(parts, std::vector<size_t>(buckets));
  for (uint shift = 0; shift < bits; shift += digit_bits) {
    parallel_parts(n, parts, [&](unsigned p, size_t b, size_t e) {
      auto& h = offsets[p];
      std::fill(h.begin(), h.end(), 0);
      for (size_t i = b; i < e; ++i) h[(keys[i] >> shift) & (buckets - 1)]++;
    });
    size_t running = 0;
    for (uint d = 0; d < buckets; ++d)
      for (unsigned p = 0; p < parts; ++p) {
        size_t c = offsets[p][d];
        offsets[p][d] = running;
        running += c;
      }
    parallel_parts(n, parts, [&](unsigned p, size_t b, size_t e) {
      auto& o = offsets[p];
      for (size_t i = b; i < e; ++i) {
        size_t dst = o[(keys[i] >> shift) & (buckets - 1)]++;
        next[dst] = order[i];
        next_keys[dst] = keys[i];
      }
    });
    order.swap(next);
    keys.swap(next_keys);
  }
}

}  // namespace

SceneBuffers scene_buffers(const Scene& scene, const FrameParams& frame) {
  SceneBuffers b;
  b.frame = frame;
#define CAUSTICS_ARRAY_FROM_SCENE(type, member, Block, array, BINDING_NAME, binding, access) \
  b.member = scene.member.data();
  CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_FROM_SCENE)
#undef CAUSTICS_ARRAY_FROM_SCENE
  return b;
}

std::vector<Photon> trace_photons(const SceneBuffers& scene, unsigned threads) {
  std::vector<Photon> map;
  trace_photons(scene, threads, map);
  return map;
}

void trace_photons(const SceneBuffers& scene, unsigned threads, std::vector<Photon>& map) {
  map.resize(scene.frame.emitted_photons);
  parallel_for(map.size(), 1024, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) map[i] = trace_photon(scene, uint(i));
  });
}

SortedMap sort_by_voxel(const std::vector<Photon>& map, const VoxelGrid& grid, unsigned threads) {
  SortedMap out;
  SortScratch scratch;
  sort_by_voxel(map, grid, threads, out, scratch);
  return out;
}

void sort_by_voxel(const std::vector<Photon>& map, const VoxelGrid& grid, unsigned threads,
                   SortedMap& out, SortScratch& scratch) {
  // Keys of formula (4). Only the photons with a voxel are sorted (a quarter of the map in the
  // paper's scene: most photons leave it or never meet glass). Each part of the map lists its
  // keyed photons and the others, in order; the parts' lists laid end to end keep the map's
  // order.
  const size_t n = map.size();
  const unsigned parts = unsigned(std::clamp<size_t>(n / 65536, 1, resolve_threads(threads)));
  scratch.part_keys.resize(parts);
  scratch.part_index.resize(parts);
  scratch.part_unkeyed.resize(parts);
  parallel_parts(n, parts, [&](unsigned p, size_t b, size_t e) {
    auto& keys = scratch.part_keys[p];
    auto& index = scratch.part_index[p];
    auto& unkeyed = scratch.part_unkeyed[p];
    keys.clear();
    index.clear();
    unkeyed.clear();
    for (size_t i = b; i < e; ++i) {
      uint k = photon_voxel_key(map[i].position, map[i].flags, grid.origin, grid.cell, grid.dims,
                                grid.hashed());
      if (k == VOXEL_KEY_INVALID) {
        unkeyed.push_back(uint(i));
        continue;
      }
      keys.push_back(k);
      index.push_back(uint(i));
    }
  });
  std::vector<uint>& keys = scratch.keys;
  std::vector<uint>& order = scratch.order;
  keys.clear();
  order.clear();
  for (unsigned p = 0; p < parts; ++p) {
    keys.insert(keys.end(), scratch.part_keys[p].begin(), scratch.part_keys[p].end());
    order.insert(order.end(), scratch.part_index[p].begin(), scratch.part_index[p].end());
  }
  const size_t keyed = keys.size();
  radix_sort(keys, order, scratch.next_keys, scratch.next_order, grid.cell_count(), threads);
  // The photons without a voxel last, in the map's order (where a stable sort of every key
  // would leave them).
  for (unsigned p = 0; p < parts; ++p)
    order.insert(order.end(), scratch.part_unkeyed[p].begin(), scratch.part_unkeyed[p].end());
  out.valid_count = uint(keyed);
  out.photons.resize(n);
  out.keys.resize(n);
  parallel_for(n, 8192, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      out.photons[i] = map[order[i]];
      out.keys[i] = i < keyed ? keys[i] : VOXEL_KEY_INVALID;
    }
  });
}

void stored_photon_box(const std::vector<Photon>& map, vec3& lo, vec3& hi) {
  lo = vec3(std::numeric_limits<float>::infinity());
  hi = -lo;
  for (const Photon& p : map) {
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    lo = min(lo, p.position);
    hi = max(hi, p.position);
  }
}

SortedMap sort_lexicographic(const std::vector<Photon>& map, unsigned threads) {
  SortedMap out;
  out.photons.reserve(map.size());
  for (const Photon& p : map)
    if (p.flags & PHOTON_VALID) out.photons.push_back(p);
  out.valid_count = uint(out.photons.size());
  auto less = [](const Photon& a, const Photon& b) {
    if (a.position.x != b.position.x) return a.position.x < b.position.x;
    if (a.position.y != b.position.y) return a.position.y < b.position.y;
    return a.position.z < b.position.z;
  };
  // Sort the halves on two threads, then merge: enough for the cores this runs on.
  auto mid = out.photons.begin() + out.photons.size() / 2;
  if (resolve_threads(threads) > 1 && out.photons.size() > 65536) {
    std::thread left([&] { std::sort(out.photons.begin(), mid, less); });
    std::sort(mid, out.photons.end(), less);
    left.join();
    std::inplace_merge(out.photons.begin(), mid, out.photons.end(), less);
  } else {
    std::sort(out.photons.begin(), out.photons.end(), less);
  }
  for (const Photon& p : map)
    if (!(p.flags & PHOTON_VALID)) out.photons.push_back(p);
  return out;
}

VoxelArray build_voxel_array(const std::vector<uint>& keys, uint64_t cell_count,
                             unsigned threads) {
  VoxelArray voxels(cell_count);
  fill_voxel_array(keys, threads, voxels);
  return voxels;
}

void fill_voxel_array(const std::vector<uint>& keys, unsigned threads, VoxelArray& voxels) {
  uint n = uint(keys.size());
  parallel_for(keys.size(), 16384, threads, [&](size_t b, size_t e) {
    for (size_t s = b; s < e; ++s) {
      uint i = uint(s);
      uint key = keys[i];
      if (voxel_run_first(i, key, i > 0 ? keys[i - 1] : key)) voxels[key].begin = i;
      if (voxel_run_last(i, n, key, i + 1 < n ? keys[i + 1] : key)) voxels[key].end = i + 1;
    }
  });
}

void fill_voxel_blocks(const std::vector<uint>& keys, uint count, uvec3 dims,
                       std::vector<uint32_t>& blocks) {
  uvec3 b = voxel_block_dims(dims);
  blocks.assign((uint64_t(b.x) * b.y * b.z + 31) / 32, 0u);
  for (uint i = 0; i < count && i < keys.size(); ++i) {
    if (!voxel_run_first(i, keys[i], i > 0 ? keys[i - 1] : keys[i])) continue;  // a voxel once
    uint block = voxel_block_of_key(keys[i], dims);
    blocks[block >> 5] |= 1u << (block & 31u);
  }
}

Image render(const SceneBuffers& scene, unsigned threads,
             const std::function<void(double)>& progress) {
  Image image;
  render(scene, threads, progress, image);
  return image;
}

void render(const SceneBuffers& scene, unsigned threads,
            const std::function<void(double)>& progress, Image& image) {
  uint w = scene.frame.image_size.x, h = scene.frame.image_size.y;
  if (image.width != w || image.height != h) image = Image(w, h);
  std::atomic<size_t> rows_done{0};
  std::mutex progress_mutex;
  auto last_report = Clock::now();
  // Bands of kBand rows, each walked in kBand x kBand tiles: neighbouring pixels gather from
  // the same voxels, which then stay in the cache.
  constexpr uint kBand = 8;
  parallel_for(h, kBand, threads, [&](size_t b, size_t e) {
    for (uint x0 = 0; x0 < w; x0 += kBand)
      for (size_t y = b; y < e; ++y)
        for (uint x = x0; x < std::min(w, x0 + kBand); ++x)
          image.at(x, uint(y)) = shade_pixel(scene, uvec2(x, uint(y)));
    size_t done = rows_done.fetch_add(e - b) + (e - b);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (std::chrono::duration<double>(Clock::now() - last_report).count() > 0.1 || done == h) {
        last_report = Clock::now();
        progress(double(done) / h);
      }
    }
  });
}

PreparedFrame prepare_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                            const VoxelBuilder& builder) {
  PreparedFrame f;
  prepare_frame(scene, settings, threads, builder, f);
  return f;
}

void prepare_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                   const VoxelBuilder& builder, PreparedFrame& f) {
  f.result = FrameResult{};
  f.external = VoxelBuild{};
  FrameResult& r = f.result;
  VoxelGrid grid = initial_grid(scene, settings);  // GRID_BOUNDS: refused over the limit here
  FrameParams frame = make_frame_params(scene, settings, grid);
  SceneBuffers& buffers = f.buffers;
  buffers = scene_buffers(scene, frame);

  auto t0 = Clock::now();
  trace_photons(buffers, threads, f.map);
  const std::vector<Photon>& map = f.map;
  if (settings.grid == GRID_PHOTONS && settings.gather == GATHER_VOXEL) {
    vec3 lo, hi;
    stored_photon_box(map, lo, hi);
    grid = photon_voxel_grid(scene, lo, hi, min_cell(settings), settings.max_voxels);
    buffers.frame.grid_origin = grid.origin;
    buffers.frame.cell = grid.cell;
    buffers.frame.grid_dims = grid.dims;
  }
  r.trace_ms = ms_since(t0);
  r.emitted = uint(map.size());
  if (settings.gather == GATHER_VOXEL) r.grid = grid;

  t0 = Clock::now();
  // A sort here replaces f.sorted: first the voxel array loses the runs of its keys.
  const bool sorts_here = (settings.gather == GATHER_VOXEL && !builder) ||
                          settings.gather == GATHER_LEXICOGRAPHIC;
  if (sorts_here && f.voxels_from_sorted) {
    f.voxels.clear(f.sorted.keys, f.sorted.valid_count);
    f.voxels_from_sorted = false;
  }
  if (settings.gather == GATHER_VOXEL && builder) {
    VoxelBuild& external = f.external;
    external = builder(map, grid);
    r.sort_ms = external.sort_ms;
    r.build_ms = external.build_ms;
    for (uint i = 0; i < external.valid_count; ++i)
      r.voxels_used += voxel_run_first(i, external.keys[i], i > 0 ? external.keys[i - 1] : 0u);
    buffers.photons = external.photons.data();
    buffers.voxels = external.voxels.data();
    buffers.frame.photon_count = external.valid_count;
  } else if (settings.gather == GATHER_VOXEL) {
    sort_by_voxel(map, grid, threads, f.sorted, f.sort_scratch);
    r.sort_ms = ms_since(t0);
    t0 = Clock::now();
    if (f.voxels.size() != grid.cell_count()) f.voxels = VoxelArray(grid.cell_count());
    fill_voxel_array(f.sorted.keys, threads, f.voxels);
    f.voxels_from_sorted = true;
    r.build_ms = ms_since(t0);
    for (uint i = 0; i < f.sorted.valid_count; ++i)
      r.voxels_used += voxel_run_first(i, f.sorted.keys[i], i > 0 ? f.sorted.keys[i - 1] : 0u);
    buffers.photons = f.sorted.photons.data();
    buffers.voxels = f.voxels.data();
    buffers.frame.photon_count = f.sorted.valid_count;
  } else if (settings.gather == GATHER_LEXICOGRAPHIC) {
    f.sorted = sort_lexicographic(map, threads);
    r.sort_ms = ms_since(t0);
    buffers.photons = f.sorted.photons.data();
    buffers.frame.photon_count = f.sorted.valid_count;
  } else {
    buffers.photons = map.data();
    buffers.frame.photon_count = uint(map.size());
  }
  // The dense grid's block mask, from the sorted keys (in the build's time).
  if (settings.gather == GATHER_VOXEL && !grid.hashed()) {
    t0 = Clock::now();
    fill_voxel_blocks(builder ? f.external.keys : f.sorted.keys, buffers.frame.photon_count,
                      grid.dims, f.voxel_blocks);
    buffers.voxel_blocks = f.voxel_blocks.data();
    r.build_ms += ms_since(t0);
  }
  r.gathered = buffers.frame.photon_count;
  r.stored = uint(std::count_if(map.begin(), map.end(),
                                [](const Photon& p) { return (p.flags & PHOTON_VALID) != 0; }));
  // Every stored photon has a voxel but those outside the grid: only where some are left out
  // does the map need another pass, for the power they carry (as the GL renderer does).
  if (settings.gather == GATHER_VOXEL && buffers.frame.photon_count < r.stored)
    r.outside = photons_outside(map, grid);
}

FrameResult render_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                         const std::function<void(double)>& progress, const VoxelBuilder& builder) {
  FrameWorkspace workspace;
  FrameResult r = render_frame(scene, settings, threads, progress, builder, workspace);
  r.image = std::move(workspace.image);
  return r;
}

FrameResult render_frame(const Scene& scene, const RenderSettings& settings, unsigned threads,
                         const std::function<void(double)>& progress, const VoxelBuilder& builder,
                         FrameWorkspace& workspace) {
  auto t_frame = Clock::now();
  PreparedFrame& f = workspace.frame;
  prepare_frame(scene, settings, threads, builder, f);
  FrameResult r = f.result;
  auto t0 = Clock::now();
  render(f.buffers, threads, progress, workspace.image);
  r.render_ms = ms_since(t0);
  r.total_ms = ms_since(t_frame);
  return r;
}

}  // namespace caustics::cpu
