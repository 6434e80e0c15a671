#include "interop/vulkan_memory.h"

#define VK_NO_PROTOTYPES
#include <dlfcn.h>
#include <vulkan/vulkan.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace caustics::interop {

namespace {

const char* result_name(VkResult result) {
  switch (result) {
#define CAUSTICS_VK_RESULT(name) \
  case name:                     \
    return #name;
    CAUSTICS_VK_RESULT(VK_SUCCESS)
    CAUSTICS_VK_RESULT(VK_NOT_READY)
    CAUSTICS_VK_RESULT(VK_TIMEOUT)
    CAUSTICS_VK_RESULT(VK_INCOMPLETE)
    CAUSTICS_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    CAUSTICS_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    CAUSTICS_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    CAUSTICS_VK_RESULT(VK_ERROR_DEVICE_LOST)
    CAUSTICS_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    CAUSTICS_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    CAUSTICS_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    CAUSTICS_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    CAUSTICS_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    CAUSTICS_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    CAUSTICS_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    CAUSTICS_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    CAUSTICS_VK_RESULT(VK_ERROR_UNKNOWN)
    CAUSTICS_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    CAUSTICS_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    CAUSTICS_VK_RESULT(VK_ERROR_FRAGMENTATION)
    CAUSTICS_VK_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
#undef CAUSTICS_VK_RESULT
    default:
      return "VkResult (unnamed)";
  }
}

// "VK_ERROR_OUT_OF_DEVICE_MEMORY (-2)".
std::string describe(VkResult result) {
  return std::string(result_name(result)) + " (" + std::to_string(int(result)) + ")";
}

std::string version_string(uint32_t version) {
  return std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(version)) + "." +
         std::to_string(VK_API_VERSION_PATCH(version));
}

}  // namespace

std::string uuid_hex(const Uuid& uuid) {
  std::string out;
  char byte[3];
  for (size_t i = 0; i < uuid.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out.push_back('-');
    std::snprintf(byte, sizeof byte, "%02x", unsigned(uuid[i]));
    out.append(byte);
  }
  return out;
}

// ---- The device and its entry points ------------------------------------------------------------

struct VulkanExporter::Device {
  VkInstance instance = VK_NULL_HANDLE;  // the process's (see shared_instance), not owned
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::string name;
  Uuid device_uuid{};
  Uuid driver_uuid{};
  bool semaphores = false;
  bool dedicated_only = false;  // opaque-fd buffer memory must be a dedicated allocation
  VkPhysicalDeviceMemoryProperties memory_properties{};

  // Instance level.
  PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
  // Device level.
  PFN_vkDestroyDevice vkDestroyDevice = nullptr;
  PFN_vkCreateBuffer vkCreateBuffer = nullptr;
  PFN_vkDestroyBuffer vkDestroyBuffer = nullptr;
  PFN_vkGetBufferMemoryRequirements2 vkGetBufferMemoryRequirements2 = nullptr;
  PFN_vkAllocateMemory vkAllocateMemory = nullptr;
  PFN_vkFreeMemory vkFreeMemory = nullptr;
  PFN_vkBindBufferMemory vkBindBufferMemory = nullptr;
  PFN_vkGetMemoryFdKHR vkGetMemoryFdKHR = nullptr;
  PFN_vkCreateSemaphore vkCreateSemaphore = nullptr;
  PFN_vkDestroySemaphore vkDestroySemaphore = nullptr;
  PFN_vkGetSemaphoreFdKHR vkGetSemaphoreFdKHR = nullptr;

  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device() {
    if (device != VK_NULL_HANDLE && vkDestroyDevice != nullptr) vkDestroyDevice(device, nullptr);
  }

  template <class Pfn>
  Pfn instance_proc(const char* entry) const {
    return reinterpret_cast<Pfn>(vkGetInstanceProcAddr(instance, entry));
  }
};

