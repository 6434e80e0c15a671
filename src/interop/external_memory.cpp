// The external-memory path (NVIDIA's headless driver: no cl_khr_gl_sharing, but
// cl_khr_external_memory_opaque_fd and GL_EXT_memory_object_fd). Neither API can export memory,
// so Vulkan allocates the four shared buffers (the traced map, the sorted map, the voxel array,
// the valid count) and exports each as opaque fds; GL and OpenCL import one fd each and use the
// same device memory: nothing is copied. The three must be the same GPU: the device UUIDs of
// GL, OpenCL and Vulkan are compared first.
//
// A build, with semaphores (exported by Vulkan, imported by both, where all three offer them):
//   GL signals `traced` after pass 1;  OpenCL waits on it, acquires the buffers, runs passes 2-3,
//   releases them and signals `built`;  GL waits on `built` before pass 4.
// The CPU waits for nothing. Without semaphores: glFinish, the OpenCL work, clFinish.
#include "gl/external_memory.h"

#include <CL/cl_ext.h>
#include <glad/gl.h>

#include <algorithm>

#include "core/error.h"
#include "interop/builders.h"
#include "interop/cl_call.h"
#include "interop/vulkan_memory.h"

namespace caustics::interop::detail {
namespace {

bool has_cl_semaphores(const cl::DeviceInfo& device) {
  return device.has_extension("cl_khr_external_semaphore_opaque_fd");
}

// The extension entry points this path calls, from the device's platform.
struct ClExternalCalls {
  clEnqueueAcquireExternalMemObjectsKHR_fn acquire = nullptr;
  clEnqueueReleaseExternalMemObjectsKHR_fn release = nullptr;
  clCreateSemaphoreWithPropertiesKHR_fn create_semaphore = nullptr;
  clEnqueueWaitSemaphoresKHR_fn wait = nullptr;
  clEnqueueSignalSemaphoresKHR_fn signal = nullptr;
  clReleaseSemaphoreKHR_fn release_semaphore = nullptr;

  explicit ClExternalCalls(cl_platform_id p) {
    acquire = extension_function<clEnqueueAcquireExternalMemObjectsKHR_fn>(
        p, "clEnqueueAcquireExternalMemObjectsKHR");
    release = extension_function<clEnqueueReleaseExternalMemObjectsKHR_fn>(
        p, "clEnqueueReleaseExternalMemObjectsKHR");
    create_semaphore = extension_function<clCreateSemaphoreWithPropertiesKHR_fn>(
        p, "clCreateSemaphoreWithPropertiesKHR");
    wait = extension_function<clEnqueueWaitSemaphoresKHR_fn>(p, "clEnqueueWaitSemaphoresKHR");
    signal = extension_function<clEnqueueSignalSemaphoresKHR_fn>(p, "clEnqueueSignalSemaphoresKHR");
    release_semaphore = extension_function<clReleaseSemaphoreKHR_fn>(p, "clReleaseSemaphoreKHR");
  }
  bool semaphores() const { return create_semaphore && wait && signal && release_semaphore; }
};

// One buffer in memory the three APIs share. Members go in reverse order: the OpenCL buffer
// (released by the builder), the GL buffer, the GL memory object, the Vulkan memory.
struct SharedBuffer {
  std::unique_ptr<VulkanExporter::Memory> memory;
  gl::MemoryObject gl_memory;
  gl::Buffer gl;
  cl_mem cl = nullptr;
};

// A semaphore Vulkan exports, imported by GL and OpenCL.
struct SharedSemaphore {
  std::unique_ptr<VulkanExporter::Semaphore> vulkan;
  gl::Semaphore gl;
  cl_semaphore_khr cl = nullptr;
};

class ExternalMemoryBuilder final : public BuilderBase {
 public:
  ExternalMemoryBuilder(cl::Engine engine, const gl::Renderer& renderer, SortMethod sort,
                        std::unique_ptr<VulkanExporter> exporter, bool semaphores)
      : BuilderBase(std::move(engine), renderer, sort),
        exporter_(std::move(exporter)),
        calls_(engine_.native().platform) {
    const uint64_t map_bytes = uint64_t(capacity_) * sizeof(Photon);
    const uint64_t sizes[4] = {map_bytes, map_bytes, cells_ * sizeof(VoxelRange),
                               sizeof(uint32_t)};
    for (int i = 0; i < 4; ++i) share(buffers_[i], std::max<uint64_t>(sizes[i], 4));
    gl::throw_gl_errors("importing the shared memory into GL");
    if (semaphores) {
      share(traced_);
      share(built_);
      gl::throw_gl_errors("importing the shared semaphores into GL");
      sync_ = HandoverSync::semaphores;
    }
  }

