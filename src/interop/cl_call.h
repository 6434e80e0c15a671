// The OpenCL C calls of src/interop: error checks, the platform and device behind a DeviceInfo,
// and the extension entry points, looked up per platform.
#pragma once

#include <CL/cl.h>
#include <CL/cl_ext.h>

#include <string>

#include "cl/device.h"

namespace caustics::interop::detail {

// "CL_INVALID_VALUE (-30)".
std::string cl_error_name(cl_int err);
// RuntimeError "OpenCL: <call>: CL_... (-n)" unless err is CL_SUCCESS.
void check_cl(cl_int err, const char* call);

cl_platform_id platform_of(const cl::DeviceInfo& device);
cl_device_id device_of(const cl::DeviceInfo& device);

// An extension function of `platform` by name, cast to its type; null where it has none.
template <class Fn>
Fn extension_function(cl_platform_id platform, const char* name) {
  return reinterpret_cast<Fn>(clGetExtensionFunctionAddressForPlatform(platform, name));
}

}  // namespace caustics::interop::detail