namespace {

using Device = VulkanExporter::Device;

// Loads a device-level entry point into `slot`; false where the driver has none.
template <class Pfn>
bool load_device_proc(PFN_vkGetDeviceProcAddr get, VkDevice device, const char* name, Pfn* slot) {
  *slot = reinterpret_cast<Pfn>(get(device, name));
  return *slot != nullptr;
}

bool has_extension(const std::vector<VkExtensionProperties>& extensions, const char* name) {
  for (const VkExtensionProperties& e : extensions)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

constexpr VkBufferUsageFlags kBufferUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                            VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                            VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkExternalMemoryHandleTypeFlagBits kMemoryHandle =
    VK_EXTERNAL_MEMORY_HANDLE_TYPE_OPAQUE_FD_BIT;
constexpr VkExternalSemaphoreHandleTypeFlagBits kSemaphoreHandle =
    VK_EXTERNAL_SEMAPHORE_HANDLE_TYPE_OPAQUE_FD_BIT;

// The loader and one Vulkan instance for the whole process, made on first use and never
// destroyed. Destroying the last instance makes the loader unload the driver, and NVIDIA's
// Vulkan driver shares its libraries with its EGL driver: unloading it terminated the EGL display
// the process renders with (every later eglMakeCurrent failed with EGL_NOT_INITIALIZED, seen on
// an H200). Null, with the reason, where there is no loader or no 1.1 instance.
struct SharedInstance {
  PFN_vkGetInstanceProcAddr get_proc = nullptr;
  VkInstance instance = VK_NULL_HANDLE;
  std::string why;  // where instance is null
};

SharedInstance open_instance();

const SharedInstance& shared_instance() {
  static const SharedInstance* shared = new SharedInstance(open_instance());  // never freed
  return *shared;
}

SharedInstance open_instance() {
  SharedInstance out;
  void* library = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);  // never closed, as above
  if (library == nullptr) {
    const char* error = dlerror();
    out.why = std::string("no Vulkan loader: ") + (error != nullptr ? error : "libvulkan.so.1");
    return out;
  }
  out.get_proc =
      reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(library, "vkGetInstanceProcAddr"));
  if (out.get_proc == nullptr) {
    out.why = "libvulkan.so.1 has no vkGetInstanceProcAddr";
    return out;
  }
  // Vulkan 1.1, where external memory and the *2 queries are core.
  auto enumerate_version = reinterpret_cast<PFN_vkEnumerateInstanceVersion>(
      out.get_proc(VK_NULL_HANDLE, "vkEnumerateInstanceVersion"));
  uint32_t loader_version = VK_API_VERSION_1_0;
  if (enumerate_version != nullptr) enumerate_version(&loader_version);
  if (loader_version < VK_API_VERSION_1_1) {
    out.why = "the Vulkan loader is version " + version_string(loader_version) + "; 1.1 is needed";
    return out;
  }
  auto create_instance =
      reinterpret_cast<PFN_vkCreateInstance>(out.get_proc(VK_NULL_HANDLE, "vkCreateInstance"));
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "caustics";
  app.pEngineName = "caustics";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo instance_info{};
  instance_info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  instance_info.pApplicationInfo = &app;
  VkResult result = create_instance(&instance_info, nullptr, &out.instance);
  if (result != VK_SUCCESS) {
    out.instance = VK_NULL_HANDLE;
    out.why = "vkCreateInstance failed: " + describe(result) +
              (result == VK_ERROR_INCOMPATIBLE_DRIVER ? ", no Vulkan 1.1 driver installed" : "");
  }
  return out;
}

