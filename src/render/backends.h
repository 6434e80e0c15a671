// The two backends behind renderer.h, for open_device() (internal to src/render).
#pragma once

#include <memory>
#include <string>

#include "render/renderer.h"
#ifdef CAUSTICS_HAVE_OPENCL
#include "cl/engine.h"
#endif

namespace caustics::detail {

std::unique_ptr<Device> make_cpu_device(unsigned threads);
void check_cpu_pipeline(const RenderSettings& settings, const PipelineOptions& pipeline);
void check_gl_pipeline(const RenderSettings& settings, const PipelineOptions& pipeline);

// The checks every backend makes of the OpenCL engine's options: it builds the voxel map only,
// and the handover choices mean something only with it (SettingError).
void check_sort_engine(const RenderSettings& settings, const PipelineOptions& pipeline);

#ifdef CAUSTICS_HAVE_OPENCL
// The OpenCL engine's times of one build, as EngineReport has them.
void report_stage_times(const cl::StageTimes& times, EngineReport& report);
// Whether an OpenCL platform is installed; where none is, false with the reason in `why`.
bool opencl_installed(std::string& why);
#endif

#ifdef CAUSTICS_HAVE_GL
// In the current context where `use_current_context`, else in a headless context of its own
// (null, with the reason in *why, where none can be made).
std::unique_ptr<Device> make_gl_device(bool use_current_context, bool debug, std::string* why);
#endif

}  // namespace caustics::detail
