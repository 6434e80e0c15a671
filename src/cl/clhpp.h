// The one include of the Khronos C++ bindings (CL/opencl.hpp), at the API level the engine is
// written for, and the translation of their exceptions into the project's errors.
//
// Everything the engine calls is OpenCL 1.2, which both PoCL's CPU device (CI) and NVIDIA's
// driver (the GPU machine) offer. The bindings could target 3.0 with a run-time fallback to 1.2,
// but the packaged opencl-clhpp (2023.02) does not compile with CL_HPP_TARGET_OPENCL_VERSION 300
// and CL_HPP_MINIMUM_OPENCL_VERSION 120 (its run-time version check is compiled out), so both are
// 120. Include only from .cpp files: the engine's headers keep OpenCL out of their users.
#pragma once

#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>
#include <string>

namespace caustics::cl {

namespace ocl = ::cl;  // the bindings; `cl` alone names this namespace

// "CL_OUT_OF_RESOURCES (-5)".
std::string error_name(cl_int code);

// A RuntimeError saying what failed: "OpenCL: <what>: clEnqueueNDRangeKernel: CL_... (-5)".
[[noreturn]] void throw_runtime_error(const ocl::Error& error, const std::string& what);

}  // namespace caustics::cl