// The exporter's device, or null with the reason in *why. Partial state is released by
// ~Device as the shared_ptr goes.
std::shared_ptr<Device> open_device(const Uuid& uuid, std::string* why) {
  const SharedInstance& shared = shared_instance();
  if (shared.instance == VK_NULL_HANDLE) {
    *why = shared.why;
    return nullptr;
  }
  auto d = std::make_shared<Device>();
  d->vkGetInstanceProcAddr = shared.get_proc;
  d->instance = shared.instance;
  VkResult result = VK_SUCCESS;

  auto enumerate_devices =
      d->instance_proc<PFN_vkEnumeratePhysicalDevices>("vkEnumeratePhysicalDevices");
  auto get_properties =
      d->instance_proc<PFN_vkGetPhysicalDeviceProperties>("vkGetPhysicalDeviceProperties");
  auto get_properties2 =
      d->instance_proc<PFN_vkGetPhysicalDeviceProperties2>("vkGetPhysicalDeviceProperties2");
  auto get_extensions = d->instance_proc<PFN_vkEnumerateDeviceExtensionProperties>(
      "vkEnumerateDeviceExtensionProperties");
  auto get_buffer_external = d->instance_proc<PFN_vkGetPhysicalDeviceExternalBufferProperties>(
      "vkGetPhysicalDeviceExternalBufferProperties");
  auto get_semaphore_external =
      d->instance_proc<PFN_vkGetPhysicalDeviceExternalSemaphoreProperties>(
          "vkGetPhysicalDeviceExternalSemaphoreProperties");
  auto get_memory_properties = d->instance_proc<PFN_vkGetPhysicalDeviceMemoryProperties>(
      "vkGetPhysicalDeviceMemoryProperties");
  auto get_queue_families = d->instance_proc<PFN_vkGetPhysicalDeviceQueueFamilyProperties>(
      "vkGetPhysicalDeviceQueueFamilyProperties");
  auto create_device = d->instance_proc<PFN_vkCreateDevice>("vkCreateDevice");
  auto get_device_proc = d->instance_proc<PFN_vkGetDeviceProcAddr>("vkGetDeviceProcAddr");
  if (enumerate_devices == nullptr || get_properties == nullptr || get_properties2 == nullptr ||
      get_extensions == nullptr || get_buffer_external == nullptr ||
      get_semaphore_external == nullptr || get_memory_properties == nullptr ||
      get_queue_families == nullptr || create_device == nullptr || get_device_proc == nullptr) {
    *why = "the Vulkan loader lacks a Vulkan 1.1 instance function";
    return nullptr;
  }

  // The physical device of that UUID.
  uint32_t count = 0;
  result = enumerate_devices(d->instance, &count, nullptr);
  std::vector<VkPhysicalDevice> physicals(count);
  if (result == VK_SUCCESS && count > 0)
    result = enumerate_devices(d->instance, &count, physicals.data());
  if (result != VK_SUCCESS && result != VK_INCOMPLETE) {
    *why = "vkEnumeratePhysicalDevices failed: " + describe(result);
    return nullptr;
  }
  physicals.resize(count);
  std::string listed;
  for (VkPhysicalDevice physical : physicals) {
    VkPhysicalDeviceProperties properties{};
    get_properties(physical, &properties);
    if (!listed.empty()) listed.append(", ");
    listed.append(properties.deviceName);
    if (properties.apiVersion < VK_API_VERSION_1_1) {
      listed.append(" (Vulkan ").append(version_string(properties.apiVersion)).append(", no UUID)");
      continue;
    }
    VkPhysicalDeviceIDProperties ids{};
    ids.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES;
    VkPhysicalDeviceProperties2 properties2{};
    properties2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    properties2.pNext = &ids;
    get_properties2(physical, &properties2);
    Uuid found{};
    std::memcpy(found.data(), ids.deviceUUID, found.size());
    listed.append(" ").append(uuid_hex(found));
    if (found == uuid && d->physical == VK_NULL_HANDLE) {
      d->physical = physical;
      d->name = properties.deviceName;
      d->device_uuid = found;
      std::memcpy(d->driver_uuid.data(), ids.driverUUID, d->driver_uuid.size());
    }
  }
  if (d->physical == VK_NULL_HANDLE) {
    *why = "no Vulkan device with UUID " + uuid_hex(uuid) + " among [" + listed + "]";
    return nullptr;
  }

  // What it can export.
  count = 0;
  get_extensions(d->physical, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  if (count > 0) get_extensions(d->physical, nullptr, &count, extensions.data());
  extensions.resize(count);
  if (!has_extension(extensions, VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME)) {
    *why = "Vulkan device " + d->name + " lacks " + VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME;
    return nullptr;
  }
  VkPhysicalDeviceExternalBufferInfo buffer_query{};
  buffer_query.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_BUFFER_INFO;
  buffer_query.usage = kBufferUsage;
  buffer_query.handleType = kMemoryHandle;
  VkExternalBufferProperties buffer_external{};
  buffer_external.sType = VK_STRUCTURE_TYPE_EXTERNAL_BUFFER_PROPERTIES;
  get_buffer_external(d->physical, &buffer_query, &buffer_external);
  VkExternalMemoryFeatureFlags memory_features =
      buffer_external.externalMemoryProperties.externalMemoryFeatures;
  if ((memory_features & VK_EXTERNAL_MEMORY_FEATURE_EXPORTABLE_BIT) == 0) {
    *why = "Vulkan device " + d->name + " cannot export storage-buffer memory as an opaque fd";
    return nullptr;
  }
  d->dedicated_only = (memory_features & VK_EXTERNAL_MEMORY_FEATURE_DEDICATED_ONLY_BIT) != 0;

  bool semaphore_extension = has_extension(extensions, VK_KHR_EXTERNAL_SEMAPHORE_FD_EXTENSION_NAME);
  if (semaphore_extension) {
    VkPhysicalDeviceExternalSemaphoreInfo semaphore_query{};
    semaphore_query.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_SEMAPHORE_INFO;
    semaphore_query.handleType = kSemaphoreHandle;
    VkExternalSemaphoreProperties semaphore_external{};
    semaphore_external.sType = VK_STRUCTURE_TYPE_EXTERNAL_SEMAPHORE_PROPERTIES;
    get_semaphore_external(d->physical, &semaphore_query, &semaphore_external);
    d->semaphores = (semaphore_external.externalSemaphoreFeatures &
                     VK_EXTERNAL_SEMAPHORE_FEATURE_EXPORTABLE_BIT) != 0;
  }
  get_memory_properties(d->physical, &d->memory_properties);

  // The logical device: one queue (a device must have one), never used.
  count = 0;
  get_queue_families(d->physical, &count, nullptr);
  if (count == 0) {
    *why = "Vulkan device " + d->name + " has no queue family";
    return nullptr;
  }
  float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{};
  queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue.queueFamilyIndex = 0;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  std::vector<const char*> enabled = {VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME};
  if (d->semaphores) enabled.push_back(VK_KHR_EXTERNAL_SEMAPHORE_FD_EXTENSION_NAME);
  VkDeviceCreateInfo device_info{};
  device_info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue;
  device_info.enabledExtensionCount = uint32_t(enabled.size());
  device_info.ppEnabledExtensionNames = enabled.data();
  result = create_device(d->physical, &device_info, nullptr, &d->device);
  if (result != VK_SUCCESS) {
    d->device = VK_NULL_HANDLE;
    *why = "vkCreateDevice on " + d->name + " failed: " + describe(result);
    return nullptr;
  }
  VkDevice device = d->device;
  bool loaded =
      load_device_proc(get_device_proc, device, "vkDestroyDevice", &d->vkDestroyDevice) &&
      load_device_proc(get_device_proc, device, "vkCreateBuffer", &d->vkCreateBuffer) &&
      load_device_proc(get_device_proc, device, "vkDestroyBuffer", &d->vkDestroyBuffer) &&
      load_device_proc(get_device_proc, device, "vkGetBufferMemoryRequirements2",
                       &d->vkGetBufferMemoryRequirements2) &&
      load_device_proc(get_device_proc, device, "vkAllocateMemory", &d->vkAllocateMemory) &&
      load_device_proc(get_device_proc, device, "vkFreeMemory", &d->vkFreeMemory) &&
      load_device_proc(get_device_proc, device, "vkBindBufferMemory", &d->vkBindBufferMemory) &&
      load_device_proc(get_device_proc, device, "vkGetMemoryFdKHR", &d->vkGetMemoryFdKHR) &&
      load_device_proc(get_device_proc, device, "vkCreateSemaphore", &d->vkCreateSemaphore) &&
      load_device_proc(get_device_proc, device, "vkDestroySemaphore", &d->vkDestroySemaphore);
  if (d->vkDestroyDevice == nullptr) {
    // Without it the device cannot be destroyed; leak it rather than call through null.
    d->device = VK_NULL_HANDLE;
  }
  if (!loaded) {
    *why = "Vulkan device " + d->name + " lacks a device function of Vulkan 1.1 or " +
           VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME;
    return nullptr;
  }
  if (d->semaphores)
    d->semaphores =
        load_device_proc(get_device_proc, device, "vkGetSemaphoreFdKHR", &d->vkGetSemaphoreFdKHR);
  return d;
}

}  // namespace

