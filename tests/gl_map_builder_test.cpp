// Passes 2 and 3 on the GPU against the CPU reference (cpu::sort_by_voxel, build_voxel_array,
// sort_lexicographic): the same sorted keys, the same voxel array, the same photons in each
// voxel's run, for every sort; and a second frame on the same builder (the reset of what the
// first one filled) as right as the first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <tuple>

#include "core/error.h"
#include "core/settings.h"
#include "cpu/pipeline.h"
#include "gl/map_builder.h"
#include "gl_testing.h"
#include "shared/sampling.h"

namespace caustics::gl {
namespace {

// Photons in clusters (so that voxels hold runs of several), some outside the grid, some
// invalid; positions a function of (seed, index).
std::vector<Photon> synthetic_photons(uint count, const VoxelGrid& grid, uint seed) {
  std::vector<Photon> photons(count);
  vec3 size = vec3(grid.dims) * grid.cell;
  for (uint i = 0; i < count; ++i) {
    uint h = hash2_u32(i, seed);
    uint cluster = h % 37u;
    vec3 c = vec3(u01(hash_u32(cluster * 3u + seed)), u01(hash_u32(cluster * 3u + 1u + seed)),
                  u01(hash_u32(cluster * 3u + 2u + seed)));
    vec3 jitter = vec3(u01(hash_u32(h + 1u)), u01(hash_u32(h + 2u)), u01(hash_u32(h + 3u)));
    Photon& p = photons[i];
    p.position = grid.origin + (c * 1.1f - 0.05f) * size + (jitter - 0.5f) * 3.0f * grid.cell;
    p.flags = (h >> 8) % 7u == 0u ? 0u : PHOTON_VALID;
    p.power = vec3(float(i), float(h & 0xffu), 1.0f);  // tells the photons apart
    p.wavelength = 0.0f;
  }
  return photons;
}

bool photon_less(const Photon& a, const Photon& b) {
  return std::memcmp(&a, &b, sizeof(Photon)) < 0;
}
bool photon_equal(const Photon& a, const Photon& b) {
  return std::memcmp(&a, &b, sizeof(Photon)) == 0;
}

struct GpuMap {
  std::vector<Photon> photons;
  std::vector<uint> keys;
  std::vector<VoxelRange> voxels;
  uint valid = 0;
  uint voxels_used = 0;
};

class GlMapBuilderTest : public testing::GlTest {
 protected:
  // One frame of passes 2 and 3 on `photons`, on `builder`.
  GpuMap build(MapBuilder& builder, MapOrder order, SortMethod sort,
               const std::vector<Photon>& photons, const VoxelGrid& grid) {
    FrameParams frame{};
    frame.grid_origin = grid.origin;
    frame.eps = grid.cell;
    frame.cell = grid.cell;
    frame.grid_dims = grid.dims;
    frame.emitted_photons = uint(photons.size());
    Buffer frame_block(sizeof frame, &frame);
    Buffer raw = Buffer::from_vector(photons);
    frame_block.bind_uniform(BINDING_FRAME);
    raw.bind_storage(BINDING_PHOTONS);
    builder.begin(order, sort, uint(photons.size()));
    builder.compute_keys();
    builder.sort();
    builder.fill();
    builder.publish_photon_count(frame_block);
    GpuMap out;
    out.photons = builder.sorted_photons().read<Photon>(photons.size());
    out.keys = builder.sorted_keys().read<uint>(photons.size());
    out.voxels = builder.voxels().read<VoxelRange>(builder.cell_count());
    BuildCounters counters = builder.read_counters();
    out.valid = counters.valid_photons;
    out.voxels_used = counters.voxels_used;
    EXPECT_EQ(frame_block.read<FrameParams>(1)[0].photon_count, out.valid);
    throw_gl_errors(name_of(sort));
    return out;
  }

