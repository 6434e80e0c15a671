#include "cl/device.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "cl/clhpp.h"
#include "core/error.h"

namespace caustics::cl {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool contains(const std::string& text, const std::string& needle) {
  return lower(text).find(lower(needle)) != std::string::npos;
}

bool is_index(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

bool matches(const std::string& pattern, unsigned index, const std::string& name,
             const std::string& other_name) {
  if (pattern.empty()) return true;
  if (is_index(pattern)) return std::to_string(index) == pattern;
  return contains(name, pattern) || contains(other_name, pattern);
}

// Drivers pad some strings with spaces or end them with NULs.
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s.substr(std::min(s.find_first_not_of(' '), s.size()));
}

std::string type_name(cl_device_type type) {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "custom";
}

DeviceInfo describe(const ocl::Platform& platform, unsigned platform_index,
                    const ocl::Device& device, unsigned device_index) {
  DeviceInfo info;
  info.platform_index = platform_index;
  info.device_index = device_index;
  info.platform_name = trimmed(platform.getInfo<CL_PLATFORM_NAME>());
  info.platform_vendor = trimmed(platform.getInfo<CL_PLATFORM_VENDOR>());
  info.platform_version = trimmed(platform.getInfo<CL_PLATFORM_VERSION>());
  info.device_name = trimmed(device.getInfo<CL_DEVICE_NAME>());
  info.device_version = trimmed(device.getInfo<CL_DEVICE_VERSION>());
  info.driver_version = trimmed(device.getInfo<CL_DRIVER_VERSION>());
  info.type = type_name(device.getInfo<CL_DEVICE_TYPE>());
  info.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
  info.max_allocation = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
  info.local_memory = device.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
  info.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
  info.correctly_rounded_divide =
      (device.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>() & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) != 0;
  std::istringstream extensions(device.getInfo<CL_DEVICE_EXTENSIONS>());
  for (std::string e; extensions >> e;) info.extensions.push_back(e);
  if (info.has_extension("cl_khr_device_uuid")) {
    cl_uchar uuid[CL_UUID_SIZE_KHR] = {};
    if (clGetDeviceInfo(device(), CL_DEVICE_UUID_KHR, sizeof uuid, uuid, nullptr) == CL_SUCCESS)
      info.uuid.assign(uuid, uuid + CL_UUID_SIZE_KHR);
  }
  return info;
}

}  // namespace

bool DeviceInfo::has_extension(std::string_view name) const {
  return std::find(extensions.begin(), extensions.end(), name) != extensions.end();
}

std::string DeviceInfo::summary() const {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string s = "[";
  s += std::to_string(platform_index);
  s += '.';
  s += std::to_string(device_index);
  s += "] " + device_name + " (" + type + ") on " + platform_name + ", " + device_version;
  return s;
}

std::vector<DeviceInfo> list_devices() {
  // The C call, not ocl::Platform::get: the loader's "no platform" is an answer, not a failure.
  cl_uint count = 0;
  cl_int status = clGetPlatformIDs(0, nullptr, &count);
  if (status == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (status == CL_SUCCESS && count == 0))
    return {};
  if (status != CL_SUCCESS) throw RuntimeError("OpenCL: clGetPlatformIDs: " + error_name(status));
  std::vector<DeviceInfo> devices;
  try {
    std::vector<ocl::Platform> platforms;
    ocl::Platform::get(&platforms);
    for (unsigned p = 0; p < platforms.size(); ++p) {
      std::vector<ocl::Device> platform_devices;
      // A platform without devices answers CL_DEVICE_NOT_FOUND: it just adds none.
      if (platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &platform_devices) != CL_SUCCESS) continue;
      for (unsigned d = 0; d < platform_devices.size(); ++d)
        devices.push_back(describe(platforms[p], p, platform_devices[d], d));
    }
  } catch (const ocl::Error& e) {
    if (e.err() == CL_DEVICE_NOT_FOUND) return devices;
    throw_runtime_error(e, "listing the platforms and devices");
  }
  return devices;
}

std::string describe_devices(const std::vector<DeviceInfo>& devices, const std::string& separator) {
  std::string s;
  for (const DeviceInfo& d : devices) s += (s.empty() ? "" : separator) + d.summary();
  return s;
}

DeviceInfo select_device(const std::vector<DeviceInfo>& devices, const DeviceSelector& selector) {
  if (devices.empty())
    throw RuntimeError(
        "OpenCL: no platform found: the ICD loader lists no driver (/etc/OpenCL/vendors); "
        "install one, such as pocl-opencl-icd for the CPU");
  std::vector<const DeviceInfo*> matching;
  for (const DeviceInfo& d : devices) {
    if (matches(selector.platform, d.platform_index, d.platform_name, d.platform_vendor) &&
        matches(selector.device, d.device_index, d.device_name, d.device_name))
      matching.push_back(&d);
  }
  if (matching.empty()) {
    std::string wanted;
    if (!selector.platform.empty()) wanted += "platform \"" + selector.platform + "\"";
    if (!selector.device.empty())
      wanted += (wanted.empty() ? "" : ", ") + std::string("device \"") + selector.device + "\"";
    throw InputError("OpenCL: no device matches " + wanted +
                     " (give an index or a part of the "
                     "platform's or device's name); the devices: " +
                     describe_devices(devices, "; "));
  }
  auto gpu = std::find_if(matching.begin(), matching.end(),
                          [](const DeviceInfo* d) { return d->is_gpu(); });
  return **(gpu != matching.end() ? gpu : matching.begin());
}

}  // namespace caustics::cl
