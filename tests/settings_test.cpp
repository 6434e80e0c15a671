// Tests of the render settings' checks (src/core/settings.cpp, checks.cpp): the voxel grid's
// limit, the memory a frame needs against what there is, the number checks the scene format and
// the options share.
#include "core/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>

#include "core/scene.h"

#include "core/checks.h"
#include "core/error.h"

using namespace caustics;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      ::setenv(name_, old_.c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace

TEST(VoxelGridLimit, ACountBeyond2To64IsReportedNotWrapped) {
  // 2e4 units at eps 1e-9: 2e13 cells a side, 8e39 in all. uint64_t(8e39) is undefined (UBSan's
  // float-cast-overflow); it printed "= 0 cells".
  Scene scene = load_scene("metaballs");
  scene.bounds_min = vec3(-1e4f);
  scene.bounds_max = vec3(1e4f);
  std::string msg = error_of([&] { make_voxel_grid(scene, 1e-9f, 256u * 256u * 256u); });
  EXPECT_NE(msg.find("20040000566770 x 20040000566770 x 20040000566770 = 8.05e+39 cells exceeds the limit of 16777216"), std::string::npos) << msg;
  // Below 2^64 the count is exact.
  msg = error_of([&] { make_voxel_grid(scene, 1.0f, 1000u); });
  EXPECT_NE(msg.find("20040 x 20040 x 20040 = 8048096064000 cells"), std::string::npos) << msg;
}

TEST(FrameMemory, EstimateFromTheSettings) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 100u, 50u);
  RenderSettings s = default_settings(scene);
  s.image_width = 300u;
  s.image_height = 200u;
  VoxelGrid grid = make_voxel_grid(scene, s.eps, s.max_voxels);
  // Over the photons the frame's grid may take the whole limit; over the bounds, the bounds'.
  EXPECT_EQ(frame_memory(scene, s, grid, true).voxels, s.max_voxels * 8u);
  s.grid = GRID_BOUNDS;
  MemoryEstimate cpu = frame_memory(scene, s, grid, true);
  EXPECT_EQ(cpu.photons, 5000u * 88u);
  EXPECT_EQ(cpu.voxels, grid.cell_count() * 8u);
  EXPECT_EQ(cpu.image, 60000u * 19u);
  s.gather = GATHER_BRUTE;  // no voxel array
  EXPECT_EQ(frame_memory(scene, s, grid, true).voxels, 0u);
  MemoryEstimate gl = frame_memory(scene, s, grid, false);  // only the host's image
  EXPECT_EQ(gl.photons + gl.voxels, 0u);
  EXPECT_EQ(gl.image, 60000u * 35u);
}

TEST(FrameMemory, RefusedWithTheNumbersWhereItDoesNotFit) {
  Scene scene = load_scene("metaballs");
  RenderSettings s = default_settings(scene);
  s.image_width = s.image_height = 16384u;  // 4.8 GiB of image and PNG on the CPU
  VoxelGrid grid = make_voxel_grid(scene, s.eps, s.max_voxels);
  {
    ScopedEnv limit("CAUSTICS_MAX_MEMORY", "2G");
    EXPECT_EQ(available_memory(), uint64_t(2) << 30);
    std::string msg = error_of([&] { check_frame_memory(scene, s, grid, true); });
    EXPECT_NE(msg.find("the frame needs about 4.9 GiB of memory"), std::string::npos) << msg;
    EXPECT_NE(msg.find("image 4.8 GiB for 16384 x 16384"), std::string::npos) << msg;
    EXPECT_NE(msg.find("but 2.0 GiB are available"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    s.image_width = s.image_height = 1024u;
    EXPECT_NO_THROW(check_frame_memory(scene, s, grid, true));
  }
  {
    ScopedEnv limit("CAUSTICS_MAX_MEMORY", "512M");
    EXPECT_EQ(available_memory(), uint64_t(512) << 20);
  }
  for (const char* bad : {"lots", "4T", "-1", "99999999999999999999G"}) {
    ScopedEnv limit("CAUSTICS_MAX_MEMORY", bad);
    EXPECT_NE(error_of([] { available_memory(); }).find("CAUSTICS_MAX_MEMORY must be a size"),
              std::string::npos)
        << bad;
  }
  // Without the variable, what the machine says: some memory, on Linux.
  ScopedEnv none("CAUSTICS_MAX_MEMORY", "");
  EXPECT_GT(available_memory(), uint64_t(1) << 20);
}

TEST(NumberChecks, TheWordsOfBothTheSceneFormatAndTheOptions) {
  EXPECT_EQ(positive_complaint(0.04, "0.04"), "");
  EXPECT_EQ(positive_complaint(-1.0, "-1"), "must be > 0 (got -1)");
  EXPECT_EQ(positive_complaint(std::nan(""), "nan"), "must be > 0 (got nan)");
  EXPECT_EQ(positive_complaint(1e39, "1e39"), "number out of range (got 1e39)");
  EXPECT_EQ(positive_complaint(1e-50, "1e-50"), "number out of range (got 1e-50, 0 as a float)");
  EXPECT_EQ(float_complaint(-1e39, "-1e39"), "number out of range (got -1e39)");
  EXPECT_EQ(float_complaint(-3e38, "-3e38"), "");
  EXPECT_EQ(range_complaint(0, 1, 16, "0"), "must be in 1..16 (got 0)");
  EXPECT_EQ(range_complaint(16, 1, 16, "16"), "");
  double v = 0.0;
  std::string complaint;
  EXPECT_TRUE(parse_number("1e-3", v, complaint));
  EXPECT_EQ(v, 1e-3);
  EXPECT_FALSE(parse_number("1e-3x", v, complaint));
  EXPECT_EQ(complaint, "expected a number (got '1e-3x')");
  EXPECT_FALSE(parse_number("", v, complaint));
}
