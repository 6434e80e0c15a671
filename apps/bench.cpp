// `caustics bench`: the paper's Tables 1 and 2 and beyond, on any backend, through the Renderer
// interface. Per photon grid and method, the median over the timed frames of each pass's time
// (wall clock on the CPU, GPU timer queries on GL) and of the whole frame; the photon map is
// rebuilt every frame, as in the paper.
//
// The opencl methods run passes 2-3 in the OpenCL engine: on the CPU reference's map through
// the host, or between the GL passes through a handover (src/interop), one row per handover path
// that runs here (and, for external memory, per way of waiting). With GL their sort time is
// GL's time from the end of pass 1 to the start of pass 4: the handover included.
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/error.h"
#include "render/renderer.h"

namespace caustics::app {
namespace {

// A bench method: a gather and the pipeline that builds its map. The names are what --methods
// takes; `reference` marks the CPU reference's default set (its own sorts: the others need the
// GL backend or name the OpenCL engine); `named_only` keeps a method out of every default set;
// `voxel_side`, where not 0, replaces the bench's --voxel-side.
struct Method {
  const char* name;
  uint gather;
  PipelineOptions pipeline;
  bool reference = false;
  bool named_only = false;
  float voxel_side = 0.0f;
};

RenderSettings method_settings(const RenderSettings& settings, const Method& method) {
  RenderSettings s = settings;
  s.gather = method.gather;
  if (method.voxel_side > 0.0f) s.voxel_side = method.voxel_side;
  return s;
}

PipelineOptions sorted_by(SortMethod sort, bool fused = true) {
  PipelineOptions p;
  p.sort = sort;
  p.fuse_histogram = fused;
  return p;
}
PipelineOptions gathered_inline() {
  PipelineOptions p;
  p.deferred_gather = false;
  return p;
}
PipelineOptions rasterised() {
  PipelineOptions p = sorted_by(SortMethod::bitonic);
  p.raster = true;
  return p;
}
PipelineOptions by_opencl(SortMethod sort) {
  PipelineOptions p = sorted_by(sort);
  p.sort_engine = SortEngine::opencl;
  return p;
}

const std::vector<Method>& all_methods() {
  static const std::vector<Method> methods = {
      {"brute", GATHER_BRUTE, {}, true},
      // Pass 4 without its gather: what the ray tracing alone costs (no map is built).
      {"none", GATHER_NONE, {}, true, true},
      {"lexicographic", GATHER_LEXICOGRAPHIC, {}, true},
      {"lexicographic/bitonic", GATHER_LEXICOGRAPHIC, sorted_by(SortMethod::bitonic)},
      {"voxel", GATHER_VOXEL, {}, true},
      {"voxel/radix", GATHER_VOXEL, sorted_by(SortMethod::radix)},
      {"voxel/bitonic", GATHER_VOXEL, sorted_by(SortMethod::bitonic)},
      // The counting sort with pass 1 left alone: passes 2-3 as the OpenCL rows divide the frame.
      {"voxel/unfused", GATHER_VOXEL, sorted_by(SortMethod::counting, false)},
      // Pass 4's gathers made inside its ray trees, as before the deferred gather (GL).
      {"voxel/inline", GATHER_VOXEL, gathered_inline(), false, true},
      // Voxels of side 2 eps, each gather walking 2 x 2 x 2 of them (--voxel-side 2).
      {"voxel/2eps", GATHER_VOXEL, {}, true, true, 2.0f},
      // The paper's structure: passes 1 and 4 as fragment shaders, its bitonic sort.
      {"raster", GATHER_VOXEL, rasterised()},
      // The paper's division: passes 2-3 in OpenCL.
      {"opencl", GATHER_VOXEL, by_opencl(SortMethod::counting)},
      {"opencl/radix", GATHER_VOXEL, by_opencl(SortMethod::radix)},
      {"opencl/bitonic", GATHER_VOXEL, by_opencl(SortMethod::bitonic)},
  };
  return methods;
}

// The methods --methods names, or the backend's default set: the CPU reference's own three, or
// every method on GL.
std::vector<Method> selected_methods(const std::vector<std::string>& names, Backend backend) {
  std::vector<Method> out;
  if (names.empty()) {
    for (const Method& m : all_methods())
      if (!m.named_only && (backend != Backend::cpu || m.reference)) out.push_back(m);
    return out;
  }
  for (const std::string& name : names) {
    auto m = std::find_if(all_methods().begin(), all_methods().end(),
                          [&](const Method& known) { return name == known.name; });
    if (m == all_methods().end()) {
      std::string known;
      for (const Method& k : all_methods())
        known += std::string(known.empty() ? "" : ", ") + k.name;
      throw InputError("--methods: unknown method '" + name + "' (" + known + ")");
    }
    out.push_back(*m);
  }
  return out;
}

// The method name's suffix for an OpenCL variant: "staged", "gl_sharing",
// "external/semaphores", "external/finish"; "" on the CPU reference (one way: the host).
std::string variant_label(const PipelineOptions& p, Backend backend) {
  if (backend == Backend::cpu) return "";
  if (p.handover != HandoverPath::external_memory) return std::string("@") + name_of(p.handover);
  return std::string("@external/") + name_of(p.handover_sync);
}

// The opencl rows of one grid, compared with the native engine's passes 2-3 in the same run: the
// unfused counting sort's (the same pass 1), else the fused one's (the CPU: its voxel row).
void compare_with_native(std::vector<BenchRow>& rows, size_t first_of_grid) {
  const BenchRow* native = nullptr;
  for (const char* name : {"voxel/unfused", "voxel"}) {
    for (size_t i = first_of_grid; i < rows.size() && !native; ++i)
      if (rows[i].method == name && !rows[i].skipped) native = &rows[i];
    if (native) break;
  }
  if (!native) return;
  const double native_ms = native->sort_ms + native->build_ms;
  for (size_t i = first_of_grid; i < rows.size(); ++i) {
    BenchRow& r = rows[i];
    if (r.skipped || r.method.rfind("opencl", 0) != 0 || native_ms <= 0) continue;
    char text[160];
    std::snprintf(text, sizeof text, "; passes 2-3 %.3f ms = %.2fx %s's %.3f ms",
                  r.sort_ms + r.build_ms, (r.sort_ms + r.build_ms) / native_ms,
                  native->method.c_str(), native_ms);
    r.note += text;
  }
}

struct Bench {
  const BenchOptions& o;
  Device& device;
  Scene scene;
  unsigned warmup = 0, frames = 0;
  std::vector<BenchRow> rows;
  // Brute force: the last measured pass-4 time per photon visit (photons x pixels).
  double brute_ms_per_visit = 0.0;