  void expect_voxel_map(const GpuMap& gpu, const std::vector<Photon>& photons,
                        const VoxelGrid& grid, SortMethod sort) {
    const char* name = name_of(sort);
    cpu::SortedMap cpu_map = cpu::sort_by_voxel(photons, grid, 1);
    cpu::VoxelArray cpu_voxels = cpu::build_voxel_array(cpu_map.keys, grid.cell_count(), 1);
    EXPECT_EQ(gpu.valid, cpu_map.valid_count) << name;
    // The counting sort writes the valid photons only (count_scatter.comp): its map and keys end
    // there; the other sorts order every photon, the invalid ones last.
    const size_t written = sort == SortMethod::counting ? cpu_map.valid_count : photons.size();
    EXPECT_TRUE(std::equal(gpu.keys.begin(), gpu.keys.begin() + ptrdiff_t(written),
                           cpu_map.keys.begin()))
        << name;
    ASSERT_EQ(gpu.voxels.size(), cpu_voxels.size());
    size_t voxel_mismatches = 0;
    for (size_t c = 0; c < cpu_voxels.size(); ++c) {
      voxel_mismatches +=
          gpu.voxels[c].begin != cpu_voxels[c].begin || gpu.voxels[c].end != cpu_voxels[c].end;
    }
    EXPECT_EQ(voxel_mismatches, 0u) << name;
    uint used = 0;
    for (const VoxelRange& r : cpu_voxels) used += r.begin != r.end;
    EXPECT_EQ(gpu.voxels_used, used) << name;
    if (sort == SortMethod::counting) {
      // Not stable: the same photons in each voxel's run, in some order.
      auto runs_equal = [&](size_t first, size_t end) {
        std::vector<Photon> a(gpu.photons.begin() + ptrdiff_t(first),
                              gpu.photons.begin() + ptrdiff_t(end));
        std::vector<Photon> b(cpu_map.photons.begin() + ptrdiff_t(first),
                              cpu_map.photons.begin() + ptrdiff_t(end));
        std::sort(a.begin(), a.end(), photon_less);
        std::sort(b.begin(), b.end(), photon_less);
        return std::equal(a.begin(), a.end(), b.begin(), photon_equal);
      };
      size_t bad_runs = 0;
      for (const VoxelRange& r : cpu_voxels) {
        if (r.begin != r.end) bad_runs += !runs_equal(r.begin, r.end);
      }
      EXPECT_EQ(bad_runs, 0u) << name;
    } else {
      EXPECT_TRUE(
          std::equal(gpu.photons.begin(), gpu.photons.end(), cpu_map.photons.begin(), photon_equal))
          << name << ": a stable sort gives the CPU's order exactly";
    }
  }
};

struct Case {
  uint photons;
  uvec3 dims;
};

TEST_F(GlMapBuilderTest, EverySortGivesTheCpuVoxelMap) {
  // 13-bit keys (4 radix passes) and 9-bit keys (3: the result in the other buffer); photon
  // counts that are not multiples of any tile; more voxels than photons and fewer.
  for (Case c :
       {Case{5000, uvec3(20, 15, 25)}, Case{3001, uvec3(8, 7, 9)}, Case{700, uvec3(40, 30, 50)}}) {
    VoxelGrid grid;
    grid.origin = vec3(-1.0f, 0.5f, -2.0f);
    grid.cell = 0.1f;
    grid.dims = c.dims;
    for (SortMethod sort : {SortMethod::counting, SortMethod::radix, SortMethod::bitonic}) {
      // The counting sort's bucket passes both ways: a group for every bucket of the grid (the
      // default here), and one for each bucket on the touched list (a grid too big for that).
      for (uint direct_buckets : {65535u, 0u}) {
        if (sort != SortMethod::counting && direct_buckets == 0u) continue;
        SCOPED_TRACE(std::string(name_of(sort)) + ", " + std::to_string(c.photons) +
                     " photons, " + std::to_string(grid.cell_count()) + " voxels" +
                     (direct_buckets == 0u ? ", touched buckets" : ""));
        MapBuilder builder(c.photons, grid.cell_count(), direct_buckets);
        for (uint frame = 0; frame < 2; ++frame) {  // the second frame resets the first's voxels
          std::vector<Photon> photons = synthetic_photons(c.photons, grid, 17u + frame);
          GpuMap gpu = build(builder, MapOrder::voxel, sort, photons, grid);
          expect_voxel_map(gpu, photons, grid, sort);
        }
      }
    }
  }
}

TEST_F(GlMapBuilderTest, SortsAgreeWithEachOther) {
  VoxelGrid grid;
  grid.cell = 0.05f;
  grid.dims = uvec3(33, 17, 29);
  std::vector<Photon> photons = synthetic_photons(4099, grid, 5u);
  MapBuilder builder(uint(photons.size()), grid.cell_count());
  GpuMap counting = build(builder, MapOrder::voxel, SortMethod::counting, photons, grid);
  GpuMap radix = build(builder, MapOrder::voxel, SortMethod::radix, photons, grid);
  GpuMap bitonic = build(builder, MapOrder::voxel, SortMethod::bitonic, photons, grid);
  EXPECT_EQ(counting.keys, radix.keys);
  EXPECT_EQ(radix.keys, bitonic.keys);
  EXPECT_TRUE(std::equal(radix.photons.begin(), radix.photons.end(), bitonic.photons.begin(),
                         photon_equal));
  auto same_voxels = [](const GpuMap& a, const GpuMap& b) {
    return std::equal(a.voxels.begin(), a.voxels.end(), b.voxels.begin(),
                      [](const VoxelRange& x, const VoxelRange& y) {
                        return x.begin == y.begin && x.end == y.end;
                      });
  };
  EXPECT_TRUE(same_voxels(counting, radix));
  EXPECT_TRUE(same_voxels(radix, bitonic));
}

TEST_F(GlMapBuilderTest, LexicographicMapIsSortedByX) {
  VoxelGrid grid;
  grid.origin = vec3(-3.0f, -1.0f, 0.0f);  // x of both signs
  grid.cell = 0.2f;
  grid.dims = uvec3(30, 10, 10);
  std::vector<Photon> photons = synthetic_photons(2500, grid, 9u);
  cpu::SortedMap cpu_map = cpu::sort_lexicographic(photons, 1);
  MapBuilder builder(uint(photons.size()), grid.cell_count());
  for (SortMethod sort : {SortMethod::radix, SortMethod::bitonic}) {
    SCOPED_TRACE(name_of(sort));
    GpuMap gpu = build(builder, MapOrder::lexicographic, sort, photons, grid);
    ASSERT_EQ(gpu.valid, cpu_map.valid_count);
    // The gather needs x in order (ties in x may come in any order of y and z).
    for (uint i = 0; i < gpu.valid; ++i) {
      EXPECT_EQ(gpu.photons[i].position.x, cpu_map.photons[i].position.x) << i;
      EXPECT_TRUE(gpu.photons[i].flags & PHOTON_VALID) << i;
    }
    std::vector<Photon> a = gpu.photons;
    std::vector<Photon> b = cpu_map.photons;
    std::sort(a.begin(), a.end(), photon_less);
    std::sort(b.begin(), b.end(), photon_less);
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), photon_equal)) << "the same photons";
  }
  EXPECT_THROW(builder.begin(MapOrder::lexicographic, SortMethod::counting, 10), InputError);
}

