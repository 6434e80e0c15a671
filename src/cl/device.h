// OpenCL platforms and devices: what the ICD loader finds, and the choice of one by option.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace caustics::cl {

// One device of one platform, as the driver describes it.
struct DeviceInfo {
  unsigned platform_index = 0;  // in the loader's platform list
  unsigned device_index = 0;    // in that platform's device list
  std::string platform_name;    // "NVIDIA CUDA", "Portable Computing Language"
  std::string platform_vendor;
  std::string platform_version;  // "OpenCL 3.0 CUDA 12.8.97"
  std::string device_name;       // "NVIDIA H200"
  std::string device_version;    // "OpenCL 3.0 CUDA"
  std::string driver_version;
  std::string type;             // "GPU", "CPU", "accelerator", "custom"
  uint64_t global_memory = 0;   // bytes
  uint64_t max_allocation = 0;  // bytes of one buffer (CL_DEVICE_MAX_MEM_ALLOC_SIZE)
  uint64_t local_memory = 0;    // bytes per work group
  uint64_t max_work_group_size = 0;
  bool correctly_rounded_divide = false;  // -cl-fp32-correctly-rounded-divide-sqrt is offered
  std::vector<std::string> extensions;
  std::vector<uint8_t> uuid;  // CL_DEVICE_UUID_KHR, 16 bytes, where cl_khr_device_uuid is offered

  bool is_gpu() const { return type == "GPU"; }
  bool has_extension(std::string_view name) const;
  // "[0.1] NVIDIA H200 (GPU) on NVIDIA CUDA, OpenCL 3.0 CUDA": the indices select_device takes.
  std::string summary() const;
};

// Every device of every platform, in the loader's order; empty where no platform is installed
// (the loader then reports CL_PLATFORM_NOT_FOUND_KHR, which is not an error here). Throws
// RuntimeError where a driver fails otherwise.
std::vector<DeviceInfo> list_devices();

// The devices' summaries, joined by `separator`.
std::string describe_devices(const std::vector<DeviceInfo>& devices,
                             const std::string& separator = "\n");

// The device to run on. Each field is an index (all digits) or a case-insensitive substring: of
// the platform's name or vendor, of the device's name. Empty fields match everything. Among the
// devices that match, the first GPU is taken, else the first device.
struct DeviceSelector {
  std::string platform;
  std::string device;
};

// The device `selector` picks from `devices` (list_devices()). Throws RuntimeError when the list
// is empty (no OpenCL driver installed), InputError listing the devices (on one line, as the
// error policy asks) when none matches.
DeviceInfo select_device(const std::vector<DeviceInfo>& devices, const DeviceSelector& selector);

}  // namespace caustics::cl
