#include "apps/bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/names.h"
#include "core/output_file.h"

namespace caustics::app {
namespace {

// The paper's frame rates (fps) at 1920x1080, eps 0.04, depth 5.
struct PaperPoint {
  const char* series;
  unsigned photons;
  double fps;
};
const PaperPoint kPaper[] = {
    {"paper lexicographic, HD 5870", 16384, 20}, {"paper lexicographic, HD 5870", 65536, 8},
    {"paper lexicographic, HD 5870", 262144, 3}, {"paper voxel, HD 5870", 16384, 49.5},
    {"paper voxel, HD 5870", 65536, 35.8},       {"paper voxel, HD 5870", 262144, 18.2},
    {"paper voxel, HD 5870", 1048576, 5.2},      {"paper voxel, FX 5600", 16384, 19.5},
    {"paper voxel, FX 5600", 65536, 14.5},       {"paper voxel, FX 5600", 262144, 6.5},
    {"paper voxel, FX 5600", 1048576, 1.8},
};

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

BenchHeader make_bench_header(std::string backend, const std::string& scene,
                              const RenderSettings& settings, unsigned warmup, unsigned frames) {
  return BenchHeader{std::move(backend),
                     scene,
                     settings.image_width,
                     settings.image_height,
                     settings.eps,
                     settings.max_depth,
                     warmup,
                     frames,
                     names::grid_modes.name(settings.grid)};
}

void report_bench(const BenchHeader& header, const std::vector<BenchRow>& rows,
                  const std::string& json_path, const std::string& chart_path) {
  print_bench_table(header, rows);
  if (!json_path.empty()) write_bench_json(json_path, header, rows);
  if (!chart_path.empty()) write_bench_chart(chart_path, header, rows);
}

void print_bench_table(const BenchHeader& h, const std::vector<BenchRow>& rows) {
  std::printf(
      "caustics bench: backend %s, scene %s, %ux%u, eps %g, depth %u, voxel grid over the "
      "%s, median of %u frames after %u warm-up\n",
      h.backend.c_str(), h.scene.c_str(), h.width, h.height, double(h.eps), h.depth,
      h.voxel_grid.c_str(), h.frames, h.warmup);
  std::printf("%-9s %-9s %-30s %10s %10s %10s %10s %10s %9s\n", "photons", "stored", "method",
              "trace ms", "sort ms", "build ms", "render ms", "frame ms", "fps");
  for (const BenchRow& r : rows) {
    if (r.skipped) {
      std::printf("%-9u %-9s %-30s %s\n", r.photons, "-", r.method.c_str(), r.note.c_str());
      continue;
    }
    std::printf("%-9u %-9u %-30s %10.3f %10.3f %10.3f %10.3f %10.3f %9.2f%s%s\n", r.photons,
                r.stored, r.method.c_str(), r.trace_ms, r.sort_ms, r.build_ms, r.render_ms,
                r.frame_ms, r.fps, r.note.empty() ? "" : "  ", r.note.c_str());
  }
  std::fflush(stdout);
}

void write_bench_json(const std::string& path, const BenchHeader& h,
                      const std::vector<BenchRow>& rows) {
  nlohmann::json j;
  j["backend"] = h.backend;
  j["scene"] = h.scene;
  j["image"] = {h.width, h.height};
  j["eps"] = h.eps;
  j["depth"] = h.depth;
  j["warmup"] = h.warmup;
  j["frames"] = h.frames;
  j["voxel_grid"] = h.voxel_grid;
  for (const BenchRow& r : rows) {
    nlohmann::json row = {{"grid", r.grid},     {"photons", r.photons}, {"stored", r.stored},
                          {"method", r.method}, {"skipped", r.skipped}, {"note", r.note}};
    if (!r.skipped) {
      row["ms"] = {{"trace", r.trace_ms},
                   {"sort", r.sort_ms},
                   {"build", r.build_ms},
                   {"render", r.render_ms},
                   {"gather", r.gather_ms},
                   {"frame", r.frame_ms}};
      row["fps"] = r.fps;
      if (r.work) row["pass4_work"] = work_json(*r.work, r.render_ms);
      if (!r.programs.empty()) row["gl_programs"] = program_builds_json(r.programs);
    }
    j["rows"].push_back(row);
  }
  write_file(path, j.dump(2) + "\n");
}

double program_build_ms(const std::vector<ProgramBuild>& builds) {
  double ms = 0.0;
  for (const ProgramBuild& b : builds) ms += b.ms;
  return ms;
}

nlohmann::json program_builds_json(const std::vector<ProgramBuild>& builds) {
  const ProgramBuild* slowest = nullptr;
  for (const ProgramBuild& b : builds)
    if (slowest == nullptr || b.ms > slowest->ms) slowest = &b;
  return {{"count", builds.size()},
          {"build_ms", program_build_ms(builds)},
          {"slowest", slowest ? nlohmann::json(slowest->what) : nlohmann::json(nullptr)},
          {"slowest_ms", slowest ? slowest->ms : 0.0}};
}

nlohmann::json work_json(const Pass4Work& w, double render_ms) {
  auto per = [](uint64_t a, uint64_t b) { return b > 0 ? double(a) / double(b) : 0.0; };
  const double seconds = render_ms * 1e-3;
  nlohmann::json j = {{"pixels", w.pixels},
                      {"rays", w.rays},
                      {"shadow_rays", w.shadow_rays},
                      {"gathers", w.gathers},
                      {"photons_visited", w.visited},
                      {"photons_within_eps", w.within},
                      {"voxel_reads", w.voxel_reads},
                      {"search_reads", w.search_reads},
                      {"node_tests", w.node_tests},
                      {"primitive_tests", w.primitive_tests},
                      {"node_tests_per_ray", per(w.node_tests, w.rays + w.shadow_rays)},
                      {"primitive_tests_per_ray", per(w.primitive_tests, w.rays + w.shadow_rays)},
                      {"gather_bytes", w.gather_bytes()},
                      {"rays_per_pixel", per(w.rays, w.pixels)},
                      {"gathers_per_pixel", per(w.gathers, w.pixels)},
                      {"visited_per_gather",
                       {{"mean", per(w.visited, w.gathers)},
                        {"p50", w.visited_p50},
                        {"p99", w.visited_p99},
                        {"max", w.visited_max}}},
                      {"metaballs",
                       {{"tests", w.metaball_tests},
                        {"culled", w.metaball_culled},
                        {"segments", w.metaball_segments},
                        {"sphere_segments", w.sphere_segments},
                        {"bernstein_steps", w.bernstein_steps},
                        {"polish_steps", w.polish_steps}}},
                      {"late_gathers", w.late_gathers},
                      {"late_visited_max", w.late_visited_max},
                      {"pixels_by_points", std::vector<uint64_t>(std::begin(w.pixels_by_points),
                                                                 std::end(w.pixels_by_points))},
                      {"within_fraction", per(w.within, w.visited)}};
  if (seconds > 0) {
    j["gather_gb_per_s"] = double(w.gather_bytes()) / seconds * 1e-9;
    j["visits_per_s"] = double(w.visited) / seconds;
  }
  return j;
}

std::string work_summary(const Pass4Work& w, double render_ms) {
  auto per = [](uint64_t a, uint64_t b) { return b > 0 ? double(a) / double(b) : 0.0; };
  char text[200];
  std::snprintf(text, sizeof text,
                "%.2f rays/px, %.1f visits/gather (p99 %.0f), %.1f%% within eps, %.3f GB at "
                "%.0f GB/s",
                per(w.rays, w.pixels), per(w.visited, w.gathers), w.visited_p99,
                100.0 * per(w.within, w.visited), double(w.gather_bytes()) * 1e-9,
                render_ms > 0 ? double(w.gather_bytes()) / (render_ms * 1e-3) * 1e-9 : 0.0);
  return text;
}

bool skip_over_budget(BenchRow& row, double estimate_ms, double budget_s, unsigned frames) {
  if (estimate_ms * 1e-3 * frames <= budget_s) return false;
  char note[160];
  std::snprintf(note, sizeof note,
                "skipped: estimated %.0f ms a frame (over --brute-budget %.0f s for %u frames)",
                estimate_ms, budget_s, frames);
  row.skipped = true;
  row.note = note;
  return true;
}

void read_bench_json(const std::string& path, BenchHeader& h, std::vector<BenchRow>& rows) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open bench results '" + path + "'");
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("progressive", false))
      throw InputError("bench results '" + path +
                       "' are the progressive bench's (bench --passes): its --chart draws them");
    h.backend = j.at("backend").get<std::string>();
    h.scene = j.at("scene").get<std::string>();
    h.width = j.at("image").at(0).get<unsigned>();
    h.height = j.at("image").at(1).get<unsigned>();
    h.eps = j.at("eps").get<float>();
    h.depth = j.at("depth").get<unsigned>();
    h.warmup = j.at("warmup").get<unsigned>();
    h.frames = j.at("frames").get<unsigned>();
    h.voxel_grid = j.value("voxel_grid", std::string("bounds"));
    for (const nlohmann::json& r : j.at("rows")) {
      BenchRow row;
      row.grid = r.at("grid").get<unsigned>();
      row.photons = r.at("photons").get<unsigned>();
      row.stored = r.at("stored").get<unsigned>();
      row.method = r.at("method").get<std::string>();
      row.skipped = r.at("skipped").get<bool>();
      row.note = r.value("note", "");
      if (!row.skipped) {
        const nlohmann::json& ms = r.at("ms");
        row.trace_ms = ms.at("trace").get<double>();
        row.sort_ms = ms.at("sort").get<double>();
        row.build_ms = ms.at("build").get<double>();
        row.render_ms = ms.at("render").get<double>();
        row.gather_ms = ms.value("gather", 0.0);
        row.frame_ms = ms.at("frame").get<double>();
        row.fps = r.at("fps").get<double>();
      }
      rows.push_back(row);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError("bench results '" + path + "': " + e.what());
  }
}

