// The options that choose a scene, its render settings and the pipeline, as `caustics render`,
// `caustics bench` and the viewer (caustics-view) take them: one definition, so that every
// command reads the same words the same way. The choices' names come from core/names.h; the
// library's errors name settings, which error_line() turns into these options' flags.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "core/checks.h"
#include "core/settings.h"
#include "render/progressive.h"
#include "render/renderer.h"

namespace caustics::cli {

// Options common to render and bench.
struct CommonOptions {
  std::string scene = "metaballs";  // built-in name or .json path
  std::string backend = "auto";     // names::backends
  unsigned threads = 0;             // CPU threads, 0 = all cores
  bool photons_given = false;
  uint photons_x = 256, photons_y = 256;
};

// The settings as given; values the user did not give keep the scene's defaults.
struct RawOptions {
  std::string photons, size, kernel, gather, depth_text, grid;
  float eps = 0.0f, exposure = 0.0f;
  float voxel_side = 0.0f;  // 0 = the default (1)
  unsigned depth = 0;
  uint seed = 0;
  float time = 0.0f;
  bool store_direct = false, roulette = false, jitter = false;
  uint64_t max_voxels = 0;
  std::string sort;     // names::sorts ("" = the gather's default)
  bool raster = false;  // GL: passes 1 and 4 as fragment shaders
  bool inline_gather = false;           // GL: the gathers inside pass 4's ray trees
  // GL: a pixel with a deferred gather over this many photons is shared by a narrow work
  // group, over the second by a wide one (PipelineOptions' defaults)
  uint32_t shared_gather_visits = PipelineOptions{}.shared_gather_visits;
  uint32_t wide_gather_visits = PipelineOptions{}.wide_gather_visits;
  uint32_t gather_planes = PipelineOptions{}.gather_planes;  // GL: the most planes of points
};

// "256x256" or "256" (square) into a grid; "1920x1080" into an image size. False when malformed.
bool parse_pair(const std::string& text, uint& a, uint& b);
// The validators of the options, with the scene format's own checks and words (core/checks.h):
// a pair (parse_pair, each side in 1..max_side; `what` names the option in the help), a number
// (e.g. positive_complaint), an integer in lo..hi.
CLI::Validator pair_validator(const std::string& what, uint max_side);
CLI::Validator number_validator(std::string (*check)(double, const std::string&));
CLI::Validator integer_validator(int64_t lo, int64_t hi);
// --photons takes up to 65536 a side (2^32 photons; the map holds fewer than 2^31 in all, which
// the scene checks); a scene file's photons up to MAX_PHOTON_GRID_SIDE.
constexpr uint MAX_CLI_PHOTON_GRID_SIDE = 65536u;

// --scene, --backend, --threads, then add_settings_options (render and bench).
void add_common_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw);
// --scene alone.
void add_scene_option(CLI::App& cmd, CommonOptions& common);
// --eps, --voxel-side, --kernel, --depth, --seed, --time, --store-direct, --roulette, --jitter,
// --grid, --max-voxels.
void add_settings_options(CLI::App& cmd, RawOptions& raw);
// The positional SCENE, --photons, --size, --gather, --exposure (render and view).
void add_frame_options(CLI::App& cmd, CommonOptions& common, RawOptions& raw);
// --sort, --raster, --inline-gather, --shared-gather and --wide-gather, the GL pipeline's
// choices (render and view).
void add_pass_options(CLI::App& cmd, RawOptions& raw);
// --shared-gather and --wide-gather alone (the bench, whose methods make the other choices).
void add_deferred_gather_options(CLI::App& cmd, uint32_t& shared_visits, uint32_t& wide_visits,
                                 uint32_t& planes);

// Progressive passes (render/progressive.h), as render and bench take them: until `passes` or
// `seconds`, whichever comes first (0: no such limit), with the radius schedule's alpha.
struct ProgressiveOptions {
  uint32_t passes = 0;
  double seconds = 0.0;
  float alpha = DEFAULT_PPM_ALPHA;
  bool progressive() const { return passes > 1 || seconds > 0.0; }  // render: else one frame
  bool given() const { return passes > 0 || seconds > 0.0; }         // bench: the passes' bench
  // The limits the options give: no pass limit where only --seconds is.
  ProgressiveLimits limits() const { return {passes ? passes : UINT32_MAX, seconds}; }
};
// --passes, --seconds, --alpha; `what` says what the passes make ("their mean is the image").
void add_progressive_options(CLI::App& cmd, ProgressiveOptions& o, const std::string& what);

// Who runs passes 2 and 3: the backend itself, or the OpenCL engine (src/cl), which with the GL
// backend takes the map through a handover (src/interop).
struct SortEngineOptions {
  std::string engine = "native";       // names::sort_engines
  std::string cl_platform, cl_device;  // index or part of the name ("" = first GPU, else first)
  std::string handover = "auto";       // names::handovers
  std::string handover_sync = "auto";  // names::handover_syncs (external_memory)
  bool opencl() const { return engine == "opencl"; }
};
// --sort-engine, --cl-platform, --cl-device, --handover, --handover-sync (render and bench).
void add_sort_engine_options(CLI::App& cmd, SortEngineOptions& engine);

// Scene + settings from the raw options; throws InputError.
void resolve(CommonOptions& common, const RawOptions& raw, Scene& scene, RenderSettings& s);
// The pipeline the options choose (--sort, --raster, --sort-engine and its device, handover).
PipelineOptions resolve_pipeline(const RawOptions& raw, const SortEngineOptions& engine);
DeviceOptions resolve_device(const CommonOptions& common);

// The option a setting of the library's errors (SettingError::setting()) is given by:
// "max_voxels" -> "--max-voxels"; the setting's own name where no option sets it.
std::string flag_for(const std::string& setting);
// An error as the command line says it: a SettingError's setting replaced by its flag
// ("--max-voxels: voxel grid of ..."), on one line.
std::string error_line(const std::exception& e);

}  // namespace caustics::cli
