// caustics: real-time caustics by GPU photon mapping (the CLI).
//   caustics render [SCENE] [options]   render one frame to PNG / PFM
//   caustics bench  [options]           time every pass per photon count and gather method
//   caustics view   [SCENE] [options]   the interactive viewer (runs caustics-view, beside this)
// Exit codes: 0 ok, 1 runtime failure, 2 bad input (options, scene file, sizes).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/checks.h"
#include "core/error.h"
#include "core/image.h"
#include "core/output_file.h"
#include "cpu/parallel.h"
#include "cpu/pipeline.h"
#ifdef CAUSTICS_HAVE_GL
#include "gl/backend.h"
#endif
#ifdef CAUSTICS_HAVE_OPENCL
#include "cl/engine.h"
#endif
#ifdef CAUSTICS_HAVE_INTEROP
#include "interop/handover.h"
#endif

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

// The backend a run uses: "auto" picks the GL backend on a hardware GPU, the CPU reference on a
// software rasteriser or where no context can be made, and says which and why on stderr.
struct BackendChoice {
  std::string name;  // "cpu" or "gl"
  std::string note;  // "backend: ... (why)" for stderr, printed once every check has passed
#ifdef CAUSTICS_HAVE_GL
  std::unique_ptr<gl::HeadlessContext> context;  // current, for "gl"
#endif
};

BackendChoice choose_backend(const std::string& requested) {
  BackendChoice c;
  c.name = "cpu";
  if (requested == "cpu") return c;
#ifdef CAUSTICS_HAVE_GL
  std::string reason;
  c.context = gl::HeadlessContext::try_create({}, &reason);
  if (requested == "gl") {
    if (!c.context) throw RuntimeError("--backend gl: no OpenGL 4.5 context: " + reason);
    c.name = "gl";
    return c;
  }
  if (c.context && !c.context->is_software()) {
    c.name = "gl";
    c.note = "backend: gl (" + c.context->info().summary() + ")";
    return c;
  }
  c.note = "backend: cpu (" +
           (c.context ? c.context->info().renderer + " is a software rasteriser" : reason) + ")";
  c.context.reset();
#else
  if (requested == "gl") throw InputError("--backend gl: this build has no GL backend");
  c.note = "backend: cpu (this build has no GL backend)";
#endif
  return c;
}

void announce(const BackendChoice& c, bool quiet) {
  if (!quiet && !c.note.empty()) std::fprintf(stderr, "%s\n", c.note.c_str());
}

struct RenderOptions {
  CommonOptions common;
  RawOptions raw;  // with the GL pass choices, raw.sort and raw.raster
  std::string output = "caustics.png";
  std::string hdr_output;
  bool stats = false;
  bool quiet = false;
  bool progress = false;
  // Passes 2-3 by the OpenCL engine (src/cl): on the CPU reference's photon map, or between the
  // GL passes through a handover (src/interop).
  SortEngineOptions engine;
};

// The --sort-engine opencl builder of cpu::render_frame (the voxel gather: run_render checks),
// or none.
cpu::VoxelBuilder make_voxel_builder(const RenderOptions& o, std::string& sort_used) {
  if (!o.engine.opencl()) return {};
#ifdef CAUSTICS_HAVE_OPENCL
  cl::EngineOptions options;
  options.device.platform = o.engine.cl_platform;
  options.device.device = o.engine.cl_device;
  auto engine = std::make_shared<cl::Engine>(options);
  cl::SortKind kind = o.raw.sort.empty() ? cl::SortKind::counting : cl::parse_sort_kind(o.raw.sort);
  sort_used = std::string("opencl ") + cl::sort_kind_name(kind) + " on " + engine->device().summary();
  return [engine, kind](const std::vector<Photon>& map, const VoxelGrid& grid) {
    cl::SortResult r = engine->sort_and_build(map, grid, kind);
    cpu::VoxelBuild b;
    b.photons = std::move(r.photons);
    b.keys = std::move(r.keys);
    b.voxels = std::move(r.voxels);
    b.valid_count = r.valid_count;
    b.sort_ms = r.times.upload_ms + r.times.keys_ms + r.times.sort_ms + r.times.gather_ms;
    b.build_ms = r.times.voxels_ms + r.times.download_ms;
    return b;
  };
#else
  (void)sort_used;
  throw InputError("--sort-engine opencl: this build has no OpenCL engine");
#endif
}