std::string loglog_chart_svg(const LogLogChart& chart) {
  double xmin = chart.xmin, xmax = chart.xmax, ymin = chart.ymin, ymax = chart.ymax;
  for (const ChartSeries& s : chart.series)
    for (auto& [x, y] : s.points) {
      xmin = std::min(xmin, x), xmax = std::max(xmax, x);
      ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
  ymin = std::pow(10.0, std::floor(std::log10(ymin)));
  ymax = std::pow(10.0, std::ceil(std::log10(ymax)));
  const double W = 900, H = 560, L = 70, R = 260, T = 50, B = 60;
  auto px = [&](double x) {
    return L +
           (std::log10(x) - std::log10(xmin)) / (std::log10(xmax) - std::log10(xmin)) * (W - L - R);
  };
  auto py = [&](double y) {
    return H - B -
           (std::log10(y) - std::log10(ymin)) / (std::log10(ymax) - std::log10(ymin)) * (H - T - B);
  };
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                           "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  std::string svg;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns='http://www.w3.org/2000/svg' width='%g' height='%g' "
                "font-family='sans-serif' font-size='12'>\n<rect width='100%%' height='100%%' "
                "fill='white'/>\n<text x='%g' y='22' font-size='15'>%s</text>\n<text x='%g' "
                "y='36' font-size='10' fill='#555'>%s</text>\n",
                W, H, L, chart.title.c_str(), L, chart.subtitle.c_str());
  svg += buf;
  for (double y = ymin; y <= ymax * 1.0001; y *= 10) {
    std::snprintf(buf, sizeof buf,
                  "<line x1='%g' x2='%g' y1='%g' y2='%g' stroke='#ddd'/><text x='%g' y='%g' "
                  "text-anchor='end'>%g</text>\n",
                  L, W - R, py(y), py(y), L - 6, py(y) + 4, y);
    svg += buf;
  }
  for (double x = chart.x_first_tick; x <= xmax * 1.0001; x *= chart.x_tick_factor) {
    if (x < xmin * 0.9999) continue;
    std::snprintf(buf, sizeof buf,
                  "<line x1='%g' x2='%g' y1='%g' y2='%g' stroke='#ddd'/><text x='%g' y='%g' "
                  "text-anchor='middle'>%s</text>\n",
                  px(x), px(x), T, H - B, px(x), H - B + 16, chart.x_tick_label(x).c_str());
    svg += buf;
  }
  std::snprintf(buf, sizeof buf,
                "<text x='%g' y='%g' text-anchor='middle'>%s</text><text x='16' y='%g' "
                "transform='rotate(-90 16 %g)' text-anchor='middle'>%s</text>\n",
                (L + W - R) / 2, H - 20, chart.x_label.c_str(), (T + H - B) / 2, (T + H - B) / 2,
                chart.y_label.c_str());
  svg += buf;
  int index = 0;
  for (const ChartSeries& series : chart.series) {
    const char* c = colours[index % 10];
    const char* dash = series.dashed ? " stroke-dasharray='6 4'" : "";
    std::string d;
    for (auto& [x, y] : series.points) {
      std::snprintf(buf, sizeof buf, "%s%g,%g", d.empty() ? "" : " ", px(x), py(y));
      d += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<polyline points='%s' fill='none' stroke='%s' stroke-width='2'%s/>\n", d.c_str(),
                  c, dash);
    svg += buf;
    if (series.markers) {
      for (auto& [x, y] : series.points) {
        std::snprintf(buf, sizeof buf, "<circle cx='%g' cy='%g' r='3' fill='%s'/>\n", px(x),
                      py(y), c);
        svg += buf;
      }
    }
    std::snprintf(buf, sizeof buf,
                  "<line x1='%g' x2='%g' y1='%g' y2='%g' stroke='%s' stroke-width='2'%s/><text "
                  "x='%g' y='%g'>%s</text>\n",
                  W - R + 12, W - R + 36, T + 10 + 18.0 * index, T + 10 + 18.0 * index, c, dash,
                  W - R + 42, T + 14 + 18.0 * index, series.name.c_str());
    svg += buf;
    ++index;
  }
  svg += "</svg>\n";
  return svg;
}

