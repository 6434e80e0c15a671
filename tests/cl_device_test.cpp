// Choosing an OpenCL device by option (on made-up device lists, so it runs without OpenCL), and
// the kernel program's assembly from the embedded sources.
#include <gtest/gtest.h>

#include "cl/device.h"
#include "cl/engine.h"
#include "cl/program.h"
#include "cl_testing.h"
#include "core/error.h"

using namespace caustics;

namespace {

cl::DeviceInfo device(unsigned p, unsigned d, const std::string& platform, const std::string& name,
                      const std::string& type) {
  cl::DeviceInfo info;
  info.platform_index = p;
  info.device_index = d;
  info.platform_name = platform;
  info.platform_vendor = platform + " vendor";
  info.device_name = name;
  info.device_version = "OpenCL 3.0";
  info.type = type;
  return info;
}

// The GPU machine's list: PoCL's CPU device first, NVIDIA's GPU second.
const std::vector<cl::DeviceInfo> kMachine = {
    device(0, 0, "Portable Computing Language", "pthread-skylake", "CPU"),
    device(1, 0, "NVIDIA CUDA", "NVIDIA H200", "GPU")};

std::string selected(const std::string& platform, const std::string& name) {
  cl::DeviceInfo d = cl::select_device(kMachine, {platform, name});
  return std::to_string(d.platform_index) + "." + std::to_string(d.device_index);
}

}  // namespace

TEST(ClDevice, DefaultIsTheFirstGpuElseTheFirstDevice) {
  EXPECT_EQ(selected("", ""), "1.0");
  EXPECT_EQ(cl::select_device({kMachine[0]}, {}).device_name, "pthread-skylake");
}

TEST(ClDevice, ByIndexOrByPartOfTheName) {
  EXPECT_EQ(selected("0", ""), "0.0");
  EXPECT_EQ(selected("portable", ""), "0.0");
  EXPECT_EQ(selected("", "pthread"), "0.0");
  EXPECT_EQ(selected("nvidia", "h200"), "1.0");
  EXPECT_EQ(selected("CUDA vendor", "0"), "1.0");  // the vendor's name matches too
}

TEST(ClDevice, NoMatchIsAnInputErrorListingTheDevices) {
  try {
    cl::select_device(kMachine, {"amd", ""});
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("platform \"amd\""), std::string::npos) << what;
    EXPECT_NE(what.find("[0.0] pthread-skylake (CPU) on Portable Computing Language"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("[1.0] NVIDIA H200 (GPU) on NVIDIA CUDA"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line, as the error policy asks";
  }
  EXPECT_THROW(cl::select_device(kMachine, {"", "2"}), InputError);
}

TEST(ClDevice, NoPlatformIsARuntimeError) {
  try {
    cl::select_device({}, {});
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("no platform"), std::string::npos) << e.what();
  }
}

TEST(ClDevice, EngineWithAnUnknownDeviceIsAnInputError) {
  CAUSTICS_CL_SKIP_WITHOUT_PLATFORM();
  cl::EngineOptions options;
  options.device.device = "no such device anywhere";
  EXPECT_THROW(cl::Engine{options}, InputError);
}

TEST(ClProgram, SharedVoxelHeaderIsSplicedWithLineDirectives) {
  std::string source = cl::program_source();
  EXPECT_NE(source.find("INLINE uint photon_voxel_key("), std::string::npos);
  EXPECT_NE(source.find("#line 1 \"shared/voxel.h\""), std::string::npos);
  EXPECT_NE(source.find("#line 1 \"cl/kernels/radix.cl\""), std::string::npos);
  EXPECT_EQ(source.find("#include"), std::string::npos);
  // common.cl once, however many kernel files include it.
  size_t first = source.find("#line 1 \"cl/kernels/common.cl\"");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(source.find("#line 1 \"cl/kernels/common.cl\"", first + 1), std::string::npos);
}