TEST_F(GlMapBuilderTest, NoValidPhotons) {
  VoxelGrid grid;
  grid.cell = 1.0f;
  grid.dims = uvec3(4, 4, 4);
  std::vector<Photon> photons(300);
  for (Photon& p : photons) p = Photon{vec3(1.5f), 0u, vec3(1.0f), 0.0f};
  MapBuilder builder(uint(photons.size()), grid.cell_count());
  for (SortMethod sort : {SortMethod::counting, SortMethod::radix, SortMethod::bitonic}) {
    GpuMap gpu = build(builder, MapOrder::voxel, sort, photons, grid);
    EXPECT_EQ(gpu.valid, 0u) << name_of(sort);
    for (const VoxelRange& r : gpu.voxels) EXPECT_EQ(r.begin, r.end);
  }
}

TEST_F(GlMapBuilderTest, RefusesSizesBeyondTheLimits) {
  DeviceInfo device = this->device();
  try {
    MapBuilder::check_limits(device, 1u << 30, 1000);
    FAIL() << "a billion photons accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("GL_MAX_"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MapBuilder::check_limits(device, 1000, uint64_t(1) << 33), InputError);
  EXPECT_NO_THROW(MapBuilder::check_limits(device, 1u << 16, 256u * 256u * 256u));
}

}  // namespace
}  // namespace caustics::gl
