// Render settings shared by every backend, and the per-frame parameter block built from them.
#pragma once

#include <cstdint>
#include <string>

#include "core/scene.h"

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
  float exposure = 1.0f;
  // Largest voxel grid accepted (cells). The paper keeps it at 256^3.
  uint64_t max_voxels = 256ull * 256ull * 256ull;
};

// Settings from the scene's defaults (the CLI then overrides what the user gave).
RenderSettings default_settings(const Scene& scene);

// The voxel grid over the scene's bounds for a given eps: cubic cells of side eps, covering the
// bounds padded by a thousandth of their size so that photons exactly on a wall stay inside.
struct VoxelGrid {
  vec3 origin{0.0f};
  float eps = 0.0f;
  uvec3 dims{0u};
  uint64_t cell_count() const { return uint64_t(dims.x) * dims.y * dims.z; }
};

// Throws InputError with the numbers when eps is not positive or the grid would exceed
// max_voxels.
VoxelGrid make_voxel_grid(const Scene& scene, float eps, uint64_t max_voxels);

// The shared per-frame block: camera, image size, counts, grid, flags. photon_count is set by
// the backend once it knows how many photons its map holds.
FrameParams make_frame_params(const Scene& scene, const RenderSettings& settings,
                              const VoxelGrid& grid);

// The host memory a frame takes at its peak, in bytes, from the settings alone (before anything
// is allocated). `cpu_passes`: the CPU reference's passes (or passes 2-3 by OpenCL on its map):
// the photon map with its sort's copies (88 bytes a photon), the voxel array (8 bytes a cell,
// all of it: calloc must find it) and the image with its PNG encoding (19 bytes a pixel).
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

uint parse_kernel(const std::string& name);  // "linear" | "smoothstep", else InputError
uint parse_gather(const std::string& name);  // "brute" | "lexicographic" | "voxel" | "none"
const char* kernel_name(uint kernel);
const char* gather_name(uint gather);

}  // namespace caustics
