// caustics-view: the interactive viewer (`caustics view` runs it). The same scene files and
// render options as `caustics render` (src/cli/options.h), in a GLFW window where the four passes
// run every frame, with the panel and overlay of ui.cpp; or, with --headless, in an offscreen
// framebuffer of a headless EGL context, for timing the viewer's loop where no window can be
// opened (a GPU server).
//
//   caustics view [SCENE] [options]                     interactive
//   caustics view --screenshot F.png --frames N         N frames, save the last, exit
//   caustics view --bench-frames N [--warmup W]         time N frames, print a JSON line
//
// Exit codes as the CLI's: 0 ok, 1 runtime failure (no window, a GL error), 2 bad input.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/allocator.h"
#include "cli/options.h"
#include "core/error.h"
#include "gl/context.h"
#include "view/frame_pacer.h"
#include "view/ui.h"
#include "view/viewer.h"
#include "view/window.h"

namespace caustics::view {
namespace {

struct Options {
  cli::CommonOptions common;
  cli::RawOptions raw;
  cli::SortEngineOptions engine;
  std::string screenshot;  // save the last frame here, then exit
  unsigned frames = 0;     // exit after this many frames (0: when the window closes)
  unsigned bench_frames = 0;
  unsigned warmup = 10;
  bool paused = false;
  bool no_accumulate = false;
  unsigned temporal = 0;
  bool measure_flicker = false;
  bool no_panel = false;
  float speed = 1.0f;
  bool headless = false;
  bool vsync = false;
  bool gl_debug = false;
};

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Where frames go without a window: an rgba8 framebuffer in a headless EGL context.
struct Offscreen {
  std::unique_ptr<gl::HeadlessContext> context;
  OffscreenTarget target;
  Offscreen(uvec2 size, bool debug) : context(gl::HeadlessContext::create({debug})), target(size) {}
};

// The bench's samples: wall times of frames and the GPU times that arrived for them.
struct BenchLog {
  std::vector<double> frame_ms;
  std::vector<PassTimes> passes;
  // --measure-flicker: each timed frame's shown image against the one before, RMS over pixels
  // and channels, relative to the image's mean.
  std::vector<double> flicker;
  Image previous;

  void add_shown(const Image& shown) {
    if (!previous.pixels.empty()) {
      const double mean = mean_radiance(shown);
      if (mean > 0.0) flicker.push_back(rms_difference(shown, previous) / mean);
    }
    previous = shown;
  }

