// The GL pipeline behind the Renderer interface: gl::Renderer, with passes 2-3 by the OpenCL
// engine through a handover (src/interop) where the pipeline says so.
#include <memory>
#include <string>

#include "core/error.h"
#include "gl/accumulator.h"
#include "gl/backend.h"
#include "gl/context.h"
#include "gl/shader_loader.h"
#include "render/backends.h"
#ifdef CAUSTICS_HAVE_INTEROP
#include "interop/handover.h"
#endif

namespace caustics::detail {

void check_gl_pipeline(const RenderSettings& settings, const PipelineOptions& pipeline) {
  if (pipeline.sort == SortMethod::counting && settings.gather == GATHER_LEXICOGRAPHIC &&
      pipeline.sort_engine == SortEngine::native)
    throw SettingError("sort",
                       "the counting sort builds the voxel map only; the lexicographic "
                       "map needs radix or bitonic");
  check_sort_engine(settings, pipeline);
#ifndef CAUSTICS_HAVE_INTEROP
  if (pipeline.sort_engine == SortEngine::opencl)
    throw SettingError("sort_engine", "this build has no GL-OpenCL handover");
#endif
}

namespace {

// What makes an OpenCL builder: a change of any of these makes a new one.
bool same_engine(const PipelineOptions& a, const PipelineOptions& b) {
  return a.sort_engine == b.sort_engine && a.opencl_platform == b.opencl_platform &&
         a.opencl_device == b.opencl_device && a.handover == b.handover &&
         a.handover_sync == b.handover_sync &&
         (a.sort_engine == SortEngine::native || a.sort == b.sort);
}

class GlRenderer : public Renderer {
 public:
  GlRenderer(const Scene& scene, const RenderSettings& settings, const PipelineOptions& pipeline)
      : renderer_(scene, settings), settings_(settings), pipeline_(pipeline) {
    builder_ = make_builder(pipeline);  // GlDevice::make_renderer checked the pipeline
  }

  FrameResult render_frame(bool read_image, const std::function<void(double)>&) override {
    gl::FrameOptions options = frame_options();
    options.read_image = read_image;
    FrameResult r = renderer_.render_frame(options);
    voxels_used_ = r.voxels_used;
    return r;
  }
  void submit_frame() override { renderer_.submit_frame(frame_options()); }
  std::optional<PassTimes> poll_times() override { return renderer_.poll_times(); }
  Image read_image() const override { return renderer_.read_image(); }

  bool accepts(const Scene& scene, const RenderSettings& settings,
               const PipelineOptions&) const override {
    return renderer_.accepts(scene, settings);
  }
  void update(const Scene& scene, const RenderSettings& settings,
              const PipelineOptions& pipeline) override {
    check_gl_pipeline(settings, pipeline);
    // A failed builder leaves the renderer as it was.
    const bool new_builder = !same_engine(pipeline, pipeline_);
    std::unique_ptr<gl::ExternalBuilder> builder = new_builder ? make_builder(pipeline) : nullptr;
    renderer_.update(scene, settings);
    settings_ = settings;
    pipeline_ = pipeline;
    if (new_builder) builder_ = std::move(builder);
  }

  std::string sort_description() const override {
    if (builder_) return builder_->describe();
    if (settings_.gather != GATHER_VOXEL && settings_.gather != GATHER_LEXICOGRAPHIC) return "none";
    return name_of(sort());
  }
  std::optional<EngineReport> engine_report() override {
#ifdef CAUSTICS_HAVE_INTEROP
    if (!builder_) return std::nullopt;
    auto& b = static_cast<interop::OpenClBuilder&>(*builder_);
    const cl::StageTimes t = b.last_times();
    EngineReport r;
    r.device = b.device().summary();
    r.handover = name_of(b.path());
    r.handover_sync = name_of(b.sync());
    report_stage_times(t, r);
    return r;
#else
    return std::nullopt;
#endif
  }
  std::optional<SharedGatherCounts> shared_gathers() override {
    return renderer_.read_shared_gathers();
  }
  std::optional<std::vector<ProgramBuild>> program_builds() const override {
    const std::vector<ProgramBuild>& all = gl::program_builds();
    return std::vector<ProgramBuild>(all.begin() + std::ptrdiff_t(first_build_), all.end());
  }
  uint64_t count_voxels_used() override {
    if (!builder_) return voxels_used_;
    uint64_t used = 0;  // the external build counts no voxels: count them here
    for (const VoxelRange& v : renderer_.read_voxels()) used += v.end > v.begin;
    return used;
  }
  uint32_t gl_image_texture() const override {
    return renderer_.image_texture();
  }
  bool can_accumulate() const override { return true; }
  void accumulate(uint32_t slot, float keep) override {
    std::unique_ptr<gl::FrameAccumulator>& sum = sums_[slot & 1u];
    if (!sum) sum = std::make_unique<gl::FrameAccumulator>();
    sum->add(renderer_.image_texture(), uvec2(settings_.image_width, settings_.image_height), keep);
  }
  Image read_mean(uint32_t slot) const override {
    const auto& sum = sums_[slot & 1u];
    return sum ? sum->read() : Image();
  }

