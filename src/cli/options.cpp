#include "cli/options.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "core/checks.h"
#include "core/error.h"
#include "core/names.h"

namespace caustics::cli {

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
  if (x > 0xffffffffUL || y > 0xffffffffUL) return false;
  a = uint(x);
  b = uint(y);
  return true;
}

// CLI11 puts the option's name in front: "--size: must be in 1..16384 on each side (got ...)".
CLI::Validator pair_validator(const std::string& what, uint max_side) {
  return CLI::Validator(
      [max_side](std::string& s) -> std::string {
        uint a = 0, b = 0;
        if (!parse_pair(s, a, b)) return "must look like 256x256 or 256 (got '" + s + "')";
        if (std::string c = range_complaint(std::min(a, b), 1, max_side, s); !c.empty()) return c;
        return range_complaint(std::max(a, b), 1, max_side, s);
      },
      "WxH", what);
}

CLI::Validator number_validator(std::string (*check)(double, const std::string&)) {
  return CLI::Validator(
      [check](std::string& s) -> std::string {
        double v = 0.0;
        std::string complaint;
        if (!parse_number(s, v, complaint)) return complaint;
        return check(v, s);
      },
      "NUMBER");
}

CLI::Validator integer_validator(int64_t lo, int64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        const char* begin = s.c_str();
        char* end = nullptr;
        errno = 0;
        long long v = std::strtoll(begin, &end, 10);
        if (s.empty() || end != begin + s.size()) return "expected an integer (got '" + s + "')";
        if (errno == ERANGE) v = v < 0 ? INT64_MIN : INT64_MAX;
        return range_complaint(v, lo, hi, s);
      },
      "INT");
}

void add_scene_option(CLI::App& cmd, CommonOptions& common) {
  cmd.add_option("--scene,-s", common.scene, "built-in scene name or scene .json file")
      ->capture_default_str();
}

void add_common_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw) {
  add_scene_option(cmd, common);
  cmd.add_option("--backend,-b", common.backend, "cpu, gl, or auto (gl on a hardware GPU)")
      ->check(CLI::IsMember(names::backends.names()))
      ->capture_default_str();
  cmd.add_option("--threads,-j", common.threads, "CPU threads (0 = all cores)");
  add_settings_options(cmd, raw);
}

void add_settings_options(CLI::App& cmd, RawOptions& raw) {
  cmd.add_option("--eps,-e", raw.eps, "gather radius, scene units (scene default)")
      ->check(number_validator(positive_complaint));
  cmd.add_option("--voxel-side", raw.voxel_side,
                 "voxel side in units of eps, 1 to 16 (default 1, the paper's: each gather walks "
                 "3x3x3 voxels; 2: 2x2x2 voxels of side 2 eps)")
      ->check(number_validator(voxel_side_complaint));
  cmd.add_option("--kernel,-k", raw.kernel, "gather kernel: linear (formula 1) or smoothstep (2)")
      ->check(CLI::IsMember(names::kernels.names()));
  cmd.add_option("--depth,-d", raw.depth, "trace depth: ray segments per path (scene default, 5)")
      ->check(integer_validator(1, MAX_TRACE_DEPTH));
  cmd.add_option("--seed", raw.seed, "seed for --roulette and --jitter");
  cmd.add_option("--time", raw.time,
                 "seconds: where animated geometry stands (a water surface's waves; default 0)")
      ->check(number_validator(non_negative_complaint));
  cmd.add_flag("--store-direct", raw.store_direct,
               "store photons at direct diffuse hits too (the paper's literal text)");
  cmd.add_flag("--roulette", raw.roulette,
               "at glass, pick reflection or refraction at random by Fresnel (default: refract, "
               "carrying the transmitted fraction)");
  cmd.add_flag("--jitter", raw.jitter, "jitter photons inside their grid cells");
  cmd.add_option("--grid", raw.grid,
                 "where the voxel grid lies: photons (each frame over the stored photons, the "
                 "default of one frame), bounds (the scene's bounds, fixed: the paper's) or hashed "
                 "(cells of side eps everywhere, in a table sized to the photons: the default of "
                 "progressive passes)")
      ->check(CLI::IsMember(names::grid_modes.names()));
  cmd.add_option("--max-voxels", raw.max_voxels, "largest voxel grid accepted (default 256^3)")
      ->check(integer_validator(1, int64_t(VOXEL_KEY_INVALID) - 1));
}

void add_frame_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw) {
  cmd.add_option("scene", common.scene, "built-in scene name or scene .json file");
  cmd.add_option("--photons,-p", raw.photons, "photon grid per light, PXxPY (or N for NxN)")
      ->check(pair_validator("--photons", MAX_CLI_PHOTON_GRID_SIDE));
  cmd.add_option("--size", raw.size, "image size WxH (scene default 1920x1080)")
      ->check(pair_validator("--size", MAX_IMAGE_SIDE));
  cmd.add_option("--gather,-g", raw.gather,
                 names::gathers.list() + " (default voxel): how pass 4 finds photons")
      ->check(CLI::IsMember(names::gathers.names()));
  cmd.add_option("--exposure", raw.exposure, "linear scale before tone mapping")
      ->check(number_validator(positive_complaint));
}

void add_pass_options(CLI::App& cmd, RawOptions& raw) {
  cmd.add_option("--sort", raw.sort,
                 "pass 2's sort on the GL or OpenCL engine: " + names::sorts.list() +
                     " (default: counting for the voxel gather, radix for the lexicographic)")
      ->check(CLI::IsMember(names::sorts.names()));
  cmd.add_flag("--raster", raw.raster,
               "GL: passes 1 and 4 as fragment shaders over rectangles, as in the paper");
  cmd.add_flag("--inline-gather", raw.inline_gather,
               "GL: make each gather inside pass 4's ray trees, where the diffuse point is met, "
               "instead of in passes of its own");
  add_deferred_gather_options(cmd, raw.shared_gather_visits, raw.wide_gather_visits,
                              raw.gather_planes);
}