  BenchRow row_of(unsigned grid, const std::string& method) const {
    BenchRow row;
    row.grid = grid;
    row.photons = grid * grid;
    row.method = method;
    return row;
  }

  // Times `frames` frames after `warmup` of the renderer as it stands (with `s`); the row's
  // medians, and with --work pass 4's work beside them.
  // A scene with water moves it 1/60 s a frame, so that the frames include its animation.
  void time_frames(Renderer& renderer, const RenderSettings& s, const PipelineOptions& pipeline,
                   BenchRow& row, const std::string& note = "") {
    FrameSamples samples;
    std::vector<double> engine_ms;
    std::vector<double> animate_ms;
    const std::optional<std::vector<ProgramBuild>> built_before = renderer.program_builds();
    for (unsigned f = 0; f < warmup + frames; ++f) {
      if (!scene.waters.empty()) {
        RenderSettings moved = s;
        moved.time = float(f + 1) / 60.0f;
        renderer.update(scene, moved, pipeline);
      }
      FrameResult r = renderer.render_frame(false);
      if (f < warmup) continue;
      samples.add(r);
      animate_ms.push_back(r.animate_ms);
      row.stored = r.stored;
      if (std::optional<EngineReport> e = note.empty() ? std::nullopt : renderer.engine_report())
        engine_ms.push_back(e->passes_ms);
    }
    samples.fill(row);
    if (std::optional<std::vector<ProgramBuild>> built = renderer.program_builds())
      row.programs.assign(built->begin() + std::ptrdiff_t(built_before ? built_before->size() : 0),
                          built->end());
    if (!scene.waters.empty()) {
      char text[96];
      std::snprintf(text, sizeof text, "water moved and BVH refitted: %.3f ms", median(animate_ms));
      row.note += text;
    }
    if (std::optional<SharedGatherCounts> g = renderer.shared_gathers()) {  // one readback
      char text[128];
      if (g->narrow + g->wide > 0) {
        std::snprintf(text, sizeof text, "%spixels shared: %u narrow, %u wide",
                      row.note.empty() ? "" : "; ", g->narrow, g->wide);
        row.note += text;
      }
      if (g->chained)
        std::snprintf(text, sizeof text, "%spoints: %u planes, the rest chained",
                      row.note.empty() ? "" : "; ", g->planes);
      else
        std::snprintf(text, sizeof text, "%spoints: %u planes (%u pixels past them)",
                      row.note.empty() ? "" : "; ", g->planes, g->past_planes);
      row.note += text;
      if (g->retraced > 0) {
        std::snprintf(text, sizeof text, "; %u pixels traced again inline", g->retraced);
        row.note += text;
      }
    }
    if (!note.empty()) {
      char text[96];
      std::snprintf(text, sizeof text, "; OpenCL device %.3f ms", median(engine_ms));
      row.note = note + text + (row.note.empty() ? "" : "; " + row.note);
    }
    if (o.work) {
      row.work = work_of(s);
      row.note += std::string(row.note.empty() ? "" : "; ") + "pass 4: " +
                  work_summary(*row.work, row.render_ms);
    }
    rows.push_back(row);
    char built[80] = "";
    if (!row.programs.empty())
      std::snprintf(built, sizeof built, " (its warm-up compiled %zu GL programs in %.1f s)",
                    row.programs.size(), program_build_ms(row.programs) / 1000.0);
    std::fprintf(stderr, "  %u photons, %s: %.3f ms%s\n", row.photons, row.method.c_str(),
                 row.frame_ms, built);
  }

