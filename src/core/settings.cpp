#include "core/settings.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/checks.h"
#include "core/error.h"
#include "core/names.h"
#include "shared/spectrum.h"
#include "shared/voxel.h"

namespace caustics {

RenderSettings default_settings(const Scene& scene) {
  RenderSettings s;
  s.image_width = scene.defaults.image_width;
  s.image_height = scene.defaults.image_height;
  s.eps = scene.defaults.eps;
  s.max_depth = scene.defaults.max_depth;
  s.kernel = scene.defaults.kernel;
  s.exposure = scene.defaults.exposure;
  return s;
}

namespace {
void check_eps(float eps) {
  if (!(eps > 0.0f) || !std::isfinite(eps))
    throw InputError("eps must be a positive number (got " + std::to_string(eps) + ")");
}
}  // namespace

VoxelGrid make_voxel_grid(const Scene& scene, float cell, uint64_t max_voxels) {
  check_eps(cell);
  vec3 size = scene.bounds_max - scene.bounds_min;
  float pad = 1e-3f * std::max({size.x, size.y, size.z, 1e-3f});
  VoxelGrid grid;
  grid.origin = scene.bounds_min - vec3(pad);
  grid.cell = cell;
  vec3 extent = size + vec3(2.0f * pad);
  double cells = 1.0;
  double sides[3];
  for (int a = 0; a < 3; ++a) {
    sides[a] = std::max(1.0, std::ceil(double(extent[a]) / double(cell)));
    cells *= sides[a];
  }
  if (cells > double(max_voxels) || cells >= double(VOXEL_KEY_INVALID)) {
    // Beyond 2^64 (eps 1e-9 over large bounds) a cast to an integer would be undefined (UBSan's
    // float-cast-overflow; it printed "= 0 cells"): such counts are said as floats.
    auto count = [](double n) {
      std::ostringstream c;
      if (n < 0x1p64) {
        c << uint64_t(n);
      } else {
        c << std::setprecision(3) << n;
      }
      return c.str();
    };
    std::ostringstream msg;
    msg << "voxel grid of " << count(sides[0]) << " x " << count(sides[1]) << " x "
        << count(sides[2]) << " = " << count(cells) << " cells exceeds the limit of " << max_voxels
        << " cells (scene bounds " << size.x << " x " << size.y << " x " << size.z
        << ", voxel side " << cell << "); raise eps or the voxel limit";
    throw SettingError("max_voxels", msg.str());
  }
  grid.dims = uvec3(uint(sides[0]), uint(sides[1]), uint(sides[2]));  // each < 2^32 here
  return grid;
}

namespace {
// The voxel limit as the shared code takes it: a float, within the 32-bit keys.
float max_cells_of(uint64_t max_voxels) {
  return float(std::min<uint64_t>(std::max<uint64_t>(max_voxels, 1), uint64_t(1) << 31));
}

VoxelGrid from_fit(const GridFit& g) {
  VoxelGrid grid;
  grid.origin = g.origin;
  grid.cell = g.cell;
  grid.dims = g.dims;
  grid.fit = g.fit;
  return grid;
}
}  // namespace

VoxelGrid photon_voxel_grid(const Scene& scene, vec3 lo, vec3 hi, float cell,
                            uint64_t max_voxels) {
  check_eps(cell);
  return from_fit(photon_grid(lo, hi, scene.bounds_min, scene.bounds_max, cell,
                              max_cells_of(max_voxels)));
}

uint64_t hashed_table_size(uint64_t photons, uint64_t max_voxels) {
  const uint64_t wanted = std::bit_ceil(std::clamp<uint64_t>(photons, 4096u, uint64_t(1) << 31));
  const uint64_t cap = std::bit_floor(std::clamp<uint64_t>(max_voxels, 64u, uint64_t(1) << 31));
  return std::min(wanted, cap);
}

VoxelGrid hashed_voxel_grid(const Scene& scene, float cell, uint64_t max_voxels) {
  check_eps(cell);
  VoxelGrid grid;
  grid.origin = scene.bounds_min;
  grid.cell = cell;
  grid.dims = uvec3(uint(hashed_table_size(emitted_photon_count(scene), max_voxels)), 1u, 1u);
  grid.fit = GRID_FIT_HASHED;
  return grid;
}

float min_cell(const RenderSettings& settings) {
  const std::string complaint =
      voxel_side_complaint(settings.voxel_side, std::to_string(settings.voxel_side));
  if (!complaint.empty()) throw InputError("voxel side: " + complaint);
  return settings.eps * settings.voxel_side;
}

VoxelGrid initial_grid(const Scene& scene, const RenderSettings& settings) {
  const float cell = min_cell(settings);
  if (settings.grid == GRID_BOUNDS) return make_voxel_grid(scene, cell, settings.max_voxels);
  if (settings.grid == GRID_HASHED) return hashed_voxel_grid(scene, cell, settings.max_voxels);
  return photon_voxel_grid(scene, scene.bounds_min, scene.bounds_max, cell, settings.max_voxels);
}

uint64_t voxel_capacity(const Scene& scene, const RenderSettings& settings) {
  if (settings.grid == GRID_BOUNDS)
    return make_voxel_grid(scene, min_cell(settings), settings.max_voxels).cell_count();
  if (settings.grid == GRID_HASHED)
    return hashed_table_size(emitted_photon_count(scene), settings.max_voxels);
  return uint64_t(max_cells_of(settings.max_voxels));
}

GridLoss photons_outside(const std::vector<Photon>& map, const VoxelGrid& grid) {
  double total = 0.0, lost = 0.0;
  GridLoss loss;
  for (const Photon& p : map) {
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    const double power = double(p.power.x) + double(p.power.y) + double(p.power.z);
    total += power;
    if (photon_voxel_key(p.position, p.flags, grid.origin, grid.cell, grid.dims, grid.hashed()) ==
        VOXEL_KEY_INVALID) {
      loss.photons++;
      lost += power;
    }
  }
  loss.power_share = total > 0.0 ? lost / total : 0.0;
  return loss;
}

std::string grid_warning(const VoxelGrid& grid, float asked_cell, const GridLoss& loss) {
  if (!grid.grew() && !(loss.power_share > 1e-3)) return "";
  std::ostringstream msg;
  const vec3 extent = vec3(grid.dims) * grid.cell;
  if (grid.clipped()) {
    msg << "the stored photons spread too far for the voxel limit: the voxel grid covers their part "
        << "within " << extent.x << " x " << extent.y << " x " << extent.z
        << " around the scene's bounds";
  } else if (grid.grew()) {
    msg << "the stored photons spread over " << extent.x << " x " << extent.y << " x "
        << extent.z;
  }
  if (grid.grew())
    msg << ", with cells grown from " << asked_cell << " to " << grid.cell << " ("
        << grid.cell / asked_cell << "x) to fit: the same picture, each gather visiting more photons";
  if (loss.photons > 0)
    msg << (msg.tellp() > 0 ? "; " : "") << loss.photons << " stored photons ("
        << 100.0 * loss.power_share << "% of their power) lie outside the voxel grid and are "
        << "left out of the voxel gather";
  return msg.str();
}

FrameParams make_frame_params(const Scene& scene, const RenderSettings& s, const VoxelGrid& grid) {
  if (s.image_width == 0 || s.image_height == 0)
    throw InputError("image size must be at least 1 x 1");
  if (s.max_depth < 1 || s.max_depth > MAX_TRACE_DEPTH)
    throw InputError("depth must be between 1 and " + std::to_string(MAX_TRACE_DEPTH) +
                     " (got " + std::to_string(s.max_depth) + ")");
  if (!(std::abs(s.pixel_offset.x) <= 0.5f && std::abs(s.pixel_offset.y) <= 0.5f))
    throw InputError("the camera ray's offset in its pixel must be within half a pixel");
  FrameParams f{};
  f.camera = make_camera(scene.camera, s.image_width, s.image_height);
  f.image_size = uvec2(s.image_width, s.image_height);
  f.max_depth = s.max_depth;
  f.gather_kernel = s.kernel;
  f.gather = s.gather;
  f.shape_count = uint(scene.shapes.size());
  f.light_count = uint(scene.lights.size());
  f.photon_count = 0;
  f.grid_origin = grid.origin;
  f.eps = s.eps;
  f.min_cell = min_cell(s);
  f.cell = grid.cell;
  f.grid_dims = grid.dims;
  vec3 size = scene.bounds_max - scene.bounds_min;
  f.scene_scale = std::max({size.x, size.y, size.z, 1e-30f});
  f.flags = s.flags | (grid.hashed() ? FRAME_HASHED_GRID : 0u);
  for (const Material& m : scene.materials)
    if (is_dispersive(m)) f.flags |= FRAME_SPECTRAL;
  f.ambient = scene.ambient;
  f.seed = s.seed;
  f.background = scene.background;
  f.emitted_photons = emitted_photon_count(scene);
  f.pixel_offset_x = s.pixel_offset.x;
  f.pixel_offset_y = s.pixel_offset.y;
  f.unbounded_count = scene.unbounded_count;
  f.node_count = uint(scene.nodes.size());
  f.time = s.time;
  return f;
}

MemoryEstimate frame_memory(const Scene& scene, const RenderSettings& s, const VoxelGrid& grid,
                            bool cpu_passes) {
  const uint64_t pixels = uint64_t(s.image_width) * s.image_height;
  MemoryEstimate m;
  if (cpu_passes) {
    const uint64_t photons = emitted_photon_count(scene);
    // The map (32), its keys (4), the radix sort's order, next, keys and next keys (16), the
    // sorted copy and its keys (36); lexicographic and brute take less.
    m.photons = photons * 88u;
    // A GRID_PHOTONS frame lays its grid after pass 1: it may take the whole limit.
    const uint64_t cells = s.grid == GRID_PHOTONS ? voxel_capacity(scene, s) : grid.cell_count();
    if (s.gather == GATHER_VOXEL) m.voxels = cells * sizeof(VoxelRange);
    m.image = pixels * (sizeof(vec3) + 7u);  // + the PNG's bytes, filtered rows and output
  } else {
    m.image = pixels * (sizeof(vec4) + sizeof(vec3) + 7u);  // the read-back, the image, the PNG
  }
  return m;
}

namespace {

// "16 GiB", "380 MiB".
std::string format_bytes(uint64_t bytes) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (bytes >= (uint64_t(1) << 30)) {
    s << double(bytes) / double(uint64_t(1) << 30) << " GiB";
  } else {
    s << double(bytes) / double(1 << 20) << " MiB";
  }
  return s.str();
}

// A file's first number, or 0.
uint64_t read_number(const char* path) {
  std::ifstream in(path);
  uint64_t v = 0;
  return in >> v ? v : 0;
}

uint64_t parse_bytes(const std::string& text) {
  size_t end = 0;
  unsigned long long v = 0;
  try {
    if (text.empty() || text[0] < '0' || text[0] > '9') throw std::invalid_argument(text);
    v = std::stoull(text, &end);
  } catch (const std::exception&) {
    throw InputError("CAUSTICS_MAX_MEMORY must be a size in bytes, as 4G or 512M (got '" + text +
                     "')");
  }
  std::string suffix = text.substr(end);
  int shift = suffix.empty()                     ? 0
              : suffix == "K" || suffix == "k"   ? 10
              : suffix == "M" || suffix == "m"   ? 20
              : suffix == "G" || suffix == "g"   ? 30
                                                 : -1;
  if (shift < 0 || v > (~0ull >> shift))
    throw InputError("CAUSTICS_MAX_MEMORY must be a size in bytes, as 4G or 512M (got '" + text +
                     "')");
  return uint64_t(v) << shift;
}

}  // namespace

