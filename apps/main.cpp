// caustics: real-time caustics by GPU photon mapping (the CLI).
//   caustics render [SCENE] [options]   render one frame to PNG / PFM
//   caustics bench  [options]           time every pass per photon count and gather method
//   caustics view   [SCENE] [options]   the interactive viewer (runs caustics-view, beside this)
// Exit codes: 0 ok, 1 runtime failure, 2 bad input (options, scene file, sizes).
#include <chrono>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/allocator.h"
#include "core/checks.h"
#include "core/error.h"
#include "core/image.h"
#include "core/output_file.h"
#include "render/progressive.h"
#include "render/renderer.h"

namespace caustics::app {
namespace {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void operator()(double fraction) const {
    if (!enabled_) return;
    int filled = int(fraction * 40.0 + 0.5);
    std::fprintf(stderr, "\rrendering [%.*s%.*s] %3d%%", filled,
                 "########################################", 40 - filled,
                 "                                        ", int(fraction * 100.0 + 0.5));
    if (fraction >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
};

// "error ~1.2%" (the accumulator's estimate), or "error unknown" before two passes.
std::string error_words(const PassAccumulator& a) {
  const double e = a.relative_error();
  if (e < 0.0) return "error unknown";
  char text[48];
  std::snprintf(text, sizeof text, "error ~%.2g%%", e * 100.0);
  return text;
}

// One line, rewritten after each pass: passes, time, the error estimate.
void print_pass_progress(const ProgressiveRender& p, const ProgressiveLimits& limits) {
  std::string of_passes = limits.passes == UINT32_MAX ? "" : "/" + std::to_string(limits.passes);
  char of_time[32] = "";
  if (limits.seconds > 0.0) std::snprintf(of_time, sizeof of_time, "/%.1f", limits.seconds);
  std::fprintf(stderr, "\rpass %u%s  %.1f%s s  %s   ", p.passes(), of_passes.c_str(), p.seconds(),
               of_time, error_words(p.accumulator()).c_str());
  std::fflush(stderr);
}

struct RenderOptions {
  cli::CommonOptions common;
  cli::RawOptions raw;  // with the pipeline's choices, raw.sort and raw.raster
  std::string output = "caustics.png";
  std::string hdr_output;
  bool stats = false;
  bool work = false;  // with stats: pass 4's work
  bool quiet = false;
  bool progress = false;
  // Progressive passes (render/progressive.h); a single frame, the paper's, where neither
  // --passes nor --seconds is given.
  cli::ProgressiveOptions progressive;
  // Passes 2-3 by the OpenCL engine (src/cl): on the CPU reference's photon map, or between the
  // GL passes through a handover (src/interop).
  cli::SortEngineOptions engine;
};

int run_render(RenderOptions& o) {
  if (o.work && !o.stats) throw InputError("--work adds to --stats' JSON line: give --stats too");
  Scene scene;
  RenderSettings s;
  const auto load_start = std::chrono::steady_clock::now();
  cli::resolve(o.common, o.raw, scene, s);
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start).count();
  const PipelineOptions pipeline = cli::resolve_pipeline(o.raw, o.engine);
  // Check the outputs before spending the render time on them.
  check_image_path(o.output, "--output");
  if (!o.hdr_output.empty()) {
    if (!is_hdr_path(o.hdr_output))
      throw InputError("--hdr '" + o.hdr_output +
                       "': the HDR copy is linear radiance: use .pfm or .exr");
    std::error_code ec;
    if (std::filesystem::weakly_canonical(o.hdr_output, ec) ==
        std::filesystem::weakly_canonical(o.output, ec))
      throw InputError("--hdr '" + o.hdr_output + "' is the --output file too");
  }

  // Every check before any message or work: a refused frame prints only its error.
  make_frame_params(scene, s, initial_grid(scene, s));
  if (o.progressive.progressive()) {
    // Passes shrink the radius: the hashed grid keeps cells of side eps in memory that follows
    // the photons, where the photons grid would grow its cells past the voxel limit.
    if (o.raw.grid.empty()) s.grid = GRID_HASHED;
    check_progressive(s, o.progressive.alpha);
  }
  std::string note;
  std::unique_ptr<Device> device = open_device(cli::resolve_device(o.common), &note);
  device->check(s, pipeline);
  device->check_memory(scene, s);
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, pipeline);
  // Created now (as .partial), so that an output that cannot be written is found before the
  // render; renamed into place together at the end, or neither is left.
  OutputFile output(o.output);
  std::optional<OutputFile> hdr_output;
  if (!o.hdr_output.empty()) hdr_output.emplace(o.hdr_output);
  if (!o.quiet && !note.empty()) std::fprintf(stderr, "%s\n", note.c_str());

