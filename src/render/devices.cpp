// open_device(): which backend runs, and the checks every backend shares.
#include <memory>
#include <string>

#include "core/error.h"
#include "cpu/pipeline.h"
#include "render/backends.h"
#include "render/renderer.h"

namespace caustics {

namespace detail {

void check_sort_engine(const RenderSettings& settings, const PipelineOptions& pipeline) {
  if (pipeline.sort_engine == SortEngine::opencl)
    return check_external_passes(settings.gather, pipeline.raster);
  if (pipeline.handover != HandoverPath::automatic)
    throw SettingError("handover",
                       "chooses how the map passes to the OpenCL engine, which "
                       "this pipeline does not use (sort engine native)");
  if (pipeline.handover_sync != HandoverSync::automatic)
    throw SettingError("handover_sync",
                       "chooses how the map passes to the OpenCL engine, which "
                       "this pipeline does not use (sort engine native)");
}

#ifdef CAUSTICS_HAVE_OPENCL
void report_stage_times(const cl::StageTimes& t, EngineReport& r) {
  r.times_ms = {{"upload", t.upload_ms}, {"keys", t.keys_ms},     {"sort", t.sort_ms},
                {"gather", t.gather_ms}, {"voxels", t.voxels_ms}, {"download", t.download_ms}};
  r.passes_ms = t.build_ms();
}

bool opencl_installed(std::string& why) {
  if (!cl::list_devices().empty()) return true;
  why = "no OpenCL platform installed";
  return false;
}
#endif

}  // namespace detail

Pass4Work count_pass4_work(const Scene& scene, const RenderSettings& settings, unsigned threads) {
  const cpu::PreparedFrame frame = cpu::prepare_frame(scene, settings, threads);
  return cpu::count_pass4_work(frame.buffers, threads);
}

void check_pipeline(Backend backend, const RenderSettings& settings,
                    const PipelineOptions& pipeline) {
  if (backend == Backend::cpu) return detail::check_cpu_pipeline(settings, pipeline);
#ifdef CAUSTICS_HAVE_GL
  if (backend == Backend::gl) return detail::check_gl_pipeline(settings, pipeline);
#endif
  if (backend == Backend::gl) throw SettingError("backend", "this build has no GL backend");
  detail::check_sort_engine(settings, pipeline);  // automatic: what every backend checks
}

std::unique_ptr<Device> open_device(const DeviceOptions& options, std::string* note) {
  if (note) note->clear();
  if (options.backend == Backend::cpu) return detail::make_cpu_device(options.threads);
#ifdef CAUSTICS_HAVE_GL
  std::string why;
  std::unique_ptr<Device> gl =
      detail::make_gl_device(options.use_current_context, options.gl_debug, &why);
  if (options.backend == Backend::gl) {
    if (!gl) throw RuntimeError("no OpenGL 4.5 context for the GL backend: " + why);
    return gl;
  }
  if (gl && !gl->is_software()) {
    if (note) *note = "backend: " + gl->description();
    return gl;
  }
  if (note)
    *note = "backend: cpu (" + (gl ? gl->device_name() + " is a software rasteriser" : why) + ")";
#else
  if (options.backend == Backend::gl) throw SettingError("backend", "this build has no GL backend");
  if (note) *note = "backend: cpu (this build has no GL backend)";
#endif
  return detail::make_cpu_device(options.threads);
}

}  // namespace caustics
