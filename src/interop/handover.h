// --sort-engine opencl with the GL backend: the paper's division of the frame. GL traces the
// photons (pass 1) and renders (pass 4); the OpenCL engine (src/cl) sorts the map by voxel
// (pass 2) and fills the voxel array (pass 3) in between. This module hands the map from GL to
// OpenCL and the results back, by the best path the two drivers allow:
//
//   gl_sharing       cl_khr_gl_sharing: OpenCL wraps the GL buffers themselves
//                    (clCreateFromGLBuffer), acquired and released around the build.
//   external_memory  the buffers live in memory that Vulkan allocates and exports as opaque fds,
//                    imported by GL (GL_EXT_memory_object_fd) and OpenCL
//                    (cl_khr_external_memory_opaque_fd): NVIDIA's headless driver, which has no
//                    cl_khr_gl_sharing. Synchronised by exported semaphores where GL and OpenCL
//                    both import them, else by glFinish / clFinish.
//   staged           the map read back to the host, sorted by OpenCL from there, and the results
//                    uploaded to GL: works on every pair of drivers (PoCL with Mesa in CI).
//
//   gl::Renderer renderer(scene, settings);                 // a current GL context
//   auto builder = interop::make_opencl_builder(renderer, {.sort = SortMethod::counting});
//   renderer.render_frame({.external = builder.get()});     // passes 2-3 by OpenCL
//   builder->describe();  // "opencl counting on [1.0] NVIDIA H100 ..., external_memory
//   (semaphores)"
//
// docs/opencl.md describes the paths and what each costs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cl/engine.h"
#include "gl/backend.h"

namespace caustics::interop {

// gl_sharing, external_memory, staged: the order HandoverPath::automatic tries them in.
const std::vector<HandoverPath>& concrete_paths();

struct BuilderOptions {
  cl::DeviceSelector device;  // the OpenCL device (empty: the first GPU, else the first device)
  SortMethod sort = SortMethod::counting;
  // automatic: the first of concrete_paths() that can run here
  HandoverPath path = HandoverPath::automatic;
  // external_memory: semaphores (GPU-side waits) or glFinish / clFinish; automatic: semaphores
  // where GL, OpenCL and Vulkan share them
  HandoverSync sync = HandoverSync::automatic;
};

// Whether a path can run between the current GL context and an OpenCL device, and why not.
struct PathSupport {
  HandoverPath path = HandoverPath::staged;
  bool available = false;
  bool semaphores = false;  // external_memory: GL, OpenCL and Vulkan share semaphores
  std::string reason;       // why not, where not; what it would use, where it can
};

// The OpenCL half of the frame, as gl::Renderer's external build.
class OpenClBuilder : public gl::ExternalBuilder {
 public:
  virtual HandoverPath path() const = 0;
  virtual HandoverSync sync() const = 0;  // HandoverSync::finish for the paths that have no choice
  virtual const cl::DeviceInfo& device() const = 0;
  virtual SortMethod sort() const = 0;
  // The OpenCL device times of the last build (waits for the OpenCL queue). For the staged path
  // they include the upload and the readback; the GL side's copies are in the frame's GL times.
  virtual cl::StageTimes last_times() = 0;
};

// Each concrete path's support for `device` and the current GL context, in auto's order.
std::vector<PathSupport> probe_paths(const cl::DeviceInfo& device);

// Every way a builder can run, from probe_paths()'s `paths`: each available path (only
// base.path unless automatic), external memory once per sync it offers (finish, then
// semaphores where shared; only base.sync unless automatic), with base's device and sort. What
// the bench times and the tests compare. InputError where base names a path that cannot run.
std::vector<BuilderOptions> runnable_options(const BuilderOptions& base,
                                             const std::vector<PathSupport>& paths);

// The builder for `renderer`'s photon capacity and voxel grid, with the current GL context (the
// renderer's). InputError where a path that was asked for cannot run here (saying why), where no
// OpenCL device matches, or where the sizes exceed a limit; RuntimeError where OpenCL, GL or
// Vulkan fails.
std::unique_ptr<OpenClBuilder> make_opencl_builder(const gl::Renderer& renderer,
                                                   const BuilderOptions& options);

}  // namespace caustics::interop