  const bool terminal = !o.quiet && (o.progress || isatty(STDERR_FILENO));
  FrameResult r;
  std::optional<ProgressiveRender> passes;
  if (o.progressive.progressive()) {
    passes.emplace(*renderer, scene, s, pipeline, o.progressive.alpha);
    const ProgressiveLimits limits = o.progressive.limits();
    // The line is rewritten four times a second, not every pass: its error estimate reads the
    // GPU's sums back.
    double printed = -1.0;
    passes->run(limits, [&] {
      if (!terminal || passes->seconds() - printed < 0.25) return;
      print_pass_progress(*passes, limits);
      printed = passes->seconds();
    });
    if (terminal) {
      print_pass_progress(*passes, limits);
      std::fprintf(stderr, "\n");
    }
    r = passes->last();
    r.image = passes->image();
    r.total_ms = passes->seconds() * 1e3;
  } else {
    // The CPU reference reports its progress; a GPU frame is over before a bar could move.
    ProgressBar bar(terminal && device->backend() == Backend::cpu);
    r = renderer->render_frame(true, [&](double f) { bar(f); });
  }
  // Photons the voxel grid left out change the picture, grown cells the speed: say so.
  RenderSettings last = s;  // the last pass's radius, whose voxel side the grid was asked for
  if (passes) last.eps = passes->last_radius();
  const std::string warning =
      s.gather == GATHER_VOXEL ? grid_warning(r.grid, min_cell(last), r.outside) : "";
  if (!warning.empty() && !o.quiet)
    std::fprintf(stderr, "caustics: warning: %s\n", warning.c_str());
  write_image(r.image, output, s.exposure);
  if (hdr_output) write_image(r.image, *hdr_output, s.exposure);
  commit_all(hdr_output ? std::vector<OutputFile*>{&output, &*hdr_output}
                        : std::vector<OutputFile*>{&output});