  // Brute force only where it finishes: every pixel visits every photon, so the time grows with
  // the photon count. Estimated from the last grid measured, or else from a probe frame at 1/8
  // of the image size on each axis. A probe is one dispatch in which every pixel visits every
  // photon: beyond about 4e10 visits it runs for seconds (on the H100 a probe of 1M photons at
  // 1920x1080 lost the context), and such maps are skipped unprobed. Returns whether to time it.
  bool brute_fits(Renderer& renderer, const RenderSettings& s, const PipelineOptions& p,
                  BenchRow& row) {
    const double visits = double(row.photons) * s.image_width * s.image_height;
    double estimate_ms = brute_ms_per_visit * visits;
    if (brute_ms_per_visit == 0.0) {
      RenderSettings small = s;
      small.image_width = std::max(1u, s.image_width / 8);
      small.image_height = std::max(1u, s.image_height / 8);
      const double probe_visits = double(row.photons) * small.image_width * small.image_height;
      if (probe_visits > 4e10) {
        row.skipped = true;
        char note[160];
        std::snprintf(note, sizeof note, "skipped: not probed (%.1e photon visits in one dispatch)",
                      probe_visits);
        row.note = note;
        return false;
      }
      renderer.update(scene, small, p);
      FrameResult probe = renderer.render_frame(false);
      renderer.update(scene, s, p);
      // Later grids extrapolate from this probe even when this row is skipped: a probe of a
      // larger map could run for many seconds in one dispatch.
      brute_ms_per_visit = probe.render_ms / probe_visits;
      estimate_ms = probe.total_ms - probe.render_ms + brute_ms_per_visit * visits;
    }
    return !skip_over_budget(row, estimate_ms, o.brute_budget_s, warmup + frames);
  }

