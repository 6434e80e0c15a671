// The OpenCL engine against the CPU reference: every sort gives cpu::sort_by_voxel's map exactly
// (keys, photon order, photon bytes) and cpu::build_voxel_array's voxel array, on hand-made maps
// and random ones. Runs on the device the engine picks (PoCL's CPU device in CI; set
// CAUSTICS_CL_PLATFORM / CAUSTICS_CL_DEVICE to choose), and skips, saying why, where no OpenCL
// platform is installed, but fails there when CI is set (tests/cl_testing.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "cl/engine.h"
#include "cl/program.h"
#include "cl_testing.h"
#include "core/error.h"
#include "core/scene.h"
#include "cpu/pipeline.h"
#include "shared/sampling.h"

using namespace caustics;

namespace {

Photon photon_at(vec3 p, bool valid, uint tag) {
  // The power tags each photon, so that the order of equal keys is checked, not only the keys.
  return Photon{p, valid ? PHOTON_VALID : 0u, vec3(float(tag), 1.0f, 2.0f), 0.0f};
}

// A grid of `dims` unit-ish cells with its min corner at `origin`.
VoxelGrid grid_of(vec3 origin, float eps, uvec3 dims) {
  VoxelGrid g;
  g.origin = origin;
  g.cell = eps;
  g.dims = dims;
  return g;
}

template <class T>
long first_difference(const T* a, const T* b, size_t count) {
  for (size_t i = 0; i < count; ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) return long(i);
  return -1;
}

class ClSort : public ::testing::TestWithParam<SortMethod> {
 protected:
  void SetUp() override {
    CAUSTICS_CL_SKIP_WITHOUT_PLATFORM();
    engine_ = cl::testing::shared_engine();
  }

  // The engine's result for `map`, checked against the CPU reference's.
  cl::SortResult expect_as_cpu(const std::vector<Photon>& map, const VoxelGrid& grid) {
    cpu::SortedMap want = cpu::sort_by_voxel(map, grid, 2);
    cpu::VoxelArray want_voxels = cpu::build_voxel_array(want.keys, grid.cell_count(), 2);
    cl::SortResult got = engine_->sort_and_build(map, grid, GetParam());
    EXPECT_EQ(got.valid_count, want.valid_count);
    EXPECT_EQ(got.photons.size(), map.size());
    EXPECT_EQ(got.keys.size(), map.size());
    EXPECT_EQ(got.voxels.size(), grid.cell_count());
    if (got.keys.size() == map.size() && got.photons.size() == map.size()) {
      long k = first_difference(got.keys.data(), want.keys.data(), map.size());
      EXPECT_EQ(k, -1) << "key " << k << ": " << got.keys[size_t(k)] << " vs CPU "
                       << want.keys[size_t(k)];
      long p = first_difference(got.photons.data(), want.photons.data(), map.size());
      EXPECT_EQ(p, -1) << "photon " << p << ": tag " << got.photons[size_t(p)].power.x << " vs CPU "
                       << want.photons[size_t(p)].power.x;
    }
    if (got.voxels.size() == grid.cell_count()) {
      long v = first_difference(got.voxels.data(), want_voxels.data(), got.voxels.size());
      EXPECT_EQ(v, -1) << "voxel " << v << ": [" << got.voxels[size_t(v)].begin << ", "
                       << got.voxels[size_t(v)].end << ") vs CPU [" << want_voxels[size_t(v)].begin
                       << ", " << want_voxels[size_t(v)].end << ")";
    }
    return got;
  }

