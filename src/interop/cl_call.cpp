#include "interop/cl_call.h"

#include <vector>

#include "cl/clhpp.h"
#include "core/error.h"

namespace caustics::interop::detail {

std::string cl_error_name(cl_int err) {
  return cl::error_name(err);
}

void check_cl(cl_int err, const char* call) {
  if (err != CL_SUCCESS)
    throw RuntimeError(std::string("OpenCL: ") + call + ": " + cl::error_name(err));
}

cl_platform_id platform_of(const cl::DeviceInfo& device) {
  cl_uint count = 0;
  check_cl(clGetPlatformIDs(0, nullptr, &count), "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(count);
  check_cl(clGetPlatformIDs(count, platforms.data(), nullptr), "clGetPlatformIDs");
  if (device.platform_index >= count)
    throw RuntimeError("OpenCL: platform " + std::to_string(device.platform_index) + " is gone");
  return platforms[device.platform_index];
}

cl_device_id device_of(const cl::DeviceInfo& device) {
  cl_platform_id platform = platform_of(device);
  cl_uint count = 0;
  check_cl(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 0, nullptr, &count), "clGetDeviceIDs");
  std::vector<cl_device_id> devices(count);
  check_cl(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, count, devices.data(), nullptr),
           "clGetDeviceIDs");
  if (device.device_index >= count)
    throw RuntimeError("OpenCL: device " + device.summary() + " is gone");
  return devices[device.device_index];
}

}  // namespace caustics::interop::detail