  void print(const Viewer& viewer, uvec2 size) const {
    double sum = 0.0;
    for (double ms : frame_ms) sum += ms;
    const double mean = frame_ms.empty() ? 0.0 : sum / double(frame_ms.size());
    auto pass = [&](double PassTimes::*field) {
      std::vector<double> v;
      for (const PassTimes& t : passes) v.push_back(t.*field);
      return median(v);
    };
    const double gpu_total = pass(&PassTimes::total_ms);
    const ViewSettings& s = viewer.settings();
    nlohmann::json j = {{"scene", s.scene},
                        {"device", viewer.device().device_name()},
                        {"image", {size.x, size.y}},
                        {"photons", viewer.photons_emitted()},
                        {"eps", s.render.eps},
                        {"gather", names::gathers.name(s.render.gather)},
                        {"frames", frame_ms.size()},
                        {"frame_ms", {{"mean", mean}, {"median", median(frame_ms)}}},
                        {"gpu_ms",
                         {{"animate", pass(&PassTimes::animate_ms)},
                          {"trace", pass(&PassTimes::trace_ms)},
                          {"sort", pass(&PassTimes::sort_ms)},
                          {"build", pass(&PassTimes::build_ms)},
                          {"render", pass(&PassTimes::render_ms)},
                          {"total", gpu_total}}},
                        // How much longer a frame of the viewer takes than the four passes alone.
                        {"overhead", gpu_total > 0.0 ? mean / gpu_total - 1.0 : 0.0},
                        {"temporal_frames", s.temporal_frames},
                        {"accumulate", s.accumulate}};
    if (!flicker.empty()) {
      double f = 0.0;
      for (double x : flicker) f += x;
      j["flicker"] = {{"mean", f / double(flicker.size())}, {"median", median(flicker)},
                      {"frames", flicker.size()}};
    }
    std::cout << j.dump() << std::endl;
    std::fprintf(stderr, "view: %zu frames, mean %.3f ms a frame (%.1f fps); GPU passes %.3f ms\n",
                 frame_ms.size(), mean, mean > 0.0 ? 1000.0 / mean : 0.0, gpu_total);
  }
};

int run(Options& o) {
  Scene scene;  // resolve() checks the scene and the options as `caustics render` does
  ViewSettings settings;
  cli::resolve(o.common, o.raw, scene, settings.render);
  settings.scene = o.common.scene;
  if (o.common.photons_given) settings.photons = uvec2(o.common.photons_x, o.common.photons_y);
  settings.pipeline = cli::resolve_pipeline(o.raw, o.engine);
  // The viewer draws the image where it was rendered, as a GL texture: a backend that cannot
  // present is refused before a window opens (auto is the GL backend here, even in software).
  DeviceOptions device_options = cli::resolve_device(o.common);
  if (device_options.backend == Backend::cpu) check_presents(*open_device(device_options));
  device_options.backend = Backend::gl;
  check_pipeline(Backend::gl, settings.render, settings.pipeline);
  settings.paused = o.paused;
  settings.speed = o.speed;
  settings.accumulate = !o.no_accumulate;
  settings.temporal_frames = o.temporal;
  uvec2 size(1280u, 720u);  // a window, not the scene's 1920 x 1080, unless --size says so
  if (!o.raw.size.empty()) cli::parse_pair(o.raw.size, size.x, size.y);
  const VoxelGrid grid = initial_grid(scene, settings.render);
  make_frame_params(scene, settings.render, grid);
  RenderSettings on_host = settings.render;  // the host keeps a window's image (screenshots)
  on_host.image_width = size.x;
  on_host.image_height = size.y;
  check_frame_memory(scene, on_host, grid, false);
  if (!o.screenshot.empty()) check_image_path(o.screenshot, "--screenshot");
  // Written after the frames: find out now that it can be (created and removed again).
  if (!o.screenshot.empty()) OutputFile probe(o.screenshot);

  const unsigned warmup = std::max(o.warmup, 1u);  // frame 0's time includes the start-up
  const unsigned stop_after = o.bench_frames > 0
                                  ? warmup + o.bench_frames
                                  : (o.frames > 0 ? o.frames : (o.screenshot.empty() ? 0 : 1));
  if (o.measure_flicker && o.bench_frames == 0)
    throw InputError("--measure-flicker measures the frames of --bench-frames: give it too");
  if (o.headless && stop_after == 0)
    throw InputError(
        "--headless needs --frames, --screenshot or --bench-frames (it has no window to close)");
  // Counted runs step the animation by a fixed 1/60 s, so that frame N is the same picture on
  // every machine; interactive ones follow the clock.
  const bool fixed_step = stop_after > 0;

  std::unique_ptr<Window> window;
  std::unique_ptr<Offscreen> offscreen;
  if (o.headless) {
    offscreen = std::make_unique<Offscreen>(size, o.gl_debug);
  } else {
    window = std::make_unique<Window>(
        Window::Options{size, "caustics - " + settings.scene, o.gl_debug, o.vsync});
  }
  gl::enable_debug_output(o.gl_debug);

  {
    device_options.use_current_context = true;
    std::unique_ptr<Device> device = open_device(device_options);
    Viewer viewer(settings, size, *device);
    Ui ui(window ? window->handle() : nullptr);
    ui.panel_visible = !o.no_panel;
    std::unique_ptr<Controls> controls;
    if (window) controls = std::make_unique<Controls>(*window, viewer, ui);
    FramePacer pacer(2);
    FrameStats stats;
    BenchLog bench;
    uint64_t timed_frames = 0;
    Clock::time_point last_end = Clock::now();
    for (unsigned frame = 0; stop_after == 0 || frame < stop_after; ++frame) {
      if (window && !window->poll_events()) break;
      const float dt = fixed_step ? 1.0f / 60.0f : float(std::min(stats.frame_ms, 100.0) * 1e-3);
      if (controls) controls->update(dt);

      pacer.begin_frame();
      const uvec2 target_size = window ? window->framebuffer_size() : size;
      const GLuint target = offscreen ? offscreen->target.framebuffer.id() : 0;
      viewer.frame(dt, target_size, target);
      glBindFramebuffer(GL_FRAMEBUFFER, target);
      ui.frame(viewer, stats, dt, target_size);
      if (window) window->swap();
      pacer.end_frame();

      // With at most two frames queued, the time between frame ends is, in the steady state,
      // the time the GPU takes for a frame.
      const Clock::time_point end = Clock::now();
      const double ms = ms_between(last_end, end);
      last_end = end;
      stats.frame_ms = frame == 0              ? 0.0
                       : stats.frame_ms == 0.0 ? ms
                                               : 0.9 * stats.frame_ms + 0.1 * ms;
      const bool timing = o.bench_frames > 0 && frame >= warmup;
      if (timing) bench.frame_ms.push_back(ms);
      if (timing && o.measure_flicker) bench.add_shown(viewer.shown_image());
      if (viewer.timed_frames() != timed_frames) {
        timed_frames = viewer.timed_frames();
        if (timing) bench.passes.push_back(*viewer.pass_times());
      }
    }
    if (o.bench_frames > 0) bench.print(viewer, window ? window->framebuffer_size() : size);
    if (!o.screenshot.empty()) {
      viewer.screenshot(o.screenshot);
      std::fprintf(stderr, "wrote %s\n", o.screenshot.c_str());
    }
    gl::throw_gl_errors("the viewer's frames");
  }
  return 0;
}

}  // namespace
}  // namespace caustics::view