  void run_grid(unsigned grid, const std::vector<Method>& methods,
                const std::vector<PipelineOptions>& variants, const std::string& no_cl_why) {
    const size_t first_of_grid = rows.size();
    set_photon_grid(scene, grid, grid);
    work_by_gather.clear();
    // One renderer per grid serves every method (update() changes the gather and pipeline), so
    // that the GL shaders compile once per grid. A grid the backend cannot hold is a row saying
    // why.
    std::unique_ptr<Renderer> renderer;
    try {
      renderer = device.make_renderer(scene, o.settings, {});
    } catch (const InputError& e) {
      BenchRow row = row_of(grid, "all");
      row.skipped = true;
      row.note = std::string("refused: ") + e.what();
      rows.push_back(row);
      std::fprintf(stderr, "  %u photons: %s\n", row.photons, row.note.c_str());
      return;
    }
    for (const Method& method : methods) {
      const RenderSettings s = method_settings(o.settings, method);
      if (method.pipeline.sort_engine == SortEngine::opencl) {
        if (variants.empty()) {
          BenchRow row = row_of(grid, method.name);
          row.skipped = true;
          row.note = "skipped: " + no_cl_why;
          rows.push_back(row);
          continue;
        }
        for (PipelineOptions v : variants) {
          v.sort = method.pipeline.sort;
          BenchRow row = row_of(
              grid, std::string("opencl/") + name_of(*v.sort) + variant_label(v, device.backend()));
          try {
            renderer->update(scene, s, v);
          } catch (const InputError& e) {
            row.skipped = true;
            row.note = std::string("refused: ") + e.what();
            rows.push_back(row);
            continue;
          }
          time_frames(*renderer, s, v, row, renderer->sort_description());
        }
        continue;
      }
      BenchRow row = row_of(grid, method.name);
      PipelineOptions pipeline = method.pipeline;
      pipeline.shared_gather_visits = o.shared_gather_visits;
      pipeline.wide_gather_visits = o.wide_gather_visits;
      pipeline.gather_planes = o.gather_planes;
      renderer->update(scene, s, pipeline);
      if (method.gather == GATHER_BRUTE && !brute_fits(*renderer, s, pipeline, row)) {
        rows.push_back(row);
        continue;
      }
      time_frames(*renderer, s, pipeline, row);
      if (method.gather == GATHER_BRUTE)
        brute_ms_per_visit =
            rows.back().render_ms / (double(row.photons) * s.image_width * s.image_height);
    }
    compare_with_native(rows, first_of_grid);
  }

  // Pass 4's work for `s` on this grid, counted once per gather: the sorts and engines give the
  // same map, so the same work.
  std::map<std::pair<uint, float>, Pass4Work> work_by_gather;  // this grid's
  const Pass4Work& work_of(const RenderSettings& s) {
    const std::pair<uint, float> key(s.gather, s.voxel_side);
    auto it = work_by_gather.find(key);
    if (it == work_by_gather.end())
      it = work_by_gather.emplace(key, count_pass4_work(scene, s, o.common.threads)).first;
    return it->second;
  }
};

}  // namespace

int bench(const BenchOptions& o, Device& device) {
  const bool cpu = device.backend() == Backend::cpu;
  Bench b{o, device, load_scene(o.common.scene), 0, 0, {}, 0.0, {}};
  std::vector<unsigned> grids(o.photon_grids.begin(), o.photon_grids.end());
  if (grids.empty())
    grids = cpu ? std::vector<unsigned>{128, 256, 512, 1024}
                : std::vector<unsigned>{128, 256, 512, 1024, 2048, 4096};
  const std::vector<Method> methods = selected_methods(o.methods, device.backend());
  b.warmup = o.warmup.value_or(cpu ? 1 : 5);
  b.frames = o.frames ? o.frames : (cpu ? 3 : 50);
  // Every row's checks before the first is timed: a refused bench prints only its error.
  for (unsigned grid : grids) {
    set_photon_grid(b.scene, grid, grid);
    for (const Method& method : methods) {
      const RenderSettings s = method_settings(o.settings, method);
      device.check_memory(b.scene, s);
      if (method.pipeline.sort_engine == SortEngine::opencl) continue;  // rows say why not
      try {
        device.check(s, method.pipeline);
      } catch (const SettingError& e) {
        throw InputError("--methods: " + std::string(method.name) + " does not run on the " +
                         name_of(device.backend()) + " backend: " + e.message());
      }
    }
  }
  if (device.is_software())
    std::fprintf(stderr, "warning: %s is a software rasteriser; its timings say little\n",
                 device.device_name().c_str());
  BenchHeader header =
      make_bench_header(device.description(), b.scene.name, o.settings, b.warmup, b.frames);

  std::string no_cl_why;
  std::vector<PipelineOptions> variants;
  if (std::any_of(methods.begin(), methods.end(),
                  [](const Method& m) { return m.pipeline.sort_engine == SortEngine::opencl; })) {
    PipelineOptions base;
    base.opencl_platform = o.engine.cl_platform;
    base.opencl_device = o.engine.cl_device;
    base.handover = names::handovers.parse(o.engine.handover);
    std::vector<std::string> notes;
    variants = device.engine_variants(base, notes, no_cl_why);
    for (const std::string& line : notes) std::fprintf(stderr, "  %s\n", line.c_str());
  }
  for (unsigned grid : grids) b.run_grid(grid, methods, variants, no_cl_why);
  report_bench(header, b.rows, o.json_path, o.chart_path);
  return 0;
}

}  // namespace caustics::app