  ~ExternalMemoryBuilder() override {
    for (SharedSemaphore* s : {&traced_, &built_})
      if (s->cl) calls_.release_semaphore(s->cl);
    for (SharedBuffer& b : buffers_)
      if (b.cl) clReleaseMemObject(b.cl);
  }

  HandoverPath path() const override { return HandoverPath::external_memory; }
  HandoverSync sync() const override { return sync_; }
  const gl::Buffer& traced_photons() const override { return buffers_[0].gl; }
  const gl::Buffer& sorted_photons() const override { return buffers_[1].gl; }
  const gl::Buffer& voxels() const override { return buffers_[2].gl; }
  const gl::Buffer& valid_count() const override { return buffers_[3].gl; }

  void build(uint32_t photons, const VoxelGrid& grid) override {
    const cl_command_queue queue = engine_.native().queue;
    cl_mem mems[4] = {buffers_[0].cl, buffers_[1].cl, buffers_[2].cl, buffers_[3].cl};
    if (sync_ == HandoverSync::semaphores) {
      gl::signal(traced_.gl, {buffers_[0].gl.id()});
      glFlush();  // the signal must reach the GPU before OpenCL waits on it
      check_cl(calls_.wait(queue, 1, &traced_.cl, nullptr, 0, nullptr, nullptr),
               "clEnqueueWaitSemaphoresKHR");
    } else {
      glFinish();
    }
    if (calls_.acquire)
      check_cl(calls_.acquire(queue, 4, mems, 0, nullptr, nullptr),
               "clEnqueueAcquireExternalMemObjectsKHR");
    // After the first build the voxel array holds only what the engine wrote: it then empties
    // the voxels of the last build instead of the whole grid.
    engine_.enqueue_build({mems[0], mems[1], mems[2], mems[3], kept_}, photons, grid, sort_);
    kept_ = true;
    if (calls_.release)
      check_cl(calls_.release(queue, 4, mems, 0, nullptr, nullptr),
               "clEnqueueReleaseExternalMemObjectsKHR");
    if (sync_ == HandoverSync::semaphores) {
      check_cl(calls_.signal(queue, 1, &built_.cl, nullptr, 0, nullptr, nullptr),
               "clEnqueueSignalSemaphoresKHR");
      check_cl(clFlush(queue), "clFlush");
      gl::wait(built_.gl, {buffers_[1].gl.id(), buffers_[2].gl.id(), buffers_[3].gl.id()});
    } else {
      check_cl(clFinish(queue), "clFinish");
    }
  }

  cl::StageTimes last_times() override { return engine_.last_times(); }

 private:
  bool kept_ = false;  // the voxel array holds the engine's last build
  void share(SharedBuffer& b, uint64_t bytes) {
    b.memory = exporter_->allocate(bytes);
    b.gl_memory =
        gl::import_memory_fd(b.memory->export_fd(), b.memory->size(), b.memory->dedicated());
    b.gl = gl::buffer_over(b.gl_memory, size_t(bytes));  // checked: Mesa reports a failed
                                                         // import only here
    // OpenCL is given an fd of its own. Whether a successful import takes the fd over is left
    // to the driver by cl_khr_external_memory_opaque_fd, so it is not closed here: closing an
    // fd the driver owns would be worse than leaving one open (docs/opencl.md).
    const int fd = b.memory->export_fd();
    const cl_mem_properties properties[] = {CL_EXTERNAL_MEMORY_HANDLE_OPAQUE_FD_KHR,
                                            cl_mem_properties(fd), 0};
    cl_int err = CL_SUCCESS;
    b.cl = clCreateBufferWithProperties(engine_.native().context, properties, CL_MEM_READ_WRITE,
                                        size_t(bytes), nullptr, &err);
    check_cl(err, "clCreateBufferWithProperties (an opaque fd from Vulkan)");
  }