int main(int argc, char** argv) {
  using namespace caustics;
  keep_freed_memory();
  CLI::App app{"caustics view: real-time caustics in a window (the GPU pipeline every frame)"};
  view::Options o;
  cli::add_scene_option(app, o.common);
  app.add_option("--backend,-b", o.common.backend,
                 "gl or auto (both the GL pipeline: the viewer draws GL textures; cpu cannot)")
      ->check(CLI::IsMember(names::backends.names()))
      ->capture_default_str();
  cli::add_settings_options(app, o.raw);
  cli::add_frame_options(app, o.common, o.raw);
  cli::add_pass_options(app, o.raw);
  cli::add_sort_engine_options(app, o.engine);
  app.add_option("--screenshot", o.screenshot,
                 "render --frames frames (default 1), save the image shown (.png, .pfm, .exr), exit");
  app.add_option("--frames", o.frames, "exit after this many frames");
  app.add_option("--bench-frames", o.bench_frames,
                 "time this many frames after --warmup, print a JSON line (mean frame time, GPU "
                 "pass times), exit");
  app.add_option("--warmup", o.warmup, "frames before --bench-frames starts timing")
      ->capture_default_str();
  app.add_flag("--paused", o.paused, "start with the blobs' animation paused");
  app.add_flag("--no-accumulate", o.no_accumulate,
               "every frame on its own (default: while nothing moves, each frame is a further "
               "progressive pass and the window shows their mean)");
  app.add_option("--temporal", o.temporal,
                 "while the view moves: new photons each frame, averaged over about this many "
                 "frames (a steadier caustic that trails the motion; 0 = off)")
      ->check(CLI::Range(0u, 1000u))
      ->capture_default_str();
  app.add_flag("--measure-flicker", o.measure_flicker,
               "with --bench-frames: the shown image's change from frame to frame (RMS over its "
               "mean) in the JSON line; reads every frame back, so its frame times include that");
  app.add_flag("--no-panel", o.no_panel,
               "start with the panel hidden (H shows it), the overlay only");
  app.add_option("--speed", o.speed, "animation speed (animation seconds per second)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--headless", o.headless,
               "no window: an offscreen framebuffer in a headless EGL context (with --frames, "
               "--screenshot or --bench-frames)");
  app.add_flag("--vsync", o.vsync, "wait for the display's refresh (off: as fast as the GPU goes)");
  app.add_flag("--gl-debug", o.gl_debug, "a debug GL context with synchronous debug output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "caustics view: error: %s (see caustics view --help)\n",
                 one_line(e.what()).c_str());
    return 2;
  }
  try {
    return view::run(o);
  } catch (const InputError& e) {
    std::fprintf(stderr, "caustics view: error: %s\n", cli::error_line(e).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "caustics view: error: %s\n", cli::error_line(e).c_str());
    return 1;
  }
}
