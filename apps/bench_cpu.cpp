// `caustics bench --backend cpu`: the CPU reference's passes per photon count and gather method.
#include <chrono>
#include <cstdio>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/error.h"
#include "cpu/parallel.h"
#include "cpu/pipeline.h"

namespace caustics::app {

int bench_cpu(const BenchOptions& o) {
  Scene scene = load_scene(o.common.scene);
  unsigned threads = cpu::resolve_threads(o.common.threads);
  std::vector<unsigned> grids(o.photon_grids.begin(), o.photon_grids.end());
  if (grids.empty()) grids = std::vector<unsigned>{128, 256, 512, 1024};
  std::vector<std::string> methods = o.methods;
  if (methods.empty()) methods = {"brute", "lexicographic", "voxel"};
  unsigned warmup = o.warmup ? o.warmup : 1, frames = o.frames ? o.frames : 3;

  BenchHeader header =
      make_bench_header("cpu (" + std::to_string(threads) + " threads)", scene.name, o.settings,
                        warmup, frames);
  // Every row's memory before the first is timed: a refused bench prints only its error.
  for (unsigned grid : grids) {
    set_photon_grid(scene, grid, grid);
    for (const std::string& method : methods) {
      RenderSettings s = o.settings;
      s.gather = parse_gather(method);
      check_frame_memory(scene, s, initial_grid(scene, s), true);
    }
  }
  std::vector<BenchRow> rows;
  for (unsigned grid : grids) {
    set_photon_grid(scene, grid, grid);
    for (const std::string& method : methods) {
      RenderSettings s = o.settings;
      s.gather = parse_gather(method);
      BenchRow row;
      row.grid = grid;
      row.photons = grid * grid;
      row.method = method;
      if (s.gather == GATHER_BRUTE) {
        // Estimate from a frame at 1/8 of the resolution on each axis before committing to it.
        RenderSettings small = s;
        small.image_width = std::max(1u, s.image_width / 8);
        small.image_height = std::max(1u, s.image_height / 8);
        cpu::FrameResult probe = cpu::render_frame(scene, small, threads);
        double estimate_ms = probe.render_ms * (double(s.image_width) * s.image_height) /
                             (double(small.image_width) * small.image_height);
        if (skip_over_budget(row, estimate_ms, o.brute_budget_s, warmup + frames)) {
          rows.push_back(row);
          continue;
        }
      }
      FrameSamples samples;
      for (unsigned f = 0; f < warmup + frames; ++f) {
        cpu::FrameResult r = cpu::render_frame(scene, s, threads);
        if (f < warmup) continue;
        samples.add(r);
        row.stored = r.stored;
      }
      samples.fill(row);
      rows.push_back(row);
      std::fprintf(stderr, "  %u photons, %s: %.1f ms\n", row.photons, method.c_str(),
                   row.frame_ms);
    }
  }
  report_bench(header, rows, o.json_path, o.chart_path);
  return 0;
}

}  // namespace caustics::app