  void share(SharedSemaphore& s) {
    s.vulkan = exporter_->create_semaphore();
    s.gl = gl::import_semaphore_fd(s.vulkan->export_fd());
    const cl_semaphore_properties_khr properties[] = {
        CL_SEMAPHORE_TYPE_KHR, CL_SEMAPHORE_TYPE_BINARY_KHR, CL_SEMAPHORE_HANDLE_OPAQUE_FD_KHR,
        cl_semaphore_properties_khr(s.vulkan->export_fd()), 0};
    cl_int err = CL_SUCCESS;
    s.cl = calls_.create_semaphore(engine_.native().context, properties, &err);
    check_cl(err, "clCreateSemaphoreWithPropertiesKHR (an opaque fd from Vulkan)");
  }

  std::unique_ptr<VulkanExporter> exporter_;
  ClExternalCalls calls_;
  HandoverSync sync_ = HandoverSync::finish;
  SharedBuffer buffers_[4];  // traced, sorted, voxels, valid count
  SharedSemaphore traced_, built_;
};

// What the path needs of GL, OpenCL and Vulkan; the exporter where all is there.
struct Check {
  PathSupport support;
  std::unique_ptr<VulkanExporter> exporter;
  bool semaphores = false;
};

Check check(const cl::DeviceInfo& device) {
  Check c;
  c.support.path = HandoverPath::external_memory;
  std::string& why = c.support.reason;
  if (!device.has_extension("cl_khr_external_memory_opaque_fd")) {
    why = device.device_name + " does not offer cl_khr_external_memory_opaque_fd";
    return c;
  }
  if (!gl::has_external_memory()) {
    why = "the GL context does not offer GL_EXT_memory_object_fd";
    return c;
  }
  const std::optional<gl::Uuid> gl_uuid = gl::device_uuid();
  if (!gl_uuid) {
    why = "the GL context gives no device UUID (GL_DEVICE_UUID_EXT)";
    return c;
  }
  if (device.uuid.size() != gl_uuid->size()) {
    why = device.device_name + " gives no device UUID (cl_khr_device_uuid)";
    return c;
  }
  if (!std::equal(device.uuid.begin(), device.uuid.end(), gl_uuid->begin())) {
    Uuid cl_uuid{};
    std::copy(device.uuid.begin(), device.uuid.end(), cl_uuid.begin());
    why = "OpenCL's " + device.device_name + " is not the GL context's device (UUID " +
          uuid_hex(cl_uuid) + ", GL " + uuid_hex(*gl_uuid) + ")";
    return c;
  }
  std::string vulkan_why;
  c.exporter = VulkanExporter::try_create(*gl_uuid, &vulkan_why);
  if (!c.exporter) {
    why = "Vulkan cannot allocate the shared memory: " + vulkan_why;
    return c;
  }
  c.semaphores = c.exporter->has_semaphores() && gl::has_external_semaphores() &&
                 has_cl_semaphores(device) && ClExternalCalls(platform_of(device)).semaphores();
  c.support.available = true;
  c.support.semaphores = c.semaphores;
  why = "memory allocated by Vulkan on " + c.exporter->device_name() +
        (c.semaphores ? ", semaphores shared" : ", no shared semaphores (glFinish / clFinish)");
  return c;
}

}  // namespace

PathSupport probe_external_memory(const cl::DeviceInfo& device) {
  return check(device).support;
}

std::unique_ptr<OpenClBuilder> make_external_memory(const gl::Renderer& renderer,
                                                    const BuilderOptions& options,
                                                    const cl::DeviceInfo& device,
                                                    std::string* why) {
  Check c = check(device);
  if (!c.support.available) {
    *why = c.support.reason;
    return nullptr;
  }
  if (options.sync == HandoverSync::semaphores && !c.semaphores)
    throw SettingError("handover_sync",
        "semaphores cannot run here: GL, OpenCL or Vulkan does not "
        "share opaque-fd semaphores");
  const bool semaphores = c.semaphores && options.sync != HandoverSync::finish;
  cl::EngineOptions engine_options;
  engine_options.device = options.device;
  cl::Engine engine(engine_options);
  engine.check_sizes(renderer.photon_capacity(), renderer.voxel_capacity(), options.sort);
  return std::make_unique<ExternalMemoryBuilder>(std::move(engine), renderer, options.sort,
                                                 std::move(c.exporter), semaphores);
}

}  // namespace caustics::interop::detail
