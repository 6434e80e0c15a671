// Test support for the OpenCL tests (tests/cl_*_test.cpp): one engine per test process (building
// the program is the slow part, LLVM on PoCL), on the device CAUSTICS_CL_PLATFORM and
// CAUSTICS_CL_DEVICE select (DeviceSelector syntax; empty: the engine's default). Where no OpenCL
// platform exists the tests skip, saying why, unless CAUSTICS_REQUIRE_OPENCL or CI is set (CI
// installs PoCL, so there a missing platform is a failure, not a skip).
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "cl/engine.h"

namespace caustics::cl::testing {

inline bool opencl_required() {
  return std::getenv("CAUSTICS_REQUIRE_OPENCL") != nullptr || std::getenv("CI") != nullptr;
}

// Skips the test (or fails it, where OpenCL is required) when no platform is installed.
#define CAUSTICS_CL_SKIP_WITHOUT_PLATFORM()                                              \
  do {                                                                                   \
    if (::caustics::cl::list_devices().empty()) {                                        \
      const char* why = "no OpenCL platform installed (the ICD loader lists no driver)"; \
      if (::caustics::cl::testing::opencl_required()) FAIL() << why;                     \
      GTEST_SKIP() << why;                                                               \
    }                                                                                    \
  } while (0)

// The shared engine, made on first use; null where there is no platform. A failure to make one
// where a platform exists (a build error, say) is thrown: a test failure, not a skip.
inline Engine* shared_engine() {
  static std::unique_ptr<Engine> engine = []() -> std::unique_ptr<Engine> {
    if (list_devices().empty()) return nullptr;
    EngineOptions options;
    if (const char* p = std::getenv("CAUSTICS_CL_PLATFORM")) options.device.platform = p;
    if (const char* d = std::getenv("CAUSTICS_CL_DEVICE")) options.device.device = d;
    auto e = std::make_unique<Engine>(options);
    std::printf("OpenCL engine on %s\n", e->device().summary().c_str());
    return e;
  }();
  return engine.get();
}

}  // namespace caustics::cl::testing
