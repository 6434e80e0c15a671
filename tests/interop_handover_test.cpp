// The GL-OpenCL handover (src/interop): passes 1 and 4 in GL, passes 2 and 3 by the OpenCL
// engine, on every path this machine offers (the staged copy everywhere; external memory where
// GL, OpenCL and Vulkan share a device, as on the NVIDIA machine; cl_khr_gl_sharing where
// offered). Each path must give exactly what the GL engine gives: the OpenCL map and voxel array
// are the CPU reference's, byte for byte, and so is the GL counting sort's up to the order of
// photons inside a voxel, which a sum in another order could change in the last bit; the images
// are compared against the GL engine's radix sort, which is stable, so they must be equal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "cl_testing.h"
#include "core/error.h"
#include "core/scene.h"
#include "cpu/pipeline.h"
#include "gl/backend.h"
#include "gl_testing.h"
#include "interop/handover.h"

namespace caustics::interop {
namespace {

cl::DeviceSelector test_device() {
  cl::DeviceSelector d;
  if (const char* p = std::getenv("CAUSTICS_CL_PLATFORM")) d.platform = p;
  if (const char* v = std::getenv("CAUSTICS_CL_DEVICE")) d.device = v;
  return d;
}

class InteropTest : public gl::testing::GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    if (HasFatalFailure() || IsSkipped()) return;
    CAUSTICS_CL_SKIP_WITHOUT_PLATFORM();
  }

  static Scene scene(uint grid = 64) {
    Scene s = load_scene("metaballs");
    set_photon_grid(s, grid, grid);
    return s;
  }
  static RenderSettings settings(const Scene& scene) {
    RenderSettings s = default_settings(scene);
    s.image_width = 64;
    s.image_height = 36;
    s.gather = GATHER_VOXEL;
    return s;
  }
  // The paths (and syncs) this machine can run, each as builder options.
  static std::vector<BuilderOptions> runnable() {
    BuilderOptions base;
    base.device = test_device();
    const std::vector<PathSupport> paths =
        probe_paths(cl::select_device(cl::list_devices(), base.device));
    for (const PathSupport& p : paths)
      std::printf("handover %s: %s%s\n", name_of(p.path),
                  p.available ? "" : "not here: ", p.reason.c_str());
    return runnable_options(base, paths);
  }
};

TEST_F(InteropTest, StagedIsAlwaysAvailableAndTheOthersSayWhyNot) {
  const cl::DeviceInfo device = cl::select_device(cl::list_devices(), test_device());
  std::vector<PathSupport> paths = probe_paths(device);
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(paths[0].path, HandoverPath::gl_sharing);
  EXPECT_EQ(paths[1].path, HandoverPath::external_memory);
  EXPECT_EQ(paths[2].path, HandoverPath::staged);
  EXPECT_TRUE(paths[2].available);
  for (const PathSupport& p : paths) EXPECT_FALSE(p.reason.empty()) << name_of(p.path);
  if (!device.has_extension("cl_khr_gl_sharing")) {
    EXPECT_FALSE(paths[0].available);
    EXPECT_NE(paths[0].reason.find("cl_khr_gl_sharing"), std::string::npos) << paths[0].reason;
  }
  if (!device.has_extension("cl_khr_external_memory_opaque_fd")) {
    EXPECT_FALSE(paths[1].available);
    EXPECT_NE(paths[1].reason.find("cl_khr_external_memory_opaque_fd"), std::string::npos);
  }
}

TEST_F(InteropTest, EveryPathAndSortGivesTheGlEnginesFrame) {
  Scene s = scene();
  RenderSettings rs = settings(s);
  gl::Renderer renderer(s, rs);
  // The reference: the GL engine's stable radix sort, and the CPU reference's map and voxels.
  FrameResult want = renderer.render_frame({.sort = SortMethod::radix});
  const std::vector<Photon> traced = renderer.read_traced_photons();
  // The grid pass 1's photons gave this frame (GRID_PHOTONS): every path sorts over it.
  const cpu::SortedMap cpu_map = cpu::sort_by_voxel(traced, want.grid, 2);
  const cpu::VoxelArray cpu_voxels = cpu::build_voxel_array(cpu_map.keys, want.grid.cell_count(), 2);
  ASSERT_GT(want.gathered, 100u);

  for (const BuilderOptions& base : runnable()) {
    for (SortMethod kind : names::sorts.values()) {
      BuilderOptions o = base;
      o.sort = kind;
      std::unique_ptr<OpenClBuilder> builder = make_opencl_builder(renderer, o);
      const std::string what = builder->describe();
      EXPECT_EQ(builder->path(), o.path) << what;
      EXPECT_EQ(builder->sort(), kind) << what;
      // Two frames: the second reuses the shared buffers and the OpenCL scratch.
      for (int frame = 0; frame < 2; ++frame) {
        FrameResult got = renderer.render_frame({.external = builder.get()});
        EXPECT_EQ(got.emitted, want.emitted) << what;
        EXPECT_EQ(got.stored, want.stored) << what;
        EXPECT_EQ(got.gathered, want.gathered) << what;
        EXPECT_GT(got.sort_ms, 0.0) << what;
        ASSERT_EQ(got.image.pixels.size(), want.image.pixels.size());
        EXPECT_EQ(0, std::memcmp(got.image.pixels.data(), want.image.pixels.data(),
                                 want.image.pixels.size() * sizeof(vec3)))
            << what << ", frame " << frame;
      }
      const std::vector<Photon> map = renderer.read_gather_map();
      ASSERT_EQ(map.size(), cpu_map.photons.size());
      EXPECT_EQ(0, std::memcmp(map.data(), cpu_map.photons.data(), map.size() * sizeof(Photon)))
          << what;
      const std::vector<VoxelRange> voxels = renderer.read_voxels();
      ASSERT_EQ(voxels.size(), want.grid.cell_count());
      EXPECT_EQ(0,
                std::memcmp(voxels.data(), cpu_voxels.data(), voxels.size() * sizeof(VoxelRange)))
          << what;
      const cl::StageTimes t = builder->last_times();
      EXPECT_GT(t.build_ms(), 0.0) << what;
    }
  }
}