uint64_t available_memory() {
  if (const char* limit = std::getenv("CAUSTICS_MAX_MEMORY"); limit && *limit)
    return parse_bytes(limit);
  uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib) {
    std::getline(meminfo, unit);
    if (key == "MemAvailable:") {
      available = kib * 1024u;
      break;
    }
  }
  // A container's limit, where /proc/meminfo tells the host's ("max" reads as 0: none).
  uint64_t cgroup_max = read_number("/sys/fs/cgroup/memory.max");
  if (cgroup_max > 0) {
    uint64_t used = read_number("/sys/fs/cgroup/memory.current");
    uint64_t left = cgroup_max > used ? cgroup_max - used : 0;
    available = available == 0 ? left : std::min(available, left);
  }
  return available;
}

void check_frame_memory(const Scene& scene, const RenderSettings& s, const VoxelGrid& grid,
                        bool cpu_passes) {
  MemoryEstimate m = frame_memory(scene, s, grid, cpu_passes);
  uint64_t available = available_memory();
  if (available == 0 || m.total() <= available) return;
  std::ostringstream msg;
  msg << "the frame needs about " << format_bytes(m.total()) << " of memory (";
  if (cpu_passes) {
    msg << "photon map " << format_bytes(m.photons) << " for " << emitted_photon_count(scene)
        << " photons, voxel array " << format_bytes(m.voxels) << " for "
        << m.voxels / sizeof(VoxelRange) << " cells, ";
  }
  msg << "image " << format_bytes(m.image) << " for " << s.image_width << " x " << s.image_height
      << "), but " << format_bytes(available) << " are available; lower the image size or the photon count"
      << (cpu_passes && s.gather == GATHER_VOXEL ? ", or raise eps" : "");
  throw InputError(msg.str());
}

void check_external_passes(uint gather, bool raster) {
  if (gather != GATHER_VOXEL)
    throw SettingError("sort_engine", std::string("the OpenCL engine builds the voxel map: use "
                                                  "the voxel gather (not ") +
                                          names::gathers.name(gather) + ")");
  if (raster)
    throw SettingError("raster", "the rasterised passes are the paper's all-GLSL frame; they "
                                 "take no OpenCL engine");
}

}  // namespace caustics