// ---- The exporter -------------------------------------------------------------------------------

std::unique_ptr<VulkanExporter> VulkanExporter::try_create(const Uuid& device_uuid,
                                                           std::string* reason) {
  std::string why;
  std::shared_ptr<Device> device = open_device(device_uuid, &why);
  if (!device) {
    if (reason != nullptr) *reason = why;
    return nullptr;
  }
  return std::unique_ptr<VulkanExporter>(new VulkanExporter(std::move(device)));
}

VulkanExporter::~VulkanExporter() = default;

std::string VulkanExporter::device_name() const {
  return device_->name;
}

Uuid VulkanExporter::device_uuid() const {
  return device_->device_uuid;
}

Uuid VulkanExporter::driver_uuid() const {
  return device_->driver_uuid;
}

bool VulkanExporter::has_semaphores() const {
  return device_->semaphores;
}

// ---- Memory -------------------------------------------------------------------------------------

struct VulkanExporter::Memory::Handles {
  std::shared_ptr<Device> device;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;

  Handles() = default;
  Handles(const Handles&) = delete;
  Handles& operator=(const Handles&) = delete;
  ~Handles() {
    // The buffer goes before the memory bound to it.
    if (buffer != VK_NULL_HANDLE) device->vkDestroyBuffer(device->device, buffer, nullptr);
    if (memory != VK_NULL_HANDLE) device->vkFreeMemory(device->device, memory, nullptr);
  }
};