int run_render(RenderOptions& o) {
  Scene scene;
  RenderSettings s;
  resolve(o.common, o.raw, scene, s);
  // Check the outputs before spending the render time on them.
  check_image_path(o.output, "--output");
  if (!o.hdr_output.empty()) {
    if (!is_pfm_path(o.hdr_output))
      throw InputError("--hdr '" + o.hdr_output + "': the HDR copy is linear radiance: use .pfm");
    std::error_code ec;
    if (std::filesystem::weakly_canonical(o.hdr_output, ec) ==
        std::filesystem::weakly_canonical(o.output, ec))
      throw InputError("--hdr '" + o.hdr_output + "' is the --output file too");
  }

  // Every size check before any message or work: a refused frame prints only its error.
  const VoxelGrid grid = initial_grid(scene, s);
  make_frame_params(scene, s, grid);

  const bool opencl = o.engine.opencl();
#ifdef CAUSTICS_HAVE_GL
  if (opencl) gl::check_external_build(s.gather, o.raw.raster);
#else
  if (opencl && (s.gather != GATHER_VOXEL || o.raw.raster))
    throw InputError("--sort-engine opencl builds the voxel map: use --gather voxel");
#endif
  if (!opencl && (o.engine.handover != "auto" || o.engine.handover_sync != "auto"))
    throw InputError("--handover and --handover-sync need --sort-engine opencl");
  if (!opencl && (!o.raw.sort.empty() || o.raw.raster) && o.common.backend == "cpu")
    throw InputError(std::string(o.raw.raster ? "--raster" : "--sort") + " needs the GL backend");
  BackendChoice choice = choose_backend(o.common.backend);
  const std::string& backend = choice.name;
  check_frame_memory(scene, s, grid, backend == "cpu");
  if (!opencl && backend != "gl" && (!o.raw.sort.empty() || o.raw.raster))
    throw InputError(std::string(o.raw.raster ? "--raster" : "--sort") + " needs the GL backend");
  if (opencl && backend == "cpu" && (o.engine.handover != "auto" || o.engine.handover_sync != "auto"))
    throw InputError("--handover and --handover-sync choose how GL hands the map to OpenCL: "
                     "use --backend gl");
  // Created now (as .partial), so that an output that cannot be written is found before the
  // render; renamed into place together at the end, or neither is left.
  OutputFile output(o.output);
  std::optional<OutputFile> hdr_output;
  if (!o.hdr_output.empty()) hdr_output.emplace(o.hdr_output);
  announce(choice, o.quiet);

  unsigned threads = cpu::resolve_threads(o.common.threads);
  cpu::FrameResult r;
  nlohmann::json engine_stats = {{"engine", o.engine.engine}};
  std::string sort_used = s.gather == GATHER_VOXEL           ? "radix"
                          : s.gather == GATHER_LEXICOGRAPHIC ? "comparison"
                                                             : "none";
  if (backend == "cpu") {
    bool show_progress = !o.quiet && (o.progress || isatty(STDERR_FILENO));
    ProgressBar bar(show_progress);
    cpu::VoxelBuilder builder = make_voxel_builder(o, sort_used);
    r = cpu::render_frame(scene, s, threads, [&](double f) { bar(f); }, builder);
  } else {
#ifdef CAUSTICS_HAVE_GL
    gl::Renderer renderer(scene, s);
    gl::FrameOptions fo;
    fo.raster = o.raw.raster;
#ifdef CAUSTICS_HAVE_INTEROP
    std::unique_ptr<interop::OpenClBuilder> cl_builder;
    if (opencl) {
      interop::BuilderOptions bo;
      bo.device = {o.engine.cl_platform, o.engine.cl_device};
      bo.sort = o.raw.sort.empty() ? cl::SortKind::counting : cl::parse_sort_kind(o.raw.sort);
      bo.path = interop::parse_path(o.engine.handover);
      bo.sync = interop::parse_sync(o.engine.handover_sync);
      cl_builder = interop::make_opencl_builder(renderer, bo);
      fo.external = cl_builder.get();
      sort_used = cl_builder->describe();
    }
#else
    if (opencl) throw InputError("--sort-engine opencl: this build has no GL-OpenCL handover");
#endif
    if (!opencl) {
      fo.sort =
          o.raw.sort.empty() ? gl::default_sort(s.gather) : gl::parse_sort_method(o.raw.sort);
      if (s.gather == GATHER_VOXEL || s.gather == GATHER_LEXICOGRAPHIC)
        sort_used = gl::sort_method_name(fo.sort);
    }
    gl::FrameResult g = renderer.render_frame(fo);
    r.image = std::move(g.image);
    r.emitted = g.emitted;
    r.stored = g.stored;
    r.voxels_used = g.voxels_used;
    r.grid = g.grid;
    r.outside = g.outside;
#ifdef CAUSTICS_HAVE_INTEROP
    if (cl_builder && o.stats) {  // the external build counts no voxels: count them here
      r.voxels_used = 0;
      for (const VoxelRange& v : renderer.read_voxels()) r.voxels_used += v.end > v.begin;
      const cl::StageTimes t = cl_builder->last_times();
      engine_stats["device"] = cl_builder->device().summary();
      engine_stats["handover"] = interop::path_name(cl_builder->path());
      engine_stats["handover_sync"] = interop::sync_name(cl_builder->sync());
      engine_stats["opencl_ms"] = {{"upload", t.upload_ms}, {"keys", t.keys_ms},
                                   {"sort", t.sort_ms},     {"gather", t.gather_ms},
                                   {"voxels", t.voxels_ms}, {"download", t.download_ms}};
    }
#endif
    r.trace_ms = g.trace_ms;
    r.sort_ms = g.sort_ms;
    r.build_ms = g.build_ms;
    r.render_ms = g.render_ms;
    r.total_ms = g.total_ms;
#endif
  }
  // Photons the voxel grid left out change the picture, grown cells the speed: say so.
  const std::string warning =
      s.gather == GATHER_VOXEL ? grid_warning(r.grid, s.eps, r.outside) : "";
  if (!warning.empty() && !o.quiet)
    std::fprintf(stderr, "caustics: warning: %s\n", warning.c_str());
  write_image(r.image, output, s.exposure);
  if (hdr_output) write_image(r.image, *hdr_output, s.exposure);
  commit_all(hdr_output ? std::vector<OutputFile*>{&output, &*hdr_output}
                        : std::vector<OutputFile*>{&output});

  if (o.stats) {
    nlohmann::json j = {
        {"scene", scene.name},
        {"backend", backend},
        {"threads", threads},
        {"sort", sort_used},
        {"sort_engine", engine_stats},
        {"raster", o.raw.raster},
        {"image", {s.image_width, s.image_height}},
        {"eps", s.eps},
        {"depth", s.max_depth},
        {"kernel", kernel_name(s.kernel)},
        {"gather", gather_name(s.gather)},
        {"photons_emitted", r.emitted},
        {"photons_stored", r.stored},
        {"voxels_used", r.voxels_used},
        {"grid",
         {{"mode", grid_mode_name(s.grid)},
          {"origin", {r.grid.origin.x, r.grid.origin.y, r.grid.origin.z}},
          {"cell", r.grid.cell},
          {"dims", {r.grid.dims.x, r.grid.dims.y, r.grid.dims.z}},
          {"grew", r.grid.grew()},
          {"clipped", r.grid.clipped()},
          {"photons_outside", r.outside.photons},
          {"power_outside", r.outside.power_share}}},
        {"times_ms",
         {{"trace", r.trace_ms},
          {"sort", r.sort_ms},
          {"build", r.build_ms},
          {"render", r.render_ms},
          {"total", r.total_ms}}},
        {"output", o.output}};
    std::cout << j.dump() << std::endl;
  } else if (!o.quiet) {
    std::fprintf(stderr, "wrote %s (%u x %u, %u of %u photons stored, %.0f ms)\n",
                 o.output.c_str(), s.image_width, s.image_height, r.stored, r.emitted,
                 r.total_ms);
  }
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"caustics: real-time caustics by GPU photon mapping"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "caustics 0.1.0");

  RenderOptions ro;
  CLI::App* render = app.add_subcommand("render", "render one frame to an image");
  add_common_options(*render, ro.common, ro.raw);
  add_frame_options(*render, ro.common, ro.raw);
  render->add_option("--output,-o", ro.output, "output image (.png tone mapped, .pfm linear HDR)")
      ->capture_default_str();
  render->add_option("--hdr", ro.hdr_output, "also write the linear image here (.pfm)");
  add_pass_options(*render, ro.raw);
  add_sort_engine_options(*render, ro.engine);
  render->add_flag("--stats", ro.stats, "print a JSON line: photons, voxels, each pass's time");
  render->add_flag("--quiet,-q", ro.quiet, "no progress bar or summary");
  render->add_flag("--progress", ro.progress, "progress bar even when stderr is not a terminal");

  BenchOptions bo;
  RawOptions braw;
  std::string bench_size;
  CLI::App* bench = app.add_subcommand("bench", "time each pass per photon count and method");
  add_common_options(*bench, bo.common, braw);
  bench->add_option("--size", bench_size, "image size WxH (default 1920x1080)")
      ->check(pair_validator("--size", MAX_IMAGE_SIDE));
  bench->add_option("--grids", bo.photon_grids, "photon grid sides to sweep (default per backend)")
      ->check(integer_validator(1, MAX_CLI_PHOTON_GRID_SIDE));
  bench->add_option("--methods", bo.methods, "methods to run (default: all)");
  bench->add_option("--warmup", bo.warmup, "warm-up frames per row (CPU 1, GL 5)");
  bench->add_option("--frames", bo.frames, "timed frames per row, median reported (CPU 3, GL 50)");
  bench->add_option("--json", bo.json_path, "write the results as JSON");
  bench->add_option("--chart", bo.chart_path, "write an SVG chart of fps against photons");
  bench->add_option("--cl-platform", bo.engine.cl_platform,
                    "GL: the OpenCL rows' platform (index or part of the name)");
  bench->add_option("--cl-device", bo.engine.cl_device,
                    "GL: the OpenCL rows' device (index or part of the name)");
  bench->add_option("--handover", bo.engine.handover,
                    "GL: the OpenCL rows' handover: auto (every path that runs here), "
                    "gl_sharing, external_memory, staged")
      ->check(CLI::IsMember({"auto", "gl_sharing", "external_memory", "staged"}))
      ->capture_default_str();
  bench->add_option("--brute-budget", bo.brute_budget_s,
                    "skip brute force where its estimated frame time exceeds this (s)")
      ->check(number_validator(non_negative_complaint))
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
    resolve(bo.common, braw, scene, bo.settings);
    // The reports are written after the whole bench: find out now that they can be. (The CPU
    // bench checks each row's memory before the first.)
    for (const std::string& path : {bo.json_path, bo.chart_path})
      if (!path.empty()) OutputFile probe(path);  // created and removed again
    BackendChoice choice = choose_backend(bo.common.backend);
    announce(choice, false);
#ifdef CAUSTICS_HAVE_GL
    if (choice.name == "gl") {
      choice.context.reset();  // the bench makes its own
      return bench_gl(bo);
    }
#endif
    if (bo.engine.handover != "auto" || !bo.engine.cl_platform.empty() ||
        !bo.engine.cl_device.empty())
      throw InputError("--handover, --cl-platform and --cl-device choose the GL bench's opencl "
                       "rows; the CPU bench has none (use --backend gl)");
    return bench_cpu(bo);
  } catch (const InputError& e) {
    std::fprintf(stderr, "caustics: error: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "caustics: error: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}

}  // namespace
}  // namespace caustics::app

int main(int argc, char** argv) { return caustics::app::run(argc, argv); }
