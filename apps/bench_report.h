// Benchmark rows and their reports (table, JSON, SVG chart), shared by every backend's bench.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/frame.h"
#include "core/settings.h"

namespace caustics::app {

struct BenchRow {
  unsigned grid = 0;         // photon grid side (photons = grid^2)
  unsigned photons = 0;      // emitted photons
  unsigned stored = 0;       // photons in the map
  std::string method;        // e.g. "brute", "lexicographic", "voxel", "voxel/radix", "raster"
  double trace_ms = 0, sort_ms = 0, build_ms = 0, render_ms = 0, frame_ms = 0;
  double gather_ms = 0;      // of render_ms: the deferred gather's passes (GL), else 0
  double fps = 0;
  bool skipped = false;
  std::string note;          // why skipped, or anything the reader should know
  std::optional<Pass4Work> work;  // bench --work: pass 4's work, counted by the CPU reference
  // GL: the programs compiled while the row's frames ran (its warm-up's, where its method
  // needed a kernel that the rows before it had not)
  std::vector<ProgramBuild> programs;
};

// The builds' time in all (ms).
double program_build_ms(const std::vector<ProgramBuild>& builds);
// Program builds as JSON: count, build_ms (in all), slowest and slowest_ms (render --stats'
// gl_programs, the bench's rows).
nlohmann::json program_builds_json(const std::vector<ProgramBuild>& builds);

// Pass 4's work as JSON, with the rates it implies at `render_ms` a pass: per pixel and per
// gather, and the gathers' bytes and photon visits per second (render --stats --work and the
// bench's JSON).
nlohmann::json work_json(const Pass4Work& work, double render_ms);
// The same in a few words, for the bench's table: "2.1 rays/px, 37 visits/gather (p99 210),
// 31% within eps, 1.2 GB at 110 GB/s".
std::string work_summary(const Pass4Work& work, double render_ms);

struct BenchHeader {
  std::string backend;  // "cpu (2 threads)", "gl (NVIDIA H100 ...)"
  std::string scene;
  unsigned width = 0, height = 0;
  float eps = 0;
  unsigned depth = 0;
  unsigned warmup = 0, frames = 0;
  std::string voxel_grid = "bounds";  // --grid (results written before it existed: bounds)
};

// The header of a bench run: the backend's description and the settings every row shares.
BenchHeader make_bench_header(std::string backend, const std::string& scene,
                              const RenderSettings& settings, unsigned warmup, unsigned frames);

// The end of every bench run: the table on stdout, and the JSON and the chart where asked for
// ("" = not).
void report_bench(const BenchHeader& header, const std::vector<BenchRow>& rows,
                  const std::string& json_path, const std::string& chart_path);

void print_bench_table(const BenchHeader& header, const std::vector<BenchRow>& rows);
void write_bench_json(const std::string& path, const BenchHeader& header,
                      const std::vector<BenchRow>& rows);
// A log-log line chart as SVG: the bench's and the progressive bench's.
struct ChartSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
  bool dashed = false;
  bool markers = true;
};
struct LogLogChart {
  std::string title, subtitle, x_label, y_label;
  double xmin = 1, xmax = 10, ymin = 1, ymax = 10;  // at least this range (widened to the data)
  double x_first_tick = 1, x_tick_factor = 10;
  std::function<std::string(double)> x_tick_label;
  std::vector<ChartSeries> series;
};
std::string loglog_chart_svg(const LogLogChart& chart);

// fps against photon count (log-log), one line per method, with the paper's figures
// (Radeon HD 5870 and Quadro FX 5600, Tables 1 and 2) beside them.
void write_bench_chart(const std::string& path, const BenchHeader& header,
                       const std::vector<BenchRow>& rows);

// Brute force only where it finishes: marks `row` skipped, with a note saying why, when `frames`
// frames of `estimate_ms` would exceed `budget_s` seconds. Returns whether it did.
bool skip_over_budget(BenchRow& row, double estimate_ms, double budget_s, unsigned frames);

// Reads what write_bench_json wrote (rows of several files may be charted together). Throws
// InputError naming the file where it is not such a file.
void read_bench_json(const std::string& path, BenchHeader& header, std::vector<BenchRow>& rows);

// Median of the samples (the mean of the two middle ones for an even count).
double median(std::vector<double> samples);

// The per-pass times of a row's timed frames; fill() writes their medians (and the fps of the
// median frame) into the row.
struct FrameSamples {
  std::vector<double> trace, sort, build, render, gather, frame;
  void add(const PassTimes& r) {
    trace.push_back(r.trace_ms);
    sort.push_back(r.sort_ms);
    build.push_back(r.build_ms);
    render.push_back(r.render_ms);
    gather.push_back(r.gather_ms);
    frame.push_back(r.total_ms);
  }
  void fill(BenchRow& row) const {
    row.trace_ms = median(trace);
    row.sort_ms = median(sort);
    row.build_ms = median(build);
    row.render_ms = median(render);
    row.gather_ms = median(gather);
    row.frame_ms = median(frame);
    row.fps = row.frame_ms > 0 ? 1000.0 / row.frame_ms : 0.0;
  }
};

}  // namespace caustics::app