VulkanExporter::Memory::Memory(std::unique_ptr<Handles> handles) : handles_(std::move(handles)) {}

VulkanExporter::Memory::~Memory() = default;

int VulkanExporter::Memory::export_fd() const {
  const Device& d = *handles_->device;
  VkMemoryGetFdInfoKHR info{};
  info.sType = VK_STRUCTURE_TYPE_MEMORY_GET_FD_INFO_KHR;
  info.memory = handles_->memory;
  info.handleType = kMemoryHandle;
  int fd = -1;
  VkResult result = d.vkGetMemoryFdKHR(d.device, &info, &fd);
  if (result != VK_SUCCESS || fd < 0)
    throw RuntimeError("vkGetMemoryFdKHR (" + std::to_string(size_) + " bytes on " + d.name +
                       ") failed: " + describe(result));
  return fd;
}

std::unique_ptr<VulkanExporter::Memory> VulkanExporter::allocate(uint64_t bytes) {
  const Device& d = *device_;
  auto fail = [&](const char* call, VkResult result) {
    return RuntimeError(std::string(call) + " failed for " + std::to_string(bytes) +
                        " bytes of exportable memory on " + d.name + ": " + describe(result));
  };
  if (bytes == 0) throw RuntimeError("exportable Vulkan memory of 0 bytes asked for");
  auto handles = std::make_unique<Memory::Handles>();
  handles->device = device_;

  VkExternalMemoryBufferCreateInfo external{};
  external.sType = VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO;
  external.handleTypes = kMemoryHandle;
  VkBufferCreateInfo buffer_info{};
  buffer_info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  buffer_info.pNext = &external;
  buffer_info.size = bytes + kImportSlack;
  buffer_info.usage = kBufferUsage;
  buffer_info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkResult result = d.vkCreateBuffer(d.device, &buffer_info, nullptr, &handles->buffer);
  if (result != VK_SUCCESS) {
    handles->buffer = VK_NULL_HANDLE;
    throw fail("vkCreateBuffer", result);
  }

  VkMemoryDedicatedRequirements dedicated{};
  dedicated.sType = VK_STRUCTURE_TYPE_MEMORY_DEDICATED_REQUIREMENTS;
  VkMemoryRequirements2 requirements{};
  requirements.sType = VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2;
  requirements.pNext = &dedicated;
  VkBufferMemoryRequirementsInfo2 requirements_info{};
  requirements_info.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_REQUIREMENTS_INFO_2;
  requirements_info.buffer = handles->buffer;
  d.vkGetBufferMemoryRequirements2(d.device, &requirements_info, &requirements);
  const VkMemoryRequirements& needs = requirements.memoryRequirements;

  // A device-local type the buffer allows, else the first it allows.
  uint32_t type = UINT32_MAX;
  for (uint32_t i = 0; i < d.memory_properties.memoryTypeCount && type == UINT32_MAX; ++i) {
    if ((needs.memoryTypeBits & (1u << i)) != 0 &&
        (d.memory_properties.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) !=
            0)
      type = i;
  }
  for (uint32_t i = 0; i < d.memory_properties.memoryTypeCount && type == UINT32_MAX; ++i) {
    if ((needs.memoryTypeBits & (1u << i)) != 0) type = i;
  }
  if (type == UINT32_MAX)
    throw RuntimeError("no Vulkan memory type on " + d.name + " for an exportable buffer of " +
                       std::to_string(bytes) + " bytes (memoryTypeBits " +
                       std::to_string(needs.memoryTypeBits) + ")");

  bool use_dedicated = d.dedicated_only || dedicated.prefersDedicatedAllocation == VK_TRUE ||
                       dedicated.requiresDedicatedAllocation == VK_TRUE;
  VkMemoryDedicatedAllocateInfo dedicated_info{};
  dedicated_info.sType = VK_STRUCTURE_TYPE_MEMORY_DEDICATED_ALLOCATE_INFO;
  dedicated_info.buffer = handles->buffer;
  VkExportMemoryAllocateInfo export_info{};
  export_info.sType = VK_STRUCTURE_TYPE_EXPORT_MEMORY_ALLOCATE_INFO;
  export_info.pNext = use_dedicated ? &dedicated_info : nullptr;
  export_info.handleTypes = kMemoryHandle;
  VkMemoryAllocateInfo allocate_info{};
  allocate_info.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  allocate_info.pNext = &export_info;
  allocate_info.allocationSize = needs.size;
  allocate_info.memoryTypeIndex = type;
  result = d.vkAllocateMemory(d.device, &allocate_info, nullptr, &handles->memory);
  if (result != VK_SUCCESS) {
    handles->memory = VK_NULL_HANDLE;
    throw fail("vkAllocateMemory", result);
  }
  result = d.vkBindBufferMemory(d.device, handles->buffer, handles->memory, 0);
  if (result != VK_SUCCESS) throw fail("vkBindBufferMemory", result);

  std::unique_ptr<Memory> memory(new Memory(std::move(handles)));
  memory->size_ = needs.size;
  memory->dedicated_ = use_dedicated;
  return memory;
}