void add_deferred_gather_options(CLI::App& cmd, uint32_t& shared_visits, uint32_t& wide_visits,
                                 uint32_t& planes) {
  cmd.add_option("--shared-gather", shared_visits,
                 "GL: a pixel with a gather that visits more than this many photons has its "
                 "gathers shared by a work group of 32 (0: every pixel)")
      ->capture_default_str();
  cmd.add_option("--wide-gather", wide_visits,
                 "GL: ... and by a work group of 256 where one visits more than this many "
                 "(0: every shared pixel)")
      ->capture_default_str();
  cmd.add_option("--gather-planes", planes,
                 "GL: at most this many planes of one diffuse point per pixel (32 bytes a pixel "
                 "each), as many as the pixels need; where they need more, or at 2, pass 4's ray "
                 "trees chain the later points, a slower kernel")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
}

void add_sort_engine_options(CLI::App& cmd, SortEngineOptions& engine) {
  cmd.add_option("--sort-engine", engine.engine,
                 "passes 2-3 by: native (the backend's own) or opencl (the OpenCL engine; --sort "
                 "picks its sort: counting, radix, bitonic)")
      ->check(CLI::IsMember(names::sort_engines.names()))
      ->capture_default_str();
  cmd.add_option("--cl-platform", engine.cl_platform, "OpenCL platform: index or part of the name");
  cmd.add_option("--cl-device", engine.cl_device, "OpenCL device: index or part of the name");
  cmd.add_option(
         "--handover", engine.handover,
         "GL backend with --sort-engine opencl: how the map passes between GL and OpenCL: " +
             names::handovers.list())
      ->check(CLI::IsMember(names::handovers.names()))
      ->capture_default_str();
  cmd.add_option("--handover-sync", engine.handover_sync,
                 "external_memory: wait by semaphores or by glFinish/clFinish: " +
                     names::handover_syncs.list())
      ->check(CLI::IsMember(names::handover_syncs.names()))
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
  if (!raw.kernel.empty()) s.kernel = names::kernels.parse(raw.kernel);
  if (!raw.gather.empty()) s.gather = names::gathers.parse(raw.gather);
  if (raw.depth > 0) s.max_depth = raw.depth;
  s.seed = raw.seed;
  s.time = raw.time;
  if (raw.store_direct) s.flags |= FRAME_STORE_DIRECT;
  if (raw.roulette) s.flags |= FRAME_PHOTON_ROULETTE;
  if (raw.jitter) s.flags |= FRAME_JITTER;
  if (raw.max_voxels > 0) s.max_voxels = raw.max_voxels;
  if (raw.voxel_side > 0.0f) s.voxel_side = raw.voxel_side;
  if (!raw.grid.empty()) s.grid = names::grid_modes.parse(raw.grid);
}

PipelineOptions resolve_pipeline(const RawOptions& raw, const SortEngineOptions& engine) {
  PipelineOptions p;
  if (!raw.sort.empty()) p.sort = names::sorts.parse(raw.sort);
  p.raster = raw.raster;
  p.deferred_gather = !raw.inline_gather;
  p.shared_gather_visits = raw.shared_gather_visits;
  p.wide_gather_visits = raw.wide_gather_visits;
  p.gather_planes = raw.gather_planes;
  p.sort_engine = names::sort_engines.parse(engine.engine);
  p.opencl_platform = engine.cl_platform;
  p.opencl_device = engine.cl_device;
  p.handover = names::handovers.parse(engine.handover);
  p.handover_sync = names::handover_syncs.parse(engine.handover_sync);
  return p;
}

DeviceOptions resolve_device(const CommonOptions& common) {
  DeviceOptions d;
  d.backend = names::backends.parse(common.backend);
  d.threads = common.threads;
  return d;
}

void add_progressive_options(CLI::App& cmd, ProgressiveOptions& o, const std::string& what) {
  cmd.add_option("--passes", o.passes,
                 "progressive passes, each with new photons, a sub-pixel camera offset and a "
                 "smaller radius: " + what)
      ->check(integer_validator(1, UINT32_MAX));
  cmd.add_option("--seconds", o.seconds,
                 "progressive passes for this long (with --passes: whichever comes first)")
      ->check(number_validator(positive_complaint));
  cmd.add_option("--alpha", o.alpha,
                 "progressive radius schedule: r^2 shrinks by (k + alpha) / (k + 1) each pass")
      ->capture_default_str();
}

std::string flag_for(const std::string& setting) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"backend", "--backend"},
      {"eps", "--eps"},
      {"max_voxels", "--max-voxels"},
      {"photons", "--photons"},
      {"image_size", "--size"},
      {"gather", "--gather"},
      {"kernel", "--kernel"},
      {"grid", "--grid"},
      {"sort", "--sort"},
      {"raster", "--raster"},
      {"sort_engine", "--sort-engine"},
      {"handover", "--handover"},
      {"handover_sync", "--handover-sync"},
      {"alpha", "--alpha"}};
  for (const auto& [name, flag] : kFlags)
    if (setting == name) return flag;
  return setting;
}

std::string error_line(const std::exception& e) {
  if (const auto* s = dynamic_cast<const SettingError*>(&e))
    return one_line(flag_for(s->setting()) + ": " + s->message());
  return one_line(e.what());
}

}  // namespace caustics::cli