 private:
  std::unique_ptr<gl::FrameAccumulator> sums_[2];  // made on first use
  SortMethod sort() const {
    return pipeline_.sort.value_or(default_sort(settings_.gather));
  }
  gl::FrameOptions frame_options() const {
    gl::FrameOptions o;
    o.sort = sort();
    o.fuse_histogram = pipeline_.fuse_histogram;
    o.raster = pipeline_.raster;
    o.deferred_gather = pipeline_.deferred_gather;
    o.shared_gather_visits = pipeline_.shared_gather_visits;
    o.wide_gather_visits = pipeline_.wide_gather_visits;
    o.gather_planes = pipeline_.gather_planes;
    o.external = builder_.get();
    return o;
  }
  std::unique_ptr<gl::ExternalBuilder> make_builder(const PipelineOptions& pipeline) const {
    if (pipeline.sort_engine != SortEngine::opencl) return nullptr;
#ifdef CAUSTICS_HAVE_INTEROP
    interop::BuilderOptions o;
    o.device = {pipeline.opencl_platform, pipeline.opencl_device};
    o.sort = pipeline.sort.value_or(SortMethod::counting);
    o.path = pipeline.handover;
    o.sync = pipeline.handover_sync;
    return interop::make_opencl_builder(renderer_, o);
#else
    throw SettingError("sort_engine", "this build has no GL-OpenCL handover");
#endif
  }

  size_t first_build_ = gl::program_builds().size();  // this renderer's, from here on
  gl::Renderer renderer_;                             // (after first_build_: it compiles)
  RenderSettings settings_;
  PipelineOptions pipeline_;
  std::unique_ptr<gl::ExternalBuilder> builder_;  // passes 2-3 by OpenCL; after renderer_
  uint64_t voxels_used_ = 0;
};

class GlDevice : public Device {
 public:
  GlDevice(std::unique_ptr<gl::HeadlessContext> context, gl::DeviceInfo info)
      : context_(std::move(context)), info_(std::move(info)) {}
  Backend backend() const override { return Backend::gl; }
  std::string device_name() const override { return info_.summary(); }
  bool is_software() const override { return info_.software; }
  bool can_present() const override { return true; }
  void check_memory(const Scene& scene, const RenderSettings& settings) const override {
    check_frame_memory(scene, settings, initial_grid(scene, settings), false);
  }
  std::vector<PipelineOptions> engine_variants(const PipelineOptions& base,
                                               std::vector<std::string>& notes,
                                               std::string& why) const override {
#ifdef CAUSTICS_HAVE_INTEROP
    if (!opencl_installed(why)) return {};
    interop::BuilderOptions o;
    o.device = {base.opencl_platform, base.opencl_device};
    o.sort = base.sort.value_or(SortMethod::counting);
    o.path = base.handover;
    o.sync = base.handover_sync;
    const std::vector<interop::PathSupport> paths =
        interop::probe_paths(cl::select_device(cl::list_devices(), o.device));
    for (const interop::PathSupport& p : paths)
      notes.push_back(std::string("handover ") + name_of(p.path) + ": " +
                      (p.available ? "" : "not here: ") + p.reason);
    std::vector<PipelineOptions> out;
    for (const interop::BuilderOptions& v : interop::runnable_options(o, paths)) {
      PipelineOptions p = base;
      p.sort_engine = SortEngine::opencl;
      p.handover = v.path;
      p.handover_sync = v.sync;
      out.push_back(p);
    }
    return out;
#else
    (void)base;
    (void)notes;
    why = "this build has no GL-OpenCL handover";
    return {};
#endif
  }
  std::unique_ptr<Renderer> make_renderer(const Scene& scene, const RenderSettings& settings,
                                          const PipelineOptions& pipeline) override {
    check(settings, pipeline);
    return std::make_unique<GlRenderer>(scene, settings, pipeline);
  }

 private:
  std::unique_ptr<gl::HeadlessContext> context_;  // null: the caller's, current
  gl::DeviceInfo info_;
};

}  // namespace

std::unique_ptr<Device> make_gl_device(bool use_current_context, bool debug, std::string* why) {
  if (use_current_context) {  // its GL entry points are loaded (gl::load_gl)
    return std::make_unique<GlDevice>(nullptr, gl::query_device_info());
  }
  std::unique_ptr<gl::HeadlessContext> context = gl::HeadlessContext::try_create({debug}, why);
  if (!context) return nullptr;
  gl::DeviceInfo info = context->info();
  return std::make_unique<GlDevice>(std::move(context), std::move(info));
}

}  // namespace caustics::detail
