// `caustics bench --passes N` (or --seconds S): progressive passes (render/progressive.h) per
// photon grid, through the same Renderer interface as every other bench row. For each grid:
// passes per second, and the error after 1, 2, 4, ... passes and at the end, with the time it
// took. The error is measured against --reference where given (a long `render --passes` run of
// the same scene and size), relative to the reference's mean caustic radiance: RMSE over every
// pixel and channel, divided by the mean of the caustic term over the caustic's pixels. The
// caustic term is the reference less the direct light (the same passes with no gather); its
// pixels are those where it exceeds 1% of its peak. Without a reference, the passes' own
// estimate (the even and odd passes' difference, relative to the image's mean) is reported.
// The time to reach --target-error is the first measured pass count at or below it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/error.h"
#include "core/names.h"
#include "core/output_file.h"
#include "render/progressive.h"

namespace caustics::app {
namespace {

struct Sample {
  uint32_t passes = 0;
  double seconds = 0;
  double estimate = -1;  // the passes' own estimate (relative to the image's mean)
  double error = -1;     // against the reference (relative to its mean caustic radiance)
};

struct ProgressiveRow {
  unsigned grid = 0, photons = 0, stored = 0;
  uint32_t passes = 0;
  double seconds = 0;
  double ms_per_pass = 0;
  std::vector<Sample> samples;
  std::optional<Sample> reached;  // the first sample at or below the target
  std::string note;
};

// The reference's caustic: the mean of its caustic term over the caustic's pixels.
struct Reference {
  Image image;
  double caustic_mean = 0;
  size_t caustic_pixels = 0;
};

Reference caustic_of(Image reference, const Image& direct) {
  Reference r;
  std::vector<double> term(reference.pixels.size());
  double peak = 0;
  for (size_t i = 0; i < term.size(); ++i) {
    const vec3 c = reference.pixels[i] - direct.pixels[i];
    term[i] = (double(c.x) + double(c.y) + double(c.z)) / 3.0;
    peak = std::max(peak, term[i]);
  }
  double sum = 0;
  for (double t : term) {
    if (t > 0.01 * peak) {
      sum += t;
      ++r.caustic_pixels;
    }
  }
  r.caustic_mean = r.caustic_pixels ? sum / double(r.caustic_pixels) : 0.0;
  r.image = std::move(reference);
  return r;
}

bool measured_at(uint32_t k) { return (k & (k - 1)) == 0; }  // 1, 2, 4, 8, ...

void print_table(const std::string& backend, const std::string& scene, const RenderSettings& s,
                 float alpha, const std::optional<Reference>& reference, double target,
                 const std::vector<ProgressiveRow>& rows) {
  std::printf(
      "caustics bench --passes: backend %s, scene %s, %ux%u, first eps %g, alpha %g, depth %u, "
      "voxel grid %s; error %s\n",
      backend.c_str(), scene.c_str(), s.image_width, s.image_height, double(s.eps),
      double(alpha), s.max_depth, names::grid_modes.name(s.grid),
      reference ? "against the reference, of its mean caustic radiance"
                : "the passes' own estimate, of the image's mean");
  for (const ProgressiveRow& r : rows) {
    if (!r.note.empty() && r.samples.empty()) {
      std::printf("%u photons: %s\n", r.photons, r.note.c_str());
      continue;
    }
    std::printf("%u photons (%u stored): %u passes in %.3f s, %.3f ms a pass, %.1f passes/s", r.photons,
                r.stored, r.passes, r.seconds, r.ms_per_pass, 1000.0 / r.ms_per_pass);
    if (r.reached) {
      std::printf("; %.2g%% after %u passes, %.3f s\n", target * 100, r.reached->passes,
                  r.reached->seconds);
    } else {
      std::printf("; %.2g%% not reached\n", target * 100);
    }
    std::printf("  %8s %10s %10s %10s\n", "passes", "seconds", "error %", "estimate %");
    for (const Sample& m : r.samples) {
      std::printf("  %8u %10.3f %10s %10s\n", m.passes, m.seconds,
                  m.error >= 0 ? std::to_string(m.error * 100).substr(0, 6).c_str() : "-",
                  m.estimate >= 0 ? std::to_string(m.estimate * 100).substr(0, 6).c_str() : "-");
    }
  }
  std::fflush(stdout);
}

}  // namespace

int bench_progressive(const BenchOptions& o, Device& device) {
  if (!o.methods.empty())
    throw InputError("--methods: the progressive bench (--passes, --seconds) runs the voxel "
                     "gather only");
  Scene scene = load_scene(o.common.scene);
  RenderSettings s = o.settings;
  s.gather = GATHER_VOXEL;
  check_progressive(s, o.progressive.alpha);
  std::vector<unsigned> grids(o.photon_grids.begin(), o.photon_grids.end());
  if (grids.empty()) grids = {device.backend() == Backend::cpu ? 256u : 1024u};
  std::optional<Reference> reference;
  if (!o.reference.empty()) {
    Image image = read_hdr_image(o.reference);
    if (image.width != s.image_width || image.height != s.image_height)
      throw InputError("--reference '" + o.reference + "' is " + std::to_string(image.width) +
                       " x " + std::to_string(image.height) + ", the bench renders " +
                       std::to_string(s.image_width) + " x " + std::to_string(s.image_height) +
                       " (give --size)");
    reference = Reference{std::move(image), 0, 0};
  }
  for (unsigned grid : grids) {
    set_photon_grid(scene, grid, grid);
    device.check_memory(scene, s);
  }
  if (device.is_software())
    std::fprintf(stderr, "warning: %s is a software rasteriser; its timings say little\n",
                 device.device_name().c_str());
  const ProgressiveLimits limits = o.progressive.limits();

  if (reference) {
    // The direct light from passes without a gather (64 at most: its anti-aliasing converges
    // fast), what the reference's caustic term is measured above.
    RenderSettings direct = s;
    direct.gather = GATHER_NONE;
    set_photon_grid(scene, grids.front(), grids.front());
    std::unique_ptr<Renderer> r = device.make_renderer(scene, direct, {});
    ProgressiveRender passes(*r, scene, direct, {}, o.progressive.alpha);
    passes.run({std::min<uint32_t>(limits.passes, 64u), 0.0});
    reference = caustic_of(std::move(reference->image), passes.image());
    std::fprintf(stderr, "  reference: mean caustic radiance %.4g over %zu pixels\n",
                 reference->caustic_mean, reference->caustic_pixels);
    if (reference->caustic_pixels == 0)
      throw InputError("--reference '" + o.reference + "' holds no caustic above this scene's "
                       "direct light: is it this scene at these settings?");
  }

  std::vector<ProgressiveRow> rows;
  for (unsigned grid : grids) {
    set_photon_grid(scene, grid, grid);
    ProgressiveRow row;
    row.grid = grid;
    row.photons = grid * grid;
    std::unique_ptr<Renderer> renderer;
    try {
      renderer = device.make_renderer(scene, s, {});
    } catch (const InputError& e) {
      row.note = std::string("refused: ") + e.what();
      rows.push_back(row);
      continue;
    }
    // One pass first, not timed: shaders compile, buffers settle.
    {
      ProgressiveRender warm(*renderer, scene, s, {}, o.progressive.alpha);
      warm.next_pass();
    }
    ProgressiveRender passes(*renderer, scene, s, {}, o.progressive.alpha);
    double measuring = 0;  // seconds spent on the error measurements, not counted
    do {
      passes.next_pass();
      const uint32_t k = passes.passes();
      const bool last = k >= limits.passes ||
                        (limits.seconds > 0 && passes.seconds() - measuring >= limits.seconds);
      if (measured_at(k) || last) {
        const auto t0 = std::chrono::steady_clock::now();
        Sample m;
        m.passes = k;
        m.seconds = passes.seconds() - measuring;
        m.estimate = passes.accumulator().relative_error();
        if (reference)
          m.error = rms_difference(passes.image(), reference->image) / reference->caustic_mean;
        row.samples.push_back(m);
        const double target_error = reference ? m.error : m.estimate;
        if (!row.reached && target_error >= 0 && target_error <= o.target_error) row.reached = m;
        measuring += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      if (last) break;
    } while (true);
    row.passes = passes.passes();
    row.seconds = passes.seconds() - measuring;
    row.ms_per_pass = row.seconds * 1e3 / row.passes;
    row.stored = passes.last().stored;
    std::fprintf(stderr, "  %u photons: %u passes, %.3f ms a pass\n", row.photons, row.passes,
                 row.ms_per_pass);
    rows.push_back(row);
  }
  print_table(device.description(), scene.name, s, o.progressive.alpha, reference, o.target_error, rows);

  if (!o.json_path.empty()) {
    nlohmann::json j = {{"progressive", true},
                        {"backend", device.description()},
                        {"scene", scene.name},
                        {"image", {s.image_width, s.image_height}},
                        {"eps", s.eps},
                        {"alpha", o.progressive.alpha},
                        {"depth", s.max_depth},
                        {"voxel_grid", names::grid_modes.name(s.grid)},
                        {"reference", o.reference},
                        {"target_error", o.target_error}};
    if (reference) j["reference_caustic_mean"] = reference->caustic_mean;
    for (const ProgressiveRow& r : rows) {
      nlohmann::json row = {{"grid", r.grid},         {"photons", r.photons},
                            {"stored", r.stored},     {"passes", r.passes},
                            {"seconds", r.seconds},   {"ms_per_pass", r.ms_per_pass},
                            {"note", r.note}};
      for (const Sample& m : r.samples) {
        row["samples"].push_back({{"passes", m.passes},
                                  {"seconds", m.seconds},
                                  {"estimate", m.estimate >= 0 ? nlohmann::json(m.estimate) : nullptr},
                                  {"error", m.error >= 0 ? nlohmann::json(m.error) : nullptr}});
      }
      if (r.reached) row["reached"] = {{"passes", r.reached->passes}, {"seconds", r.reached->seconds}};
      j["rows"].push_back(row);
    }
    write_file(o.json_path, j.dump(2) + "\n");
  }
  if (!o.chart_path.empty()) {
    // The error against passes, one line per photon count, with the theory's k^(-1/3) from each
    // line's first point; and the same against seconds beside it (<chart>-seconds.svg).
    for (const bool by_time : {false, true}) {
      LogLogChart chart;
      chart.title = std::string("caustics bench --passes: ") +
                    (reference ? "RMSE / mean caustic radiance" : "estimated error") +
                    " against " + (by_time ? "seconds" : "passes") + " (" + scene.name + ", " +
                    std::to_string(s.image_width) + "x" + std::to_string(s.image_height) + ")";
      chart.subtitle = device.description();
      chart.x_label = by_time ? "seconds" : "passes";
      chart.y_label = reference ? "RMSE / mean caustic radiance" : "estimated relative error";
      chart.xmin = by_time ? 0.01 : 1, chart.xmax = by_time ? 1 : 16;
      chart.ymin = 0.01, chart.ymax = 0.1;
      chart.x_first_tick = by_time ? 0.001 : 1;
      chart.x_tick_factor = by_time ? 10 : 4;
      chart.x_tick_label = [](double x) {
        char t[32];
        std::snprintf(t, sizeof t, "%g", x);
        return std::string(t);
      };
      for (const ProgressiveRow& r : rows) {
        ChartSeries series{std::to_string(r.photons) + " photons", {}, false, true};
        for (const Sample& m : r.samples) {
          const double e = reference ? m.error : m.estimate;
          if (e > 0 && m.seconds > 0) series.points.push_back({by_time ? m.seconds : m.passes, e});
        }
        if (series.points.empty()) continue;
        chart.series.push_back(series);
        if (!by_time) {
          const auto [k0, e0] = series.points.front();
          const double k1 = series.points.back().first;
          chart.series.push_back({"k^(-1/3) from " + series.name,
                                  {{k0, e0}, {k1, e0 * std::pow(k1 / k0, -1.0 / 3.0)}},
                                  true,
                                  false});
        }
      }
      std::string path = o.chart_path;
      if (by_time) {
        const std::filesystem::path p(o.chart_path);
        path = (p.parent_path() / (p.stem().string() + "-seconds" + p.extension().string())).string();
      }
      write_file(path, loglog_chart_svg(chart));
    }
  }
  return 0;
}

}  // namespace caustics::app
