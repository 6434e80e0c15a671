// `caustics bench --backend gl`: the paper's Tables 1 and 2 and beyond, on the GL compute
// pipeline. Per photon grid and method, the median over the timed frames of each pass's GPU time
// (timer queries) and of the whole frame; the photon map is rebuilt every frame, as in the paper.
//
// The opencl methods run passes 2-3 in the OpenCL engine between the GL passes (src/interop),
// one row per handover path that runs here (and, for external memory, per way of waiting). Their
// sort time is GL's time from the end of pass 1 to the start of pass 4: the handover included.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/bench_report.h"
#include "apps/commands.h"
#include "core/error.h"
#include "gl/backend.h"
#ifdef CAUSTICS_HAVE_INTEROP
#include "interop/handover.h"
#endif

namespace caustics::app {
namespace {

// A bench method: a gather and the sort that builds its map. The names are what --methods takes.
struct GlMethod {
  const char* name;
  uint gather;
  gl::SortMethod sort;
  bool raster = false;
  bool fused = true;  // counting sort: the histogram built in pass 1
  int opencl = -1;    // a cl::SortKind: passes 2-3 by the OpenCL engine
};
const GlMethod kMethods[] = {
    {"brute", GATHER_BRUTE, gl::SortMethod::counting},
    {"lexicographic", GATHER_LEXICOGRAPHIC, gl::SortMethod::radix},
    {"lexicographic/bitonic", GATHER_LEXICOGRAPHIC, gl::SortMethod::bitonic},
    {"voxel", GATHER_VOXEL, gl::SortMethod::counting},
    {"voxel/radix", GATHER_VOXEL, gl::SortMethod::radix},
    {"voxel/bitonic", GATHER_VOXEL, gl::SortMethod::bitonic},
    // The counting sort with pass 1 left alone: passes 2-3 as the OpenCL rows divide the frame.
    {"voxel/unfused", GATHER_VOXEL, gl::SortMethod::counting, false, false},
    // The paper's structure: passes 1 and 4 as fragment shaders, its bitonic sort.
    {"raster", GATHER_VOXEL, gl::SortMethod::bitonic, true},
    // The paper's division: passes 2-3 in OpenCL (counting = 2, radix = 1, bitonic = 0).
    {"opencl", GATHER_VOXEL, gl::SortMethod::counting, false, true, 2},
    {"opencl/radix", GATHER_VOXEL, gl::SortMethod::counting, false, true, 1},
    {"opencl/bitonic", GATHER_VOXEL, gl::SortMethod::counting, false, true, 0},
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

#ifdef CAUSTICS_HAVE_INTEROP
using ClVariant = interop::BuilderOptions;  // a handover path and, for external memory, its sync

// The method name's suffix: "staged", "gl_sharing", "external/semaphores", "external/finish".
std::string variant_label(const ClVariant& v) {
  if (v.path != interop::Path::external_memory) return interop::path_name(v.path);
  return std::string("external/") + interop::sync_name(v.sync);
}
#else
struct ClVariant {};
#endif

// The variants the opencl rows take here, or why there are none (`why`). Needs the GL context.
std::vector<ClVariant> cl_variants(const BenchOptions& o, std::string& why) {
#ifdef CAUSTICS_HAVE_INTEROP
  if (cl::list_devices().empty()) {
    why = "no OpenCL platform installed";
    return {};
  }
  interop::BuilderOptions base;
  base.device = {o.engine.cl_platform, o.engine.cl_device};
  base.path = interop::parse_path(o.engine.handover);
  const std::vector<interop::PathSupport> paths =
      interop::probe_paths(cl::select_device(cl::list_devices(), base.device));
  for (const interop::PathSupport& p : paths)
    std::fprintf(stderr, "  handover %s: %s%s\n", interop::path_name(p.path),
                 p.available ? "" : "not here: ", p.reason.c_str());
  return interop::runnable_options(base, paths);
#else
  (void)o;
  why = "this build has no GL-OpenCL handover";
  return {};
#endif
}

// The opencl rows of one grid, compared with the GL engine's passes 2-3 in the same run: the
// unfused counting sort's (the same pass 1), else the fused one's.
void compare_with_gl(std::vector<BenchRow>& rows, size_t first_of_grid) {
  const BenchRow* gl_row = nullptr;
  for (const char* name : {"voxel/unfused", "voxel"}) {
    for (size_t i = first_of_grid; i < rows.size() && !gl_row; ++i)
      if (rows[i].method == name && !rows[i].skipped) gl_row = &rows[i];
    if (gl_row) break;
  }
  if (!gl_row) return;
  const double gl_ms = gl_row->sort_ms + gl_row->build_ms;
  for (size_t i = first_of_grid; i < rows.size(); ++i) {
    BenchRow& r = rows[i];
    if (r.skipped || r.method.rfind("opencl", 0) != 0 || gl_ms <= 0) continue;
    char text[160];
    std::snprintf(text, sizeof text, "; passes 2-3 %.3f ms = %.2fx %s's %.3f ms",
                  r.sort_ms + r.build_ms, (r.sort_ms + r.build_ms) / gl_ms, gl_row->method.c_str(),
                  gl_ms);
    r.note += text;
  }
}

// The rows of an opencl method on one grid: one per variant, or one saying why there are none.
void bench_opencl(gl::Renderer& renderer, const GlMethod& method,
                  const std::vector<ClVariant>& variants, const std::string& no_cl_why,
                  unsigned grid, unsigned warmup, unsigned frames, std::vector<BenchRow>& rows) {
  if (variants.empty()) {
    BenchRow row;
    row.grid = grid;
    row.photons = grid * grid;
    row.method = method.name;
    row.skipped = true;
    row.note = "skipped: " + no_cl_why;
    rows.push_back(row);
    return;
  }
#ifdef CAUSTICS_HAVE_INTEROP
  const cl::SortKind kind = cl::SortKind(method.opencl);
  for (const ClVariant& v : variants) {
    BenchRow row;
    row.grid = grid;
    row.photons = grid * grid;
    row.method = std::string("opencl/") + cl::sort_kind_name(kind) + "@" + variant_label(v);
    interop::BuilderOptions bo = v;
    bo.sort = kind;
    std::unique_ptr<interop::OpenClBuilder> builder;
    try {
      builder = interop::make_opencl_builder(renderer, bo);
    } catch (const InputError& e) {
      row.skipped = true;
      row.note = std::string("refused: ") + e.what();
      rows.push_back(row);
      continue;
    }
    FrameSamples samples;
    std::vector<double> device_ms;
    for (unsigned f = 0; f < warmup + frames; ++f) {
      gl::FrameResult r = renderer.render_frame({.read_image = false, .external = builder.get()});
      if (f < warmup) continue;
      samples.add(r);
      device_ms.push_back(builder->last_times().build_ms());
      row.stored = r.stored;
    }
    samples.fill(row);
    char text[96];
    std::snprintf(text, sizeof text, "; OpenCL device %.3f ms", median(device_ms));
    row.note = builder->describe() + text;
    rows.push_back(row);
    std::fprintf(stderr, "  %u photons, %s: %.3f ms\n", row.photons, row.method.c_str(),
                 row.frame_ms);
  }
#else
  (void)renderer;
  (void)method;
  (void)warmup;
  (void)frames;
#endif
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
      make_bench_header("gl (" + device.summary() + ")", scene.name, o.settings, warmup, frames);

  std::string no_cl_why;
  const bool any_opencl =
      std::any_of(methods.begin(), methods.end(), [](const GlMethod& m) { return m.opencl >= 0; });
  const std::vector<ClVariant> variants =
      any_opencl ? cl_variants(o, no_cl_why) : std::vector<ClVariant>{};

  std::vector<BenchRow> rows;
  double brute_ms_per_photon = 0.0;  // last measured brute-force render time per photon
  for (unsigned grid : grids) {
    const size_t first_of_grid = rows.size();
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
      if (method.opencl >= 0) {
        bench_opencl(renderer, method, variants, no_cl_why, grid, warmup, frames, rows);
        continue;
      }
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
        const double visits =
            double(row.photons) * o.settings.image_width * o.settings.image_height;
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
          gl::FrameResult probe = renderer.render_frame(
              {method.sort, method.gather, method.fused, false, method.raster});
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
            renderer.render_frame({method.sort, method.gather, method.fused, false, method.raster});
        if (f < warmup) continue;
        samples.add(r);
        row.stored = r.stored;
      }
      samples.fill(row);
      if (method.gather == GATHER_BRUTE) brute_ms_per_photon = row.frame_ms / row.photons;
      rows.push_back(row);
      std::fprintf(stderr, "  %u photons, %s: %.3f ms\n", row.photons, method.name, row.frame_ms);
    }
    compare_with_gl(rows, first_of_grid);
  }
  report_bench(header, rows, o.json_path, o.chart_path);
  return 0;
}

}  // namespace caustics::app