  cl::Engine* engine_ = nullptr;
};

// Positions hashed from the index over [lo, hi)^3, a sixteenth invalid.
std::vector<Photon> random_map(uint count, vec3 lo, vec3 hi, uint seed) {
  std::vector<Photon> map;
  map.reserve(count);
  for (uint i = 0; i < count; ++i) {
    uint h = hash2_u32(i, seed);
    vec3 t(u01(h), u01(hash_u32(h ^ 0x9e3779b9u)), u01(hash_u32(h + 0x7f4a7c15u)));
    map.push_back(photon_at(lo + t * (hi - lo), (h & 15u) != 0u, i));
  }
  return map;
}

const VoxelGrid kSmallGrid = grid_of(vec3(-4.0f, 0.0f, -4.0f), 1.0f, uvec3(9u, 9u, 9u));

// The paper's scene traced by the CPU reference: a real map, caustics and all.
std::vector<Photon> traced_metaballs(uint grid_side, float eps, VoxelGrid* grid) {
  Scene scene = builtin_scene("metaballs");
  set_photon_grid(scene, grid_side, grid_side);
  RenderSettings settings = default_settings(scene);
  settings.eps = eps;
  *grid = make_voxel_grid(scene, eps, settings.max_voxels);
  FrameParams frame = make_frame_params(scene, settings, *grid);
  return cpu::trace_photons(cpu::scene_buffers(scene, frame), 0);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

TEST_P(ClSort, EmptyMap) {
  cl::SortResult r = expect_as_cpu({}, kSmallGrid);
  EXPECT_EQ(r.valid_count, 0u);
}

TEST_P(ClSort, AllInvalid) {
  std::vector<Photon> map;
  for (uint i = 0; i < 700; ++i) map.push_back(photon_at(vec3(0.5f), false, i));
  cl::SortResult r = expect_as_cpu(map, kSmallGrid);
  EXPECT_EQ(r.valid_count, 0u);
}

TEST_P(ClSort, HandMadeMapAsInThePipelineTest) {
  // Three voxels out of order, an invalid photon and one outside the grid.
  std::vector<Photon> map = {photon_at(vec3(0.5f, 0.5f, 0.5f), true, 0),
                             photon_at(vec3(-3.5f, 0.5f, 0.5f), true, 1),
                             photon_at(vec3(0.0f), false, 2),
                             photon_at(vec3(0.6f, 0.4f, 0.55f), true, 3),
                             photon_at(vec3(9.0f, 0.5f, 0.5f), true, 4),
                             photon_at(vec3(0.5f, 0.5f, 1.5f), true, 5),
                             photon_at(vec3(-3.6f, 0.45f, 0.45f), true, 6),
                             photon_at(vec3(0.7f, 0.3f, 0.2f), true, 7)};
  cl::SortResult r = expect_as_cpu(map, kSmallGrid);
  EXPECT_EQ(r.valid_count, 6u);
}

TEST_P(ClSort, OneVoxelKeepsTheInputOrder) {
  std::vector<Photon> map;
  for (uint i = 0; i < 1500; ++i)
    map.push_back(photon_at(vec3(0.1f + 0.0005f * float(i % 997), 0.5f, 0.5f), true, i));
  cl::SortResult r = expect_as_cpu(map, kSmallGrid);
  EXPECT_EQ(r.valid_count, 1500u);
}

TEST_P(ClSort, PhotonsOutsideTheGridAreInvalid) {
  // On every side of the grid, just outside and far away, and exactly on its lower walls.
  std::vector<Photon> map;
  uint tag = 0;
  for (float x : {-4.0001f, -4.0f, 0.5f, 4.9999f, 5.0f, 1e6f, -1e30f})
    for (float y : {-0.0001f, 0.0f, 8.9999f, 9.0f})
      for (float z : {-4.5f, -4.0f, 4.99f, 5.0f})
        map.push_back(photon_at(vec3(x, y, z), true, tag++));
  cl::SortResult r = expect_as_cpu(map, kSmallGrid);
  EXPECT_GT(r.valid_count, 0u);
  EXPECT_LT(r.valid_count, map.size());
}

TEST_P(ClSort, SizesAroundTheTiles) {
  // Work-group, tile, scan-block and power-of-two edges.
  for (uint n : {1u, 2u, 255u, 256u, 257u, 511u, 512u, 513u, 1023u, 1024u, 1025u, 4097u}) {
    SCOPED_TRACE(n);
    expect_as_cpu(random_map(n, vec3(-4.5f, -0.5f, -4.5f), vec3(5.5f, 9.5f, 5.5f), n), kSmallGrid);
  }
}

TEST_P(ClSort, RandomMapOfAHundredThousandPhotons) {
  // A 128^3 grid (2M cells: the cell scan has three levels, the radix sort six passes); some
  // photons outside it, a sixteenth invalid, and a dense cluster for long runs.
  VoxelGrid grid = grid_of(vec3(0.0f), 1.0f / 16.0f, uvec3(128u));
  std::vector<Photon> map = random_map(90000, vec3(-0.5f), vec3(8.5f), 7u);
  std::vector<Photon> cluster = random_map(10000, vec3(4.0f), vec3(4.2f), 8u);
  for (Photon& p : cluster) p.power.x += 90000.0f;
  map.insert(map.begin() + 40000, cluster.begin(), cluster.end());
  cl::SortResult r = expect_as_cpu(map, grid);
  EXPECT_GT(r.times.build_ms(), 0.0);
  EXPECT_GE(r.times.device_ms, r.times.build_ms() * 0.5);
}

TEST_P(ClSort, TracedMapOfThePapersScene) {
  VoxelGrid grid;
  std::vector<Photon> map = traced_metaballs(128, 0.1f, &grid);
  cl::SortResult r = expect_as_cpu(map, grid);
  EXPECT_GT(r.valid_count, map.size() / 20) << "a map with caustics in it";
}

TEST_P(ClSort, ReusesBuffersAcrossSizesAndGrids) {
  // Large, then small, then large again: stale contents of reused buffers must not show.
  VoxelGrid fine = grid_of(vec3(0.0f), 0.25f, uvec3(40u));
  expect_as_cpu(random_map(20000, vec3(0.0f), vec3(10.0f), 1u), fine);
  expect_as_cpu(random_map(300, vec3(0.0f), vec3(10.0f), 2u), kSmallGrid);
  expect_as_cpu(random_map(20000, vec3(0.0f), vec3(10.0f), 3u), fine);
}

TEST_P(ClSort, ReadbackCanBeLeftOut) {
  std::vector<Photon> map = random_map(3000, vec3(-4.0f, 0.0f, -4.0f), vec3(5.0f, 9.0f, 5.0f), 4u);
  cl::SortResult r = engine_->sort_and_build(map, kSmallGrid, GetParam(), {false, false});
  EXPECT_TRUE(r.photons.empty());
  EXPECT_TRUE(r.voxels.empty());
  EXPECT_EQ(r.valid_count, cpu::sort_by_voxel(map, kSmallGrid, 2).valid_count);
  EXPECT_GT(r.times.download_ms, 0.0);  // the valid count is always read
}

TEST_P(ClSort, GridBeyondTheDeviceIsRefusedBeforeAllocating) {
  std::vector<Photon> map = random_map(100, vec3(0.0f), vec3(1.0f), 5u);
  // More cells than 32-bit keys index, then a voxel array larger than any one buffer may be.
  EXPECT_THROW(engine_->sort_and_build(map, grid_of(vec3(0.0f), 1.0f, uvec3(65536u, 65536u, 1u)),
                                       GetParam()),
               InputError);
  // The smallest grid whose voxel array exceeds one buffer of this device. On a device that
  // takes a buffer of 32 GiB (an H200 does) every grid that 32-bit keys index fits.
  const uint64_t cells = engine_->device().max_allocation / sizeof(VoxelRange) + 1;
  if (cells >= VOXEL_KEY_INVALID)
    GTEST_SKIP() << "one buffer of " << engine_->device().max_allocation
                 << " bytes holds the voxel array of any grid 32-bit keys index";
  const uvec3 dims(65535u, uint((cells + 65534u) / 65535u), 1u);
  try {
    engine_->sort_and_build(map, grid_of(vec3(0.0f), 1.0f, dims), GetParam());
    ADD_FAILURE() << "a voxel array of " << cells * sizeof(VoxelRange) << " bytes was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CL_DEVICE_MAX_MEM_ALLOC_SIZE"), std::string::npos)
        << e.what();
  }
}

