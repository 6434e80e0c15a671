#include "apps/options.h"

#include <sstream>

namespace caustics::app {

bool parse_pair(const std::string& text, uint& a, uint& b) {
  unsigned long x = 0, y = 0;
  char sep = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> x)) return false;
  if (in >> sep) {
    if ((sep != 'x' && sep != 'X') || !(in >> y) || (in >> extra)) return false;
  } else {
    y = x;
  }
  if (x == 0 || y == 0 || x > 65536 || y > 65536) return false;
  a = uint(x);
  b = uint(y);
  return true;
}

CLI::Validator pair_validator(const std::string& what) {
  return CLI::Validator(
      [what](std::string& s) -> std::string {
        uint a, b;
        return parse_pair(s, a, b) ? "" : what + " must look like 256x256 or 256 (got '" + s + "')";
      },
      "WxH", what);
}

void add_scene_option(CLI::App& cmd, CommonOptions& common) {
  cmd.add_option("--scene,-s", common.scene, "built-in scene name or scene .json file")
      ->capture_default_str();
}

void add_common_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw) {
  add_scene_option(cmd, common);
  cmd.add_option("--backend,-b", common.backend, "cpu, gl, or auto (gl on a hardware GPU)")
      ->check(CLI::IsMember({"cpu", "gl", "auto"}))
      ->capture_default_str();
  cmd.add_option("--threads,-j", common.threads, "CPU threads (0 = all cores)");
  add_settings_options(cmd, raw);
}

void add_settings_options(CLI::App& cmd, RawOptions& raw) {
  cmd.add_option("--eps,-e", raw.eps, "gather radius = voxel side, scene units (scene default)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--kernel,-k", raw.kernel, "gather kernel: linear (formula 1) or smoothstep (2)")
      ->check(CLI::IsMember({"linear", "smoothstep"}));
  cmd.add_option("--depth,-d", raw.depth, "trace depth: ray segments per path (scene default, 5)")
      ->check(CLI::Range(1u, MAX_TRACE_DEPTH));
  cmd.add_option("--seed", raw.seed, "seed for --roulette and --jitter");
  cmd.add_flag("--store-direct", raw.store_direct,
               "store photons at direct diffuse hits too (the paper's literal text)");
  cmd.add_flag("--roulette", raw.roulette,
               "at glass, pick reflection or refraction at random by Fresnel (default: refract, "
               "carrying the transmitted fraction)");
  cmd.add_flag("--jitter", raw.jitter, "jitter photons inside their grid cells");
  cmd.add_option("--grid", raw.grid,
                 "where the voxel grid lies: photons (each frame over the stored photons, the "
                 "default) or bounds (the scene's bounds, fixed: the paper's)")
      ->check(CLI::IsMember({"photons", "bounds"}));
  cmd.add_option("--max-voxels", raw.max_voxels, "largest voxel grid accepted (default 256^3)");
}

void add_frame_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw) {
  cmd.add_option("scene", common.scene, "built-in scene name or scene .json file");
  cmd.add_option("--photons,-p", raw.photons, "photon grid per light, PXxPY (or N for NxN)")
      ->check(pair_validator("--photons"));
  cmd.add_option("--size", raw.size, "image size WxH (scene default 1920x1080)")
      ->check(pair_validator("--size"));
  cmd.add_option("--gather,-g", raw.gather, "brute, lexicographic, voxel (default) or none")
      ->check(CLI::IsMember({"brute", "lexicographic", "voxel", "none"}));
  cmd.add_option("--exposure", raw.exposure, "linear scale before tone mapping")
      ->check(CLI::PositiveNumber);
}

void add_pass_options(CLI::App& cmd, RawOptions& raw) {
  cmd.add_option("--sort", raw.sort, "GL sort: counting (voxel default), radix, bitonic")
      ->check(CLI::IsMember({"counting", "radix", "bitonic"}));
  cmd.add_flag("--raster", raw.raster,
               "GL: passes 1 and 4 as fragment shaders over rectangles, as in the paper");
}

void add_sort_engine_options(CLI::App& cmd, SortEngineOptions& engine) {
  cmd.add_option("--sort-engine", engine.engine,
                 "passes 2-3 by: native (the backend's own) or opencl (the OpenCL engine; --sort "
                 "picks its sort: counting, radix, bitonic)")
      ->check(CLI::IsMember({"native", "opencl"}))
      ->capture_default_str();
  cmd.add_option("--cl-platform", engine.cl_platform, "OpenCL platform: index or part of the name");
  cmd.add_option("--cl-device", engine.cl_device, "OpenCL device: index or part of the name");
  cmd.add_option("--handover", engine.handover,
                 "GL backend with --sort-engine opencl: how the map passes between GL and OpenCL: "
                 "auto, gl_sharing, external_memory, staged")
      ->check(CLI::IsMember({"auto", "gl_sharing", "external_memory", "staged"}))
      ->capture_default_str();
  cmd.add_option("--handover-sync", engine.handover_sync,
                 "external_memory: wait by semaphores or by glFinish/clFinish: auto, semaphores, "
                 "finish")
      ->check(CLI::IsMember({"auto", "semaphores", "finish"}))
      ->capture_default_str();
}

void resolve(CommonOptions& common, const RawOptions& raw, Scene& scene, RenderSettings& s) {
  scene = load_scene(common.scene);
  if (!raw.photons.empty()) {
    parse_pair(raw.photons, common.photons_x, common.photons_y);
    common.photons_given = true;
    set_photon_grid(scene, common.photons_x, common.photons_y);
  }
  s = default_settings(scene);
  if (!raw.size.empty()) parse_pair(raw.size, s.image_width, s.image_height);
  if (raw.eps > 0.0f) s.eps = raw.eps;
  if (raw.exposure > 0.0f) s.exposure = raw.exposure;
  if (!raw.kernel.empty()) s.kernel = parse_kernel(raw.kernel);
  if (!raw.gather.empty()) s.gather = parse_gather(raw.gather);
  if (raw.depth > 0) s.max_depth = raw.depth;
  s.seed = raw.seed;
  if (raw.store_direct) s.flags |= FRAME_STORE_DIRECT;
  if (raw.roulette) s.flags |= FRAME_PHOTON_ROULETTE;
  if (raw.jitter) s.flags |= FRAME_JITTER;
  if (raw.max_voxels > 0) s.max_voxels = raw.max_voxels;
  if (!raw.grid.empty()) s.grid = parse_grid_mode(raw.grid);
}

}  // namespace caustics::app
