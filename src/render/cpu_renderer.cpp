// The CPU reference behind the Renderer interface: cpu::render_frame on the scene and settings
// it holds, with passes 2-3 by the OpenCL engine on its map where the pipeline says so.
#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include "core/error.h"
#include "cpu/parallel.h"
#include "cpu/pipeline.h"
#include "render/backends.h"

namespace caustics::detail {

void check_cpu_pipeline(const RenderSettings& settings, const PipelineOptions& pipeline) {
  if (pipeline.raster)
    throw SettingError("raster",
                       "the rasterised passes are GL fragment shaders: use the GL "
                       "backend");
  if (pipeline.sort && pipeline.sort_engine == SortEngine::native)
    throw SettingError("sort",
                       "the CPU reference has its own sorts (radix by voxel, "
                       "comparison by x); the sort methods are the GL and OpenCL "
                       "engines'");
  if (pipeline.sort_engine == SortEngine::opencl &&
      (pipeline.handover != HandoverPath::automatic ||
       pipeline.handover_sync != HandoverSync::automatic))
    throw SettingError(pipeline.handover != HandoverPath::automatic ? "handover" : "handover_sync",
                       "chooses how the GL backend hands its map to OpenCL; the CPU "
                       "reference's map goes through the host");
  check_sort_engine(settings, pipeline);
}

namespace {

// Passes 2-3 of the CPU pipeline by the OpenCL engine: the map goes up, the sorted map and the
// voxel array come back. `last` is what the last build reports.
struct CpuEngine {
  cpu::VoxelBuilder build;
  SortMethod sort = SortMethod::counting;
  std::shared_ptr<EngineReport> last = std::make_shared<EngineReport>();
};

std::unique_ptr<CpuEngine> make_cpu_engine(const PipelineOptions& pipeline) {
#ifdef CAUSTICS_HAVE_OPENCL
  auto e = std::make_unique<CpuEngine>();
  e->sort = pipeline.sort.value_or(SortMethod::counting);
  cl::EngineOptions options;
  options.device = {pipeline.opencl_platform, pipeline.opencl_device};
  auto engine = std::make_shared<cl::Engine>(options);
  e->last->device = engine->device().summary();
  e->build = [engine, sort = e->sort, last = e->last](const std::vector<Photon>& map,
                                                      const VoxelGrid& grid) {
    cl::SortResult r = engine->sort_and_build(map, grid, sort);
    cpu::VoxelBuild b;
    b.photons = std::move(r.photons);
    b.keys = std::move(r.keys);
    b.voxels = std::move(r.voxels);
    b.valid_count = r.valid_count;
    b.sort_ms = r.times.upload_ms + r.times.keys_ms + r.times.sort_ms + r.times.gather_ms;
    b.build_ms = r.times.voxels_ms + r.times.download_ms;
    report_stage_times(r.times, *last);
    return b;
  };
  return e;
#else
  (void)pipeline;
  throw SettingError("sort_engine", "this build has no OpenCL engine");
#endif
}

class CpuRenderer : public Renderer {
 public:
  CpuRenderer(const Scene& scene, const RenderSettings& settings, const PipelineOptions& pipeline,
              unsigned threads)
      : threads_(threads) {
    update(scene, settings, pipeline);
  }

  FrameResult render_frame(bool read_image, const std::function<void(double)>& progress) override {
    run(progress);
    FrameResult r = last_;  // without the image: a bench frame copies none
    if (read_image) r.image = workspace_.image;
    return r;
  }
  void submit_frame() override {
    run({});
    unpolled_ = static_cast<const PassTimes&>(last_);
  }
  std::optional<PassTimes> poll_times() override { return std::exchange(unpolled_, std::nullopt); }
  Image read_image() const override { return workspace_.image; }