// Not a test: device times of passes 2 and 3 for the paper's scene at 1024^2 photons, eps 0.04
// (the paper's Table 2 row of 1M photons). Run with --gtest_also_run_disabled_tests
// --gtest_filter='*Bench*' on the machine to measure.
TEST_P(ClSort, DISABLED_BenchMillionPhotons) {
  VoxelGrid grid;
  std::vector<Photon> map = traced_metaballs(1024, 0.04f, &grid);
  expect_as_cpu(map, grid);
  std::vector<double> build, device, upload;
  cl::StageTimes last;
  for (int frame = 0; frame < 23; ++frame) {
    cl::SortResult r = engine_->sort_and_build(map, grid, GetParam(), {false, false});
    if (frame < 3) continue;  // warm-up
    build.push_back(r.times.build_ms());
    device.push_back(r.times.device_ms);
    upload.push_back(r.times.upload_ms);
    last = r.times;
  }
  std::printf("%s, driver %s, options: %s\n", engine_->device().summary().c_str(),
              engine_->device().driver_version.c_str(),
              cl::build_options(engine_->device()).c_str());
  std::printf("%s sort on %s: %zu photons (%u valid), %u^3-ish grid of %llu cells\n",
              name_of(GetParam()), engine_->device().device_name.c_str(), map.size(),
              cpu::sort_by_voxel(map, grid, 0).valid_count, grid.dims.x,
              (unsigned long long)grid.cell_count());
  std::printf("  median of 20: passes 2+3 %.3f ms, device span %.3f ms, upload %.3f ms\n",
              median(build), median(device), median(upload));
  std::printf("  last: keys %.3f, sort %.3f, gather %.3f, voxels %.3f ms\n", last.keys_ms,
              last.sort_ms, last.gather_ms, last.voxels_ms);
  for (const auto& c : last.commands)
    std::printf("    %-18s %3u calls %9.3f ms\n", c.name.c_str(), c.calls, c.ms);
}

INSTANTIATE_TEST_SUITE_P(AllSorts, ClSort,
                         ::testing::Values(SortMethod::bitonic, SortMethod::radix,
                                           SortMethod::counting),
                         [](const auto& p) { return name_of(p.param); });

