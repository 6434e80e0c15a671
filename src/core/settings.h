// Render settings shared by every backend, and the per-frame parameter block built from them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.h"
#include "shared/grid.h"

namespace caustics {

struct RenderSettings {
  uint image_width = 1920u;
  uint image_height = 1080u;
  float eps = 0.04f;  // gather radius and voxel side
  uint max_depth = 5u;
  uint kernel = KERNEL_LINEAR;
  uint gather = GATHER_VOXEL;
  uint flags = 0u;  // FRAME_*
  uint seed = 0u;
  // Where in its pixel the camera ray passes, from the centre, in pixels (each in [-0.5, 0.5)):
  // progressive passes move it (render/progressive.h).
  vec2 pixel_offset{0.0f};
  float exposure = 1.0f;
  float time = 0.0f;  // seconds: where animated geometry (water's waves) stands
  uint grid = GRID_PHOTONS;  // GRID_*: where the voxel grid lies (shared/grid.h)
  // The voxels' side in units of eps (1 to MAX_VOXEL_SIDE, core/checks.h): 1, the paper's, makes
  // a gather walk 3 x 3 x 3 voxels; 2 makes it walk 2 x 2 x 2 larger ones (fewer voxels, more
  // photons visited).
  float voxel_side = 1.0f;
  // Largest voxel grid accepted (cells). The paper keeps it at 256^3.
  uint64_t max_voxels = 256ull * 256ull * 256ull;
  bool operator==(const RenderSettings&) const = default;
};

// Settings from the scene's defaults (the CLI then overrides what the user gave).
RenderSettings default_settings(const Scene& scene);

// The voxel side a frame asks for: eps x voxel_side (its grid may grow the cells from there).
float min_cell(const RenderSettings& settings);

// A voxel grid: cubic cells of side `cell` (eps, or more where the grid grew to fit the voxel
// limit) from `origin`, dims cells per axis.
struct VoxelGrid {
  vec3 origin{0.0f};
  float cell = 0.0f;
  uvec3 dims{0u};
  uint fit = GRID_FIT_EXACT;  // GRID_FIT_*: how it was laid
  uint64_t cell_count() const { return uint64_t(dims.x) * dims.y * dims.z; }
  bool grew() const { return (fit & GRID_FIT_COARSE) != 0u; }      // cells larger than eps
  bool clipped() const { return (fit & GRID_FIT_CLIPPED) != 0u; }  // photons' box cut down
  bool hashed() const { return (fit & GRID_FIT_HASHED) != 0u; }    // slots of a hashed table
};

// The paper's grid (GRID_BOUNDS): cells of side `cell` (eps, or min_cell(settings)) over the
// scene's bounds, padded by a thousandth of their size so that photons exactly on a wall stay
// inside. Throws InputError with the numbers when the side is not positive or the grid would
// exceed max_voxels.
VoxelGrid make_voxel_grid(const Scene& scene, float cell, uint64_t max_voxels);

// A GRID_PHOTONS frame's grid over the stored photons' box [lo, hi] (shared/grid.h's
// photon_grid, the function the GPU runs): never refused, it grows its cells or cuts the box
// down instead, and says which in `fit`.
VoxelGrid photon_voxel_grid(const Scene& scene, vec3 lo, vec3 hi, float cell,
                            uint64_t max_voxels);

// The hashed grid's table (GRID_HASHED): a power of two of at least `photons` slots (4096 at
// least), so that the stored photons' cells fill at most about all of it; at most the voxel
// limit (rounded down to a power of two, 64 at least), which caps its memory as it caps a
// dense grid's (a fuller table is slower, never wrong: cells that share a slot are told apart).
uint64_t hashed_table_size(uint64_t photons, uint64_t max_voxels);
// A GRID_HASHED frame's grid: cells of side `cell` from the scene's bounds' min corner, in a
// table of hashed_table_size(emitted photons, max_voxels) slots (dims = (table, 1, 1)).
VoxelGrid hashed_voxel_grid(const Scene& scene, float cell, uint64_t max_voxels);

// The grid a frame starts with, before pass 1: the bounds grid (GRID_BOUNDS: InputError over
// the limit), or for GRID_PHOTONS the grid over the bounds as photon_voxel_grid lays it, which
// the frame replaces once it knows where its photons are.
VoxelGrid initial_grid(const Scene& scene, const RenderSettings& settings);

// Cells a renderer allocates its voxel arrays for: the bounds grid's (GRID_BOUNDS), or the
// limit (GRID_PHOTONS: the frame's grid may be anywhere within it).
uint64_t voxel_capacity(const Scene& scene, const RenderSettings& settings);

// The photons a grid leaves out: valid photons whose voxel is outside it, and their share of
// the valid photons' power (sum over the three channels).
struct GridLoss {
  uint photons = 0;
  double power_share = 0.0;
};
GridLoss photons_outside(const std::vector<Photon>& map, const VoxelGrid& grid);

// The CLI's one-line warning about a voxel frame's grid, or "" where there is nothing worth a
// warning: the cells grew (the gather is slower), or more than a thousandth of the stored
// photons' power was left out.
std::string grid_warning(const VoxelGrid& grid, float asked_cell, const GridLoss& loss);

// SettingError where passes 2-3 by another engine (the OpenCL one) cannot take a frame: it
// builds the voxel map only ("sort_engine"), and the rasterised passes are the paper's all-GLSL
// frame ("raster"). Every backend and the GL renderer's external build check this one rule.
void check_external_passes(uint gather, bool raster);

// The shared per-frame block: camera, image size, counts, grid, flags. photon_count is set by
// the backend once it knows how many photons its map holds.
FrameParams make_frame_params(const Scene& scene, const RenderSettings& settings,
                              const VoxelGrid& grid);

// The host memory a frame takes at its peak, in bytes, from the settings alone (before anything
// is allocated). `cpu_passes`: the CPU reference's passes (or passes 2-3 by OpenCL on its map):
// the photon map with its sort's copies (88 bytes a photon), the voxel array (8 bytes a cell,
// all of it: calloc must find it; with GRID_PHOTONS every cell of the limit, since the frame
// lays its grid only after pass 1) and the image with its PNG encoding (19 bytes a pixel).
// Otherwise only what the GL backend keeps on the host: the image read back and encoded.
struct MemoryEstimate {
  uint64_t photons = 0, voxels = 0, image = 0;
  uint64_t total() const { return photons + voxels + image; }
};
MemoryEstimate frame_memory(const Scene& scene, const RenderSettings& settings,
                            const VoxelGrid& grid, bool cpu_passes);

// The memory this process may still take, in bytes: MemAvailable of /proc/meminfo, within the
// cgroup's memory.max; CAUSTICS_MAX_MEMORY (bytes, or with a K, M or G suffix) replaces both
// where set. 0 when unknown.
uint64_t available_memory();

// The one check of every path that allocates a frame (render, bench, view): InputError with the
// numbers where frame_memory exceeds available_memory().
void check_frame_memory(const Scene& scene, const RenderSettings& settings, const VoxelGrid& grid,
                        bool cpu_passes);

}  // namespace caustics
