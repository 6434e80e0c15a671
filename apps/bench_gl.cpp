// `caustics bench --backend gl`: the paper's Tables 1 and 2 and beyond, on the GL compute
// pipeline. Per photon grid and method, the median over the timed frames of each pass's GPU time
// (timer queries) and of the whole frame; the photon map is rebuilt every frame, as in the paper.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/error.h"
#include "gl/backend.h"

namespace caustics::app {
namespace {

// A bench method: a gather and the sort that builds its map. The names are what --methods takes.
struct GlMethod {
  const char* name;
  uint gather;
  gl::SortMethod sort;
  bool raster = false;
};
const GlMethod kMethods[] = {
    {"brute", GATHER_BRUTE, gl::SortMethod::counting},
    {"lexicographic", GATHER_LEXICOGRAPHIC, gl::SortMethod::radix},
    {"lexicographic/bitonic", GATHER_LEXICOGRAPHIC, gl::SortMethod::bitonic},
    {"voxel", GATHER_VOXEL, gl::SortMethod::counting},
    {"voxel/radix", GATHER_VOXEL, gl::SortMethod::radix},
    {"voxel/bitonic", GATHER_VOXEL, gl::SortMethod::bitonic},
    // The paper's structure: passes 1 and 4 as fragment shaders, its bitonic sort.
    {"raster", GATHER_VOXEL, gl::SortMethod::bitonic, true},
};

std::vector<GlMethod> selected_methods(const std::vector<std::string>& names) {
  if (names.empty()) return std::vector<GlMethod>(std::begin(kMethods), std::end(kMethods));
  std::vector<GlMethod> out;
  for (const std::string& name : names) {
    bool found = false;
    for (const GlMethod& m : kMethods) {
      if (name == m.name) {
        out.push_back(m);
        found = true;
      }
    }
    if (!found) {
      std::string known;
      for (const GlMethod& m : kMethods) known += std::string(known.empty() ? "" : ", ") + m.name;
      throw InputError("--methods: unknown GL method '" + name + "' (" + known + ")");
    }
  }
  return out;
}

}  // namespace

int bench_gl(const BenchOptions& o) {
  Scene scene = load_scene(o.common.scene);
  std::vector<unsigned> grids(o.photon_grids.begin(), o.photon_grids.end());
  if (grids.empty()) grids = std::vector<unsigned>{128, 256, 512, 1024, 2048, 4096};
  const std::vector<GlMethod> methods = selected_methods(o.methods);
  const unsigned warmup = o.warmup ? o.warmup : 5;
  const unsigned frames = o.frames ? o.frames : 50;

  std::unique_ptr<gl::HeadlessContext> context = gl::HeadlessContext::create({});
  const gl::DeviceInfo& device = context->info();
  if (device.is_software()) {
    std::fprintf(stderr, "warning: %s is a software rasteriser; its timings say little\n",
                 device.renderer.c_str());
  }
  BenchHeader header =
      make_bench_header("gl (" + device.summary() + ")", scene.name, o.settings,
                        warmup, frames);

  std::vector<BenchRow> rows;
  double brute_ms_per_photon = 0.0;  // last measured brute-force render time per photon
  for (unsigned grid : grids) {
    set_photon_grid(scene, grid, grid);
    // One renderer per grid serves every method (the gather is chosen per frame), so that the
    // shaders compile once per grid. A grid the GPU cannot hold is a row saying why.
    std::unique_ptr<gl::Renderer> renderer_ptr;
    try {
      renderer_ptr = std::make_unique<gl::Renderer>(scene, o.settings);
    } catch (const InputError& e) {
      BenchRow row;
      row.grid = grid;
      row.photons = grid * grid;
      row.method = "all";
      row.skipped = true;
      row.note = std::string("refused: ") + e.what();
      rows.push_back(row);
      std::fprintf(stderr, "  %u photons: %s\n", row.photons, row.note.c_str());
      continue;
    }
    gl::Renderer& renderer = *renderer_ptr;
    for (const GlMethod& method : methods) {
      BenchRow row;
      row.grid = grid;
      row.photons = grid * grid;
      row.method = method.name;
      if (method.gather == GATHER_BRUTE) {
        // Every pixel visits every photon: the time grows with the photon count. Extrapolate
        // from the last grid measured; the first one is probed with a single frame.
        double estimate_ms = brute_ms_per_photon * row.photons;
        // A probe is one dispatch in which every pixel visits every photon: beyond about
        // 4e10 photon visits (16K photons at 1920x1080) it runs for seconds, and on the H100 a
        // probe of 1M photons lost the context. Such maps are skipped unprobed.
        const double visits = double(row.photons) * o.settings.image_width * o.settings.image_height;
        if (brute_ms_per_photon == 0.0 && visits > 4e10) {
          row.skipped = true;
          char note[160];
          std::snprintf(note, sizeof note,
                        "skipped: not probed (%.1e photon visits in one dispatch)", visits);
          row.note = note;
          rows.push_back(row);
          continue;
        }
        if (brute_ms_per_photon == 0.0) {
          gl::FrameResult probe =
              renderer.render_frame({method.sort, method.gather, true, false, method.raster});
          estimate_ms = probe.total_ms;
          // Later grids extrapolate from this probe even when this row is skipped: a probe of
          // a larger map could run for many seconds in one dispatch.
          brute_ms_per_photon = estimate_ms / row.photons;
        }
        if (skip_over_budget(row, estimate_ms, o.brute_budget_s, warmup + frames)) {
          rows.push_back(row);
          continue;
        }
      }
      FrameSamples samples;
      for (unsigned f = 0; f < warmup + frames; ++f) {
        gl::FrameResult r =
            renderer.render_frame({method.sort, method.gather, true, false, method.raster});
        if (f < warmup) continue;
        samples.add(r);
        row.stored = r.stored;
      }
      samples.fill(row);
      if (method.gather == GATHER_BRUTE) brute_ms_per_photon = row.frame_ms / row.photons;
      rows.push_back(row);
      std::fprintf(stderr, "  %u photons, %s: %.3f ms\n", row.photons, method.name, row.frame_ms);
    }
  }
  report_bench(header, rows, o.json_path, o.chart_path);
  return 0;
}

}  // namespace caustics::app
