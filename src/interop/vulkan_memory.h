// Device memory that GL and OpenCL can share, allocated by Vulkan (the "external memory" path of
// the handover, docs/opencl.md).
//
// Neither GL (GL_EXT_memory_object_fd) nor OpenCL (cl_khr_external_memory_opaque_fd) can export
// memory, only import it, so Vulkan allocates it, exportable as an opaque POSIX fd, and GL and
// OpenCL each import an fd of their own (export_fd() makes a new one each call). The three must
// be the same GPU, which the device UUIDs tell (VkPhysicalDeviceIDProperties::deviceUUID,
// GL_DEVICE_UUID_EXT, CL_DEVICE_UUID_KHR): the exporter is made for a UUID, not chosen by index.
//
// The Vulkan loader (libvulkan.so.1) is opened at run time and every entry point comes through
// vkGetInstanceProcAddr / vkGetDeviceProcAddr, so the binary does not link it and runs where it
// is missing (the path is then not available, which try_create says). Nothing here prints.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

namespace caustics::interop {

// A device UUID, as all three APIs give it (VK_UUID_SIZE == GL_UUID_SIZE_EXT == CL_UUID_SIZE_KHR).
using Uuid = std::array<uint8_t, 16>;

// The UUID in the usual 8-4-4-4-12 hex form ("6d657361-3232-2e33-2e36-000000000000"), as
// vulkaninfo and clinfo print it.
std::string uuid_hex(const Uuid& uuid);

// One Vulkan instance and logical device (no queues are used), able to allocate exportable
// memory and semaphores. The Memory and Semaphore objects it makes keep the device alive (they
// share its ownership), so they may outlive the exporter; the device, the instance and the loader
// go when the last of them does.
class VulkanExporter {
 public:
  struct Device;  // the loader, the instance, the device and their entry points (internal)

  // Memory of the device, exportable as an opaque fd. GL and OpenCL import it at size().
  class Memory {
   public:
    ~Memory();
    Memory(const Memory&) = delete;
    Memory& operator=(const Memory&) = delete;

    // Bytes of the allocation (>= the bytes asked for + kImportSlack: the driver's size of the
    // buffer). The importers must be given this size, not the one asked for.
    uint64_t size() const { return size_; }
    // Whether the allocation is dedicated (VkMemoryDedicatedAllocateInfo, as the driver asked):
    // GL must then import it with GL_DEDICATED_MEMORY_OBJECT_EXT set (gl::import_memory_fd's
    // `dedicated`), or the import fails or reads garbage.
    bool dedicated() const { return dedicated_; }
    // A new fd of the memory each call (vkGetMemoryFdKHR); the caller owns it, and an importer
    // (glImportMemoryFdEXT, clCreateBufferWithProperties) takes it over. Throws RuntimeError
    // naming the VkResult where the driver gives none.
    int export_fd() const;

   private:
    friend class VulkanExporter;
    struct Handles;  // the device, the VkBuffer (only to size and bind it) and the VkDeviceMemory
    explicit Memory(std::unique_ptr<Handles> handles);
    std::unique_ptr<Handles> handles_;
    uint64_t size_ = 0;
    bool dedicated_ = false;
  };

  // A binary semaphore, exportable as an opaque fd (VkExportSemaphoreCreateInfo).
  class Semaphore {
   public:
    ~Semaphore();
    Semaphore(const Semaphore&) = delete;
    Semaphore& operator=(const Semaphore&) = delete;

    // A new fd of the semaphore each call (vkGetSemaphoreFdKHR); the caller owns it, and an
    // importer (glImportSemaphoreFdEXT, clCreateSemaphoreWithPropertiesKHR) takes it over.
    // Throws RuntimeError naming the VkResult where the driver gives none.
    int export_fd() const;

   private:
    friend class VulkanExporter;
    struct Handles;  // the device and the VkSemaphore
    explicit Semaphore(std::unique_ptr<Handles> handles);
    std::unique_ptr<Handles> handles_;
  };

  // The exporter on the Vulkan device whose deviceUUID is `device_uuid`, where that device
  // offers VK_KHR_external_memory_fd and can export buffer memory as an opaque fd; semaphores
  // come too where it also offers VK_KHR_external_semaphore_fd (they are optional:
  // has_semaphores()). Null where that is not possible, with one line in *reason (if given)
  // saying what is missing: the loader, an instance (with its VkResult), a device of that UUID
  // (listing every device's name and UUID), or an extension. Never throws for what is missing.
  static std::unique_ptr<VulkanExporter> try_create(const Uuid& device_uuid, std::string* reason);

  ~VulkanExporter();
  VulkanExporter(const VulkanExporter&) = delete;
  VulkanExporter& operator=(const VulkanExporter&) = delete;

  // The device's name (VkPhysicalDeviceProperties::deviceName), "llvmpipe (LLVM 15.0.6, 256
  // bits)", "NVIDIA H100 80GB HBM3".
  std::string device_name() const;
  // Its VkPhysicalDeviceIDProperties::deviceUUID (the one asked for) and driverUUID. Opaque fds
  // are only meant to pass between APIs of the same device and driver: GL_DRIVER_UUID_EXT and
  // CL_DRIVER_UUID_KHR tell the importers' driver.
  Uuid device_uuid() const;
  Uuid driver_uuid() const;
  // Whether create_semaphore() works (VK_KHR_external_semaphore_fd, opaque fds exportable).
  bool has_semaphores() const;

  // Bytes allocate() adds beyond those asked for. An importer may need the memory to extend past
  // the end of the buffer it puts on it: Mesa's llvmpipe sizes a GL buffer of n bytes as n + 48
  // (slack for its rasteriser, llvmpipe_resource_from_memobj) and refuses memory smaller than
  // that (GL_OUT_OF_MEMORY from glNamedBufferStorageMemEXT), while the memory it imports from a
  // lavapipe allocation of n bytes is n + 40 (Mesa 22.3). With the slack a GL buffer of the bytes
  // asked for fits on every driver.
  static constexpr uint64_t kImportSlack = 256;

  // Device-local memory for a buffer of `bytes` (> 0), exportable as an opaque fd: the memory of
  // a storage buffer (STORAGE | TRANSFER_SRC | TRANSFER_DST) of bytes + kImportSlack, so that the
  // importers may use it as any buffer of `bytes`. A device-local type is taken where the buffer
  // allows one, else any it allows. One allocation per shared buffer: llvmpipe ignores the offset
  // of a GL buffer into imported memory (see gl::buffer_over). Throws RuntimeError naming the
  // size and the VkResult where the driver refuses.
  std::unique_ptr<Memory> allocate(uint64_t bytes);

  // An exportable binary semaphore. Throws RuntimeError where !has_semaphores() or the driver
  // refuses (naming the VkResult).
  std::unique_ptr<Semaphore> create_semaphore();

 private:
  explicit VulkanExporter(std::shared_ptr<Device> device) : device_(std::move(device)) {}
  std::shared_ptr<Device> device_;
};

}  // namespace caustics::interop
