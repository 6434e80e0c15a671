// The subcommands of the `caustics` CLI. main.cpp parses the options (CLI11) and calls these;
// each returns the process exit code (0 ok, 1 runtime failure, 2 bad input).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli/options.h"
#include "core/settings.h"
#include "render/renderer.h"

namespace caustics::app {

struct BenchOptions {
  cli::CommonOptions common;
  RenderSettings settings;            // image size, eps, depth, kernel (gather is swept)
  std::vector<uint> photon_grids;     // grid sides to sweep (128 = 128x128 photons)
  std::vector<std::string> methods;   // which methods to run; empty = all
  // Warm-up and timed frames per row (median of the timed ones); unset = the backend's default
  // (CPU: 1 and 3; GL: 5 and 50). --warmup 0 is no warm-up.
  std::optional<unsigned> warmup;
  unsigned frames = 0;
  std::string json_path;              // write results as JSON ("" = no)
  std::string chart_path;             // write an SVG chart ("" = no)
  double brute_budget_s = 60.0;       // skip brute force where its estimate exceeds this
  bool work = false;                  // count pass 4's work per row (the CPU reference's frame)
  // GL: --shared-gather, --wide-gather and --gather-planes for every method
  uint32_t shared_gather_visits = PipelineOptions{}.shared_gather_visits;
  uint32_t wide_gather_visits = PipelineOptions{}.wide_gather_visits;
  uint32_t gather_planes = PipelineOptions{}.gather_planes;
  // GL: the OpenCL rows' device and handover paths (--handover auto: every path that runs).
  cli::SortEngineOptions engine;
  // The progressive bench (bench_progressive): passes per grid until `passes` or `seconds`
  // (either given makes the bench progressive), the radius schedule, the reference image to
  // measure the error against ("": the passes' own estimate) and the error to time.
  cli::ProgressiveOptions progressive;
  std::string reference;
  double target_error = 0.01;
};

// The bench on `device` (apps/bench.cpp).
int bench(const BenchOptions& options, Device& device);
// Its progressive form (apps/bench_progressive.cpp): passes per second and error per pass.
int bench_progressive(const BenchOptions& options, Device& device);
// Runs caustics-view from this binary's folder with `args` (apps/view.cpp); returns only if it
// cannot (RuntimeError naming the missing file).
int run_view(const std::vector<std::string>& args);

}  // namespace caustics::app
