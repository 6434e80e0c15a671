// The cl_khr_gl_sharing path (AMD, Intel, Mesa's rusticl; not NVIDIA's headless driver, not
// PoCL): the OpenCL context is made for the current EGL context, and OpenCL wraps the GL buffers
// themselves (clCreateFromGLBuffer). A build is glFinish, acquire, the kernels, release and
// clFinish, as the extension asks where cl_khr_gl_event is not used.
#include <CL/cl_gl.h>
#include <EGL/egl.h>
#include <glad/gl.h>

#include "core/error.h"
#include "interop/builders.h"
#include "interop/cl_call.h"

namespace caustics::interop::detail {
namespace {

// The properties of an OpenCL context shared with the current EGL context.
std::vector<cl_context_properties> sharing_properties() {
  return {CL_GL_CONTEXT_KHR, cl_context_properties(eglGetCurrentContext()), CL_EGL_DISPLAY_KHR,
          cl_context_properties(eglGetCurrentDisplay())};
}

// The device OpenCL says the current GL context runs on, on `device`'s platform, or null.
cl_device_id device_for_gl_context(const cl::DeviceInfo& device, std::string* why) {
  cl_platform_id platform = platform_of(device);
  std::vector<cl_context_properties> properties = sharing_properties();
  properties.push_back(CL_CONTEXT_PLATFORM);
  properties.push_back(cl_context_properties(platform));
  properties.push_back(0);
  auto get_info = reinterpret_cast<clGetGLContextInfoKHR_fn>(
      clGetExtensionFunctionAddressForPlatform(platform, "clGetGLContextInfoKHR"));
  if (!get_info) {
    *why = device.platform_name + " has no clGetGLContextInfoKHR";
    return nullptr;
  }
  cl_device_id id = nullptr;
  cl_int err =
      get_info(properties.data(), CL_CURRENT_DEVICE_FOR_GL_CONTEXT_KHR, sizeof id, &id, nullptr);
  if (err != CL_SUCCESS || !id) {
    *why = "clGetGLContextInfoKHR finds no device for this GL context: " + cl_error_name(err);
    return nullptr;
  }
  return id;
}

class GlSharingBuilder final : public GlBufferBuilder {
 public:
  GlSharingBuilder(cl::Engine engine, const gl::Renderer& renderer, SortMethod sort)
      : GlBufferBuilder(std::move(engine), renderer, sort) {
    const cl_context context = engine_.native().context;
    const gl::Buffer* buffers[] = {&traced_, &sorted_, &voxels_, &count_};
    for (int i = 0; i < 4; ++i) {
      cl_int err = CL_SUCCESS;
      mems_[i] = clCreateFromGLBuffer(context, CL_MEM_READ_WRITE, buffers[i]->id(), &err);
      check_cl(err, "clCreateFromGLBuffer");
    }
  }
  ~GlSharingBuilder() override {
    for (cl_mem m : mems_)
      if (m) clReleaseMemObject(m);
  }

  HandoverPath path() const override { return HandoverPath::gl_sharing; }

  void build(uint32_t photons, const VoxelGrid& grid) override {
    const cl_command_queue queue = engine_.native().queue;
    glFinish();  // GL's writes done before OpenCL acquires the buffers
    check_cl(clEnqueueAcquireGLObjects(queue, 4, mems_, 0, nullptr, nullptr),
             "clEnqueueAcquireGLObjects");
    // After the first build the voxel array holds only what the engine wrote: it then empties
    // the voxels of the last build instead of the whole grid.
    engine_.enqueue_build({mems_[0], mems_[1], mems_[2], mems_[3], kept_}, photons, grid, sort_);
    kept_ = true;
    check_cl(clEnqueueReleaseGLObjects(queue, 4, mems_, 0, nullptr, nullptr),
             "clEnqueueReleaseGLObjects");
    check_cl(clFinish(queue), "clFinish");
  }

  cl::StageTimes last_times() override { return engine_.last_times(); }

 private:
  bool kept_ = false;  // the voxel array holds the engine's last build
  cl_mem mems_[4] = {};
};

}  // namespace

PathSupport probe_gl_sharing(const cl::DeviceInfo& device) {
  PathSupport s;
  s.path = HandoverPath::gl_sharing;
  if (!device.has_extension("cl_khr_gl_sharing")) {
    s.reason = device.device_name + " does not offer cl_khr_gl_sharing";
    return s;
  }
  if (eglGetCurrentContext() == EGL_NO_CONTEXT) {
    s.reason = "no current EGL context to share";
    return s;
  }
  cl_device_id id = device_for_gl_context(device, &s.reason);
  if (!id) return s;
  if (id != device_of(device)) {
    s.reason = "the GL context runs on another OpenCL device than " + device.device_name;
    return s;
  }
  s.available = true;
  s.reason = "cl_khr_gl_sharing on " + device.device_name;
  return s;
}

std::unique_ptr<OpenClBuilder> make_gl_sharing(const gl::Renderer& renderer,
                                               const BuilderOptions& options,
                                               const cl::DeviceInfo& device, std::string* why) {
  const PathSupport support = probe_gl_sharing(device);
  if (!support.available) {
    *why = support.reason;
    return nullptr;
  }
  cl::EngineOptions engine_options;
  engine_options.device = options.device;
  engine_options.context_properties = sharing_properties();
  cl::Engine engine(engine_options);
  engine.check_sizes(renderer.photon_capacity(), renderer.voxel_capacity(), options.sort);
  return std::make_unique<GlSharingBuilder>(std::move(engine), renderer, options.sort);
}

}  // namespace caustics::interop::detail