  bool accepts(const Scene&, const RenderSettings&, const PipelineOptions&) const override {
    return true;  // every frame sizes its buffers to what it needs
  }
  void update(const Scene& scene, const RenderSettings& settings,
              const PipelineOptions& pipeline) override {
    check_cpu_pipeline(settings, pipeline);
    make_frame_params(scene, settings, initial_grid(scene, settings));  // depth, image size
    const bool opencl = pipeline.sort_engine == SortEngine::opencl;
    if (!opencl) {
      engine_.reset();
    } else if (!engine_ || pipeline.opencl_platform != pipeline_.opencl_platform ||
               pipeline.opencl_device != pipeline_.opencl_device ||
               pipeline.sort.value_or(SortMethod::counting) != engine_->sort) {
      engine_ = make_cpu_engine(pipeline);
    }
    scene_ = scene;
    animated_time_ = 0.0f;  // a scene's water stands where it is at time 0
    settings_ = settings;
    pipeline_ = pipeline;
  }

  std::string sort_description() const override {
    if (settings_.gather == GATHER_VOXEL && engine_)
      return std::string("opencl ") + name_of(engine_->sort) + " on " + engine_->last->device;
    if (settings_.gather == GATHER_VOXEL) return "radix";
    if (settings_.gather == GATHER_LEXICOGRAPHIC) return "comparison";
    return "none";
  }
  std::optional<EngineReport> engine_report() override {
    if (!engine_) return std::nullopt;
    return *engine_->last;
  }
  uint64_t count_voxels_used() override { return last_.voxels_used; }

 private:
  void run(const std::function<void(double)>& progress) {
    double animate_ms = 0.0;
    if (!scene_.waters.empty() && settings_.time != animated_time_) {
      const auto start = std::chrono::steady_clock::now();
      animate_scene(scene_, settings_.time);
      animated_time_ = settings_.time;
      animate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    }
    last_ = cpu::render_frame(scene_, settings_, threads_, progress,
                              engine_ ? engine_->build : cpu::VoxelBuilder{}, workspace_);
    last_.animate_ms = animate_ms;
    last_.total_ms += animate_ms;
  }

  unsigned threads_;
  Scene scene_;
  float animated_time_ = 0.0f;  // the time scene_'s animated geometry stands at
  RenderSettings settings_;
  PipelineOptions pipeline_;
  std::unique_ptr<CpuEngine> engine_;  // passes 2-3 by OpenCL, where the pipeline says so
  FrameResult last_;         // without its image, which is workspace_.image
  cpu::FrameWorkspace workspace_;  // the buffers and the image, kept from frame to frame
  std::optional<PassTimes> unpolled_;
};

class CpuDevice : public Device {
 public:
  explicit CpuDevice(unsigned threads) : threads_(cpu::resolve_threads(threads)) {}
  Backend backend() const override { return Backend::cpu; }
  std::string device_name() const override { return std::to_string(threads_) + " threads"; }
  bool can_present() const override { return false; }

  void check_memory(const Scene& scene, const RenderSettings& settings) const override {
    check_frame_memory(scene, settings, initial_grid(scene, settings), true);
  }
  std::vector<PipelineOptions> engine_variants(const PipelineOptions& base,
                                               std::vector<std::string>&,
                                               std::string& why) const override {
#ifdef CAUSTICS_HAVE_OPENCL
    if (!opencl_installed(why)) return {};
    PipelineOptions p = base;
    p.sort_engine = SortEngine::opencl;
    return {p};
#else
    (void)base;
    why = "this build has no OpenCL engine";
    return {};
#endif
  }
  std::unique_ptr<Renderer> make_renderer(const Scene& scene, const RenderSettings& settings,
                                          const PipelineOptions& pipeline) override {
    check(settings, pipeline);
    return std::make_unique<CpuRenderer>(scene, settings, pipeline, threads_);
  }

 private:
  unsigned threads_;
};

}  // namespace

std::unique_ptr<Device> make_cpu_device(unsigned threads) {
  return std::make_unique<CpuDevice>(threads);
}

}  // namespace caustics::detail