  if (o.stats) {
    nlohmann::json engine_stats = {{"engine", name_of(pipeline.sort_engine)}};
    if (std::optional<EngineReport> e = renderer->engine_report()) {
      engine_stats["device"] = e->device;
      if (!e->handover.empty()) engine_stats["handover"] = e->handover;
      if (!e->handover_sync.empty()) engine_stats["handover_sync"] = e->handover_sync;
      nlohmann::json times = nlohmann::json::object();
      for (const auto& [stage, ms] : e->times_ms) times[stage] = ms;
      engine_stats["opencl_ms"] = times;
    }
    nlohmann::json j = {{"scene", scene.name},
                        {"backend", name_of(device->backend())},
                        {"device", device->device_name()},
                        {"sort", renderer->sort_description()},
                        {"sort_engine", engine_stats},
                        {"raster", pipeline.raster},
                        {"image", {s.image_width, s.image_height}},
                        {"eps", s.eps},
                        {"depth", s.max_depth},
                        {"kernel", names::kernels.name(s.kernel)},
                        {"gather", names::gathers.name(s.gather)},
                        {"photons_emitted", r.emitted},
                        {"photons_stored", r.stored},
                        {"voxels_used", renderer->count_voxels_used()},
                        {"grid",
                         {{"mode", names::grid_modes.name(s.grid)},
                          {"origin", {r.grid.origin.x, r.grid.origin.y, r.grid.origin.z}},
                          {"cell", r.grid.cell},
                          {"dims", {r.grid.dims.x, r.grid.dims.y, r.grid.dims.z}},
                          {"grew", r.grid.grew()},
                          {"clipped", r.grid.clipped()},
                          {"photons_outside", r.outside.photons},
                          {"power_outside", r.outside.power_share}}},
                        {"geometry",
                         {{"triangles", scene.triangles.size()},
                          {"bvh_nodes", scene.nodes.size()},
                          {"bvh_entries", scene.prims.size() - scene.unbounded_count},
                          {"bvh_pieces", scene.pieces.size()},
                          {"bvh_depth", scene.bvh_depth},
                          {"bvh_build_ms", scene.bvh_build_ms},
                          {"bvh_refit_ms", scene.bvh_refit_ms},
                          {"mesh_files_ms", scene.mesh_load_ms},
                          {"load_ms", load_ms}}},
                        {"times_ms",
                         {{"animate", r.animate_ms},
                          {"trace", r.trace_ms},
                          {"sort", r.sort_ms},
                          {"build", r.build_ms},
                          {"render", r.render_ms},
                          {"gather", r.gather_ms},
                          {"total", r.total_ms}}},
                        {"output", o.output}};
    if (std::optional<SharedGatherCounts> g = renderer->shared_gathers())
      j["shared_gather"] = {{"narrow_pixels", g->narrow},
                            {"wide_pixels", g->wide},
                            {"point_planes", g->planes},
                            {"points_chained", g->chained},
                            {"past_planes_pixels", g->past_planes},
                            {"retraced_pixels", g->retraced}};
    if (std::optional<std::vector<ProgramBuild>> b = renderer->program_builds())
      j["gl_programs"] = program_builds_json(*b);
    if (passes) {
      const double error = passes->accumulator().relative_error();
      j["progressive"] = {{"passes", passes->passes()},
                          {"seconds", passes->seconds()},
                          {"alpha", o.progressive.alpha},
                          {"eps_first", s.eps},
                          {"eps_last", last.eps},
                          {"error_estimate", error >= 0.0 ? nlohmann::json(error) : nullptr}};
    }
    if (o.work)
      j["pass4_work"] = work_json(count_pass4_work(scene, s, o.common.threads), r.render_ms);
    std::cout << j.dump() << std::endl;
  } else if (!o.quiet && passes) {
    std::fprintf(stderr, "wrote %s (%u x %u, %u passes of %u photons in %.1f s, %s)\n",
                 o.output.c_str(), s.image_width, s.image_height, passes->passes(), r.emitted,
                 passes->seconds(), error_words(passes->accumulator()).c_str());
  } else if (!o.quiet) {
    std::fprintf(stderr, "wrote %s (%u x %u, %u of %u photons stored, %.0f ms)\n", o.output.c_str(),
                 s.image_width, s.image_height, r.stored, r.emitted, r.total_ms);
  }
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"caustics: real-time caustics by GPU photon mapping"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "caustics 0.1.0");

  RenderOptions ro;
  CLI::App* render = app.add_subcommand("render", "render one frame to an image");
  cli::add_common_options(*render, ro.common, ro.raw);
  cli::add_frame_options(*render, ro.common, ro.raw);
  render->add_option("--output,-o", ro.output, "output image (.png tone mapped; .pfm or .exr linear HDR)")
      ->capture_default_str();
  render->add_option("--hdr", ro.hdr_output, "also write the linear image here (.pfm or .exr)");
  cli::add_pass_options(*render, ro.raw);
  cli::add_sort_engine_options(*render, ro.engine);
  cli::add_progressive_options(*render, ro.progressive,
                               "their mean is the image (1 = one frame, the paper's)");
  render->add_flag("--stats", ro.stats, "print a JSON line: photons, voxels, each pass's time");
  render->add_flag("--work", ro.work,
                   "with --stats: count pass 4's work (rays, photons visited, bytes read; on the "
                   "CPU reference's frame) and the bandwidth its time implies");
  render->add_flag("--quiet,-q", ro.quiet, "no progress bar or summary");
  render->add_flag("--progress", ro.progress, "progress bar even when stderr is not a terminal");