void write_bench_chart(const std::string& path, const BenchHeader& h,
                       const std::vector<BenchRow>& rows) {
  // Series: method -> (photons, fps), ours then the paper's.
  std::map<std::string, std::vector<std::pair<double, double>>> ours;
  for (const BenchRow& r : rows)
    if (!r.skipped && r.fps > 0) ours[r.method].push_back({double(r.photons), r.fps});
  std::map<std::string, std::vector<std::pair<double, double>>> paper;
  for (const PaperPoint& p : kPaper) paper[p.series].push_back({double(p.photons), p.fps});
  LogLogChart chart;
  char title[256];
  std::snprintf(title, sizeof title,
                "caustics bench: frames per second against photons (%s, %ux%u, eps %g, depth %u)",
                h.scene.c_str(), h.width, h.height, double(h.eps), h.depth);
  chart.title = title;
  chart.subtitle = h.backend;
  chart.x_label = "photons";
  chart.y_label = "fps";
  chart.xmin = 1e4, chart.xmax = 2e7, chart.ymin = 0.1, chart.ymax = 10.0;
  chart.x_first_tick = 16384;
  chart.x_tick_factor = 4;
  chart.x_tick_label = [](double x) {
    char t[32];
    std::snprintf(t, sizeof t, "%gK", x / 1024);
    return std::string(t);
  };
  for (auto& [name, pts] : ours) chart.series.push_back({name, pts, false, true});
  for (auto& [name, pts] : paper) chart.series.push_back({name, pts, true, true});
  write_file(path, loglog_chart_svg(chart));
}

}  // namespace caustics::app