// ---- Semaphores ---------------------------------------------------------------------------------

struct VulkanExporter::Semaphore::Handles {
  std::shared_ptr<Device> device;
  VkSemaphore semaphore = VK_NULL_HANDLE;

  Handles() = default;
  Handles(const Handles&) = delete;
  Handles& operator=(const Handles&) = delete;
  ~Handles() {
    if (semaphore != VK_NULL_HANDLE) device->vkDestroySemaphore(device->device, semaphore, nullptr);
  }
};

VulkanExporter::Semaphore::Semaphore(std::unique_ptr<Handles> handles)
    : handles_(std::move(handles)) {}

VulkanExporter::Semaphore::~Semaphore() = default;

int VulkanExporter::Semaphore::export_fd() const {
  const Device& d = *handles_->device;
  VkSemaphoreGetFdInfoKHR info{};
  info.sType = VK_STRUCTURE_TYPE_SEMAPHORE_GET_FD_INFO_KHR;
  info.semaphore = handles_->semaphore;
  info.handleType = kSemaphoreHandle;
  int fd = -1;
  VkResult result = d.vkGetSemaphoreFdKHR(d.device, &info, &fd);
  if (result != VK_SUCCESS || fd < 0)
    throw RuntimeError("vkGetSemaphoreFdKHR on " + d.name + " failed: " + describe(result));
  return fd;
}

std::unique_ptr<VulkanExporter::Semaphore> VulkanExporter::create_semaphore() {
  const Device& d = *device_;
  if (!d.semaphores)
    throw RuntimeError("Vulkan device " + d.name + " cannot export semaphores as opaque fds (" +
                       VK_KHR_EXTERNAL_SEMAPHORE_FD_EXTENSION_NAME + ")");
  auto handles = std::make_unique<Semaphore::Handles>();
  handles->device = device_;
  VkExportSemaphoreCreateInfo export_info{};
  export_info.sType = VK_STRUCTURE_TYPE_EXPORT_SEMAPHORE_CREATE_INFO;
  export_info.handleTypes = kSemaphoreHandle;
  VkSemaphoreCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
  info.pNext = &export_info;
  VkResult result = d.vkCreateSemaphore(d.device, &info, nullptr, &handles->semaphore);
  if (result != VK_SUCCESS) {
    handles->semaphore = VK_NULL_HANDLE;
    throw RuntimeError("vkCreateSemaphore (exportable) on " + d.name +
                       " failed: " + describe(result));
  }
  return std::unique_ptr<Semaphore>(new Semaphore(std::move(handles)));
}

}  // namespace caustics::interop