  BenchOptions bo;
  cli::RawOptions braw;
  std::string bench_size;
  CLI::App* bench = app.add_subcommand("bench", "time each pass per photon count and method");
  cli::add_common_options(*bench, bo.common, braw);
  bench->add_option("--size", bench_size, "image size WxH (default 1920x1080)")
      ->check(cli::pair_validator("--size", MAX_IMAGE_SIDE));
  bench->add_option("--grids", bo.photon_grids, "photon grid sides to sweep (default per backend)")
      ->check(cli::integer_validator(1, cli::MAX_CLI_PHOTON_GRID_SIDE));
  bench->add_option("--methods", bo.methods, "methods to run (default: all)");
  bench->add_option("--warmup", bo.warmup, "warm-up frames per row (CPU 1, GL 5; 0: none)")
      ->check(cli::integer_validator(0, 1000000));
  bench->add_option("--frames", bo.frames, "timed frames per row, median reported (CPU 3, GL 50)")
      ->check(cli::integer_validator(1, 1000000));
  bench->add_option("--json", bo.json_path, "write the results as JSON");
  bench->add_option("--chart", bo.chart_path, "write an SVG chart of fps against photons");
  bench->add_option("--cl-platform", bo.engine.cl_platform,
                    "GL: the OpenCL rows' platform (index or part of the name)");
  bench->add_option("--cl-device", bo.engine.cl_device,
                    "GL: the OpenCL rows' device (index or part of the name)");
  bench
      ->add_option("--handover", bo.engine.handover,
                   "GL: the OpenCL rows' handover: " + names::handovers.list() +
                       " (auto: every path that runs here)")
      ->check(CLI::IsMember(names::handovers.names()))
      ->capture_default_str();
  cli::add_deferred_gather_options(*bench, bo.shared_gather_visits, bo.wide_gather_visits,
                                   bo.gather_planes);
  bench->add_flag("--work", bo.work,
                  "count pass 4's work per row (rays, photons visited, bytes read; on the CPU "
                  "reference's frame) and the bandwidth its time implies");
  cli::add_progressive_options(
      *bench, bo.progressive,
      "the progressive bench (the voxel gather): passes per second and the error after 1, 2, 4, "
      "... passes, per photon grid");
  bench->add_option("--reference", bo.reference,
                    "progressive bench: measure the error against this image (.pfm, .exr: a "
                    "long render --passes run of the same scene and size)");
  bench
      ->add_option("--target-error", bo.target_error,
                   "progressive bench: report when the error first falls to this (relative)")
      ->check(cli::number_validator(positive_complaint))
      ->capture_default_str();
  bench
      ->add_option("--brute-budget", bo.brute_budget_s,
                   "skip brute force where its estimated frame time exceeds this (s)")
      ->check(cli::number_validator(non_negative_complaint))
      ->capture_default_str();

  std::vector<std::string> chart_inputs;
  std::string chart_output = "bench.svg";
  CLI::App* chart = app.add_subcommand("chart", "chart bench --json results beside the paper's");
  chart->add_option("results", chart_inputs, "JSON files written by bench --json")
      ->required()
      ->check(CLI::ExistingFile);
  chart->add_option("--output,-o", chart_output, "SVG to write")->capture_default_str();

  // The viewer is its own binary (it links GLFW and X11, which this one must not need): `view`
  // hands every word after it, --help included, to caustics-view, which parses the same options.
  CLI::App* view = app.add_subcommand("view", "interactive viewer in a window (caustics-view)");
  view->prefix_command();
  view->set_help_flag();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    std::fprintf(stderr, "caustics: error: %s (see caustics --help)\n", one_line(what).c_str());
    return 2;
  }

  try {
    if (*render) return run_render(ro);
    if (*view) return run_view(view->remaining());
    if (*chart) {
      BenchHeader header;
      std::vector<BenchRow> rows;
      for (const std::string& path : chart_inputs) read_bench_json(path, header, rows);
      write_bench_chart(chart_output, header, rows);
      return 0;
    }
    Scene scene;
    braw.size = bench_size;
    cli::resolve(bo.common, braw, scene, bo.settings);
    if (bo.progressive.given() && braw.grid.empty()) bo.settings.grid = GRID_HASHED;
    // The reports are written after the whole bench: find out now that they can be. (The bench
    // checks each row before the first.)
    for (const std::string& path : {bo.json_path, bo.chart_path})
      if (!path.empty()) OutputFile probe(path);  // created and removed again
    std::string note;
    std::unique_ptr<Device> device = open_device(cli::resolve_device(bo.common), &note);
    if (!note.empty()) std::fprintf(stderr, "%s\n", note.c_str());
    if (device->backend() == Backend::cpu && bo.engine.handover != "auto")
      throw InputError(
          "--handover chooses how the GL backend hands its map to the OpenCL rows; "
          "the CPU reference's goes through the host (use --backend gl)");
    if (bo.progressive.given()) return caustics::app::bench_progressive(bo, *device);
    return caustics::app::bench(bo, *device);
  } catch (const InputError& e) {
    std::fprintf(stderr, "caustics: error: %s\n", cli::error_line(e).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "caustics: error: %s\n", cli::error_line(e).c_str());
    return 1;
  }
}

}  // namespace
}  // namespace caustics::app

int main(int argc, char** argv) {
  caustics::keep_freed_memory();
  return caustics::app::run(argc, argv);
}