TEST_F(InteropTest, AutoTakesTheFirstPathThatRuns) {
  Scene s = scene(16);
  gl::Renderer renderer(s, settings(s));
  BuilderOptions o;
  o.device = test_device();
  std::unique_ptr<OpenClBuilder> builder = make_opencl_builder(renderer, o);
  const cl::DeviceInfo device = cl::select_device(cl::list_devices(), o.device);
  for (const PathSupport& p : probe_paths(device)) {
    if (!p.available) continue;
    EXPECT_EQ(builder->path(), p.path) << p.reason;
    break;
  }
  EXPECT_NE(builder->describe().find(name_of(builder->path())), std::string::npos);
}

TEST_F(InteropTest, APathThatCannotRunIsAnInputErrorSayingWhy) {
  Scene s = scene(16);
  gl::Renderer renderer(s, settings(s));
  const cl::DeviceInfo device = cl::select_device(cl::list_devices(), test_device());
  for (const PathSupport& p : probe_paths(device)) {
    if (p.available) continue;
    BuilderOptions o;
    o.device = test_device();
    o.path = p.path;
    try {
      make_opencl_builder(renderer, o);
      ADD_FAILURE() << name_of(p.path) << " was made though " << p.reason;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.reason), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(name_of(p.path)), std::string::npos) << e.what();
    }
  }
}

TEST_F(InteropTest, TheExternalBuildMakesOnlyTheVoxelMap) {
  Scene s = scene(16);
  gl::Renderer renderer(s, settings(s));
  BuilderOptions o;
  o.device = test_device();
  o.path = HandoverPath::staged;
  std::unique_ptr<OpenClBuilder> builder = make_opencl_builder(renderer, o);
  EXPECT_THROW(renderer.render_frame({.gather = GATHER_BRUTE, .external = builder.get()}),
               InputError);
  EXPECT_THROW(renderer.render_frame({.raster = true, .external = builder.get()}), InputError);
  // The renderer is still usable after the refusals.
  EXPECT_GT(renderer.render_frame({.external = builder.get()}).gathered, 0u);
}

// The bench's and the tests' variants from a probe: every available path, external memory once
// per sync it offers, a path or sync that was asked for and cannot run refused with the reason.
TEST(InteropNames, RunnableOptionsFollowTheProbe) {
  std::vector<PathSupport> paths(3);
  paths[0] = {HandoverPath::gl_sharing, false, false, "no cl_khr_gl_sharing"};
  paths[1] = {HandoverPath::external_memory, true, true, "Vulkan"};
  paths[2] = {HandoverPath::staged, true, false, "host"};
  BuilderOptions base;
  base.sort = SortMethod::radix;
  std::vector<BuilderOptions> all = runnable_options(base, paths);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].path, HandoverPath::external_memory);
  EXPECT_EQ(all[0].sync, HandoverSync::finish);
  EXPECT_EQ(all[1].path, HandoverPath::external_memory);
  EXPECT_EQ(all[1].sync, HandoverSync::semaphores);
  EXPECT_EQ(all[2].path, HandoverPath::staged);
  for (const BuilderOptions& o : all) EXPECT_EQ(o.sort, SortMethod::radix);

  base.sync = HandoverSync::finish;
  EXPECT_EQ(runnable_options(base, paths).size(), 2u);
  base.sync = HandoverSync::automatic;
  base.path = HandoverPath::staged;
  ASSERT_EQ(runnable_options(base, paths).size(), 1u);
  base.path = HandoverPath::gl_sharing;
  try {
    runnable_options(base, paths);
    ADD_FAILURE() << "gl_sharing was offered";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no cl_khr_gl_sharing"), std::string::npos) << e.what();
  }
  paths[1].semaphores = false;
  base.path = HandoverPath::external_memory;
  base.sync = HandoverSync::semaphores;
  EXPECT_THROW(runnable_options(base, paths), InputError);
  base.sync = HandoverSync::automatic;
  EXPECT_EQ(runnable_options(base, paths).size(), 1u);
}

}  // namespace
}  // namespace caustics::interop
