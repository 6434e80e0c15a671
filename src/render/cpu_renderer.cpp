// The CPU reference behind the Renderer interface: cpu::render_frame on the scene and settings
// it holds, with passes 2-3 by the OpenCL engine on its map where the pipeline says so.
#include <memory>
#include <string>
#include <utility>

#include "core/error.h"
#include "cpu/parallel.h"
#include "cpu/pipeline.h"
#include "render/backends.h"
#ifdef CAUSTICS_HAVE_OPENCL
#include "cl/engine.h"
#endif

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

// The OpenCL engine as the CPU pipeline's voxel builder: the map goes up, the sorted map and
// the voxel array come back.
class OpenClVoxelBuilder {
 public:
  explicit OpenClVoxelBuilder(const PipelineOptions& pipeline)
      : sort_(pipeline.sort.value_or(SortMethod::counting)) {
#ifdef CAUSTICS_HAVE_OPENCL
    cl::EngineOptions options;
    options.device = {pipeline.opencl_platform, pipeline.opencl_device};
    engine_ = std::make_shared<cl::Engine>(options);
#else
    throw SettingError("sort_engine", "this build has no OpenCL engine");
#endif
  }

  cpu::VoxelBuilder builder() {
#ifdef CAUSTICS_HAVE_OPENCL
    return [engine = engine_, sort = sort_, times = times_](const std::vector<Photon>& map,
                                                            const VoxelGrid& grid) {
      cl::SortResult r = engine->sort_and_build(map, grid, sort);
      cpu::VoxelBuild b;
      b.photons = std::move(r.photons);
      b.keys = std::move(r.keys);
      b.voxels = std::move(r.voxels);
      b.valid_count = r.valid_count;
      b.sort_ms = r.times.upload_ms + r.times.keys_ms + r.times.sort_ms + r.times.gather_ms;
      b.build_ms = r.times.voxels_ms + r.times.download_ms;
      *times = {{"upload", r.times.upload_ms}, {"keys", r.times.keys_ms},
                {"sort", r.times.sort_ms},     {"gather", r.times.gather_ms},
                {"voxels", r.times.voxels_ms}, {"download", r.times.download_ms}};
      return b;
    };
#else
    return {};
#endif
  }

  std::string device() const {
#ifdef CAUSTICS_HAVE_OPENCL
    return engine_->device().summary();
#else
    return "";
#endif
  }
  SortMethod sort() const {
    return sort_;
  }
  const std::vector<std::pair<std::string, double>>& times() const {
    return *times_;
  }

 private:
  SortMethod sort_;
#ifdef CAUSTICS_HAVE_OPENCL
  std::shared_ptr<cl::Engine> engine_;
#endif
  std::shared_ptr<std::vector<std::pair<std::string, double>>> times_ =
      std::make_shared<std::vector<std::pair<std::string, double>>>();
};

class CpuRenderer : public Renderer {
 public:
  CpuRenderer(const Scene& scene, const RenderSettings& settings, const PipelineOptions& pipeline,
              unsigned threads)
      : threads_(threads) {
    update(scene, settings, pipeline);
  }

  FrameResult render_frame(bool read_image, const std::function<void(double)>& progress) override {
    run(progress);
    FrameResult r = last_;
    if (!read_image) r.image = Image();
    return r;
  }
  void submit_frame() override {
    run({});
    unpolled_ = static_cast<const PassTimes&>(last_);
  }
  std::optional<PassTimes> poll_times() override { return std::exchange(unpolled_, std::nullopt); }
  Image read_image() const override { return last_.image; }

  bool accepts(const Scene&, const RenderSettings&, const PipelineOptions&) const override {
    return true;  // every frame allocates what it needs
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
               pipeline.sort.value_or(SortMethod::counting) != engine_->sort()) {
      engine_ = std::make_unique<OpenClVoxelBuilder>(pipeline);
    }
    scene_ = scene;
    settings_ = settings;
    pipeline_ = pipeline;
  }

  std::string sort_description() const override {
    if (settings_.gather == GATHER_VOXEL && engine_)
      return std::string("opencl ") + name_of(engine_->sort()) + " on " + engine_->device();
    if (settings_.gather == GATHER_VOXEL) return "radix";
    if (settings_.gather == GATHER_LEXICOGRAPHIC) return "comparison";
    return "none";
  }
  std::optional<EngineReport> engine_report() override {
    if (!engine_) return std::nullopt;
    EngineReport r;
    r.device = engine_->device();
    r.times_ms = engine_->times();
    return r;
  }
  uint64_t count_voxels_used() override { return last_.voxels_used; }

 private:
  void run(const std::function<void(double)>& progress) {
    last_ = cpu::render_frame(scene_, settings_, threads_, progress,
                              engine_ ? engine_->builder() : cpu::VoxelBuilder{});
  }

  unsigned threads_;
  Scene scene_;
  RenderSettings settings_;
  PipelineOptions pipeline_;
  std::unique_ptr<OpenClVoxelBuilder> engine_;
  FrameResult last_;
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
    if (cl::list_devices().empty()) {
      why = "no OpenCL platform installed";
      return {};
    }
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
