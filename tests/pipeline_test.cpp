// The CPU reference pipeline: hand-made photon maps through passes 2 and 3, the analytic
// ball-lens scene, power conservation, and agreement of the three gather methods.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "core/error.h"
#include "core/names.h"
#include "cpu/pipeline.h"
#include "shared/trace.h"
#include "test_scenes.h"

using namespace caustics;

namespace {

Photon photon_at(vec3 p, bool valid = true, vec3 power = vec3(1.0f)) {
  return Photon{p, valid ? PHOTON_VALID : 0u, power, 0.0f};
}

// A glass sphere of radius 1 (centre height `centre_y`) over a floor at y = 0, under an aimed
// point light 1000 units up whose photons cover the square [-a, a]^2 at the sphere's top.
Scene ball_lens(float centre_y, float aperture, uint grid) {
  return test_scenes::glass_over_floor(SHAPE_SPHERE, centre_y, 1000.0f, aperture, grid);
}

RenderSettings small_settings(uint gather, uint w = 64, uint h = 36) {
  RenderSettings r;
  r.image_width = w;
  r.image_height = h;
  r.gather = gather;
  return r;
}

}  // namespace

TEST(VoxelPasses, SortAndFillOnAHandMadeMap) {
  Scene scene = ball_lens(1.5f, 0.5f, 4);
  VoxelGrid grid = make_voxel_grid(scene, 1.0f, 1u << 20);
  ASSERT_EQ(grid.dims, uvec3(9u, 9u, 9u));  // 8 units + padding, cells of 1
  // Photons in three voxels, out of order, with an invalid one and one outside the grid.
  std::vector<Photon> map = {
      photon_at(vec3(0.5f, 0.5f, 0.5f)),   photon_at(vec3(-3.5f, 0.5f, 0.5f)),
      photon_at(vec3(0.0f), false),        photon_at(vec3(0.6f, 0.4f, 0.55f)),
      photon_at(vec3(9.0f, 0.5f, 0.5f)),   photon_at(vec3(0.5f, 0.5f, 1.5f)),
      photon_at(vec3(-3.6f, 0.45f, 0.45f)), photon_at(vec3(0.7f, 0.3f, 0.2f))};
  cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
  ASSERT_EQ(sorted.valid_count, 6u);
  ASSERT_EQ(sorted.keys.size(), map.size());
  EXPECT_TRUE(std::is_sorted(sorted.keys.begin(), sorted.keys.end()));
  EXPECT_EQ(sorted.keys[6], VOXEL_KEY_INVALID);
  EXPECT_EQ(sorted.keys[7], VOXEL_KEY_INVALID);
  // Stable: photons of the same voxel keep their input order.
  EXPECT_FLOAT_EQ(sorted.photons[0].position.x, -3.5f);
  EXPECT_FLOAT_EQ(sorted.photons[1].position.x, -3.6f);

  cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
  auto key_of = [&](vec3 p) { return photon_voxel_key(p, PHOTON_VALID, grid.origin, grid.cell, grid.dims, grid.hashed()); };
  VoxelRange a = voxels[key_of(vec3(-3.5f, 0.5f, 0.5f))];
  VoxelRange b = voxels[key_of(vec3(0.5f, 0.5f, 0.5f))];
  VoxelRange c = voxels[key_of(vec3(0.5f, 0.5f, 1.5f))];
  // [begin, end): the paper's first and last index are begin and end - 1.
  EXPECT_EQ(a.begin, 0u);
  EXPECT_EQ(a.end, 2u);
  EXPECT_EQ(b.begin, 2u);
  EXPECT_EQ(b.end, 5u);
  EXPECT_EQ(c.begin, 5u);
  EXPECT_EQ(c.end, 6u);
  size_t used = std::count_if(voxels.begin(), voxels.end(),
                              [](const VoxelRange& r) { return r.begin != r.end; });
  EXPECT_EQ(used, 3u);
}

TEST(VoxelPasses, RadixSortMatchesStdStableSortOnManyKeys) {
  Scene scene = ball_lens(1.5f, 0.5f, 4);
  VoxelGrid grid = make_voxel_grid(scene, 0.05f, 1u << 24);
  std::vector<Photon> map;
  for (uint i = 0; i < 200000; ++i) {
    uint h = hash_u32(i);
    vec3 p(u01(h) * 8.0f - 4.0f, u01(hash_u32(h)) * 8.0f, u01(hash_u32(h + 7u)) * 8.0f - 4.0f);
    map.push_back(photon_at(p, (h & 15u) != 0u));
  }
  cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
  std::vector<std::pair<uint, uint>> want;
  for (uint i = 0; i < map.size(); ++i)
    want.push_back({photon_voxel_key(map[i].position, map[i].flags, grid.origin, grid.cell, grid.dims, grid.hashed()), i});
  std::stable_sort(want.begin(), want.end(),
                   [](auto& x, auto& y) { return x.first < y.first; });
  for (uint i = 0; i < map.size(); ++i) {
    ASSERT_EQ(sorted.keys[i], want[i].first) << i;
    ASSERT_EQ(sorted.photons[i].position, map[want[i].second].position) << i;
  }
}

TEST(VoxelPasses, GridOverTheLimitIsRefusedWithTheNumbers) {
  Scene scene = ball_lens(1.5f, 0.5f, 4);
  try {
    make_voxel_grid(scene, 0.01f, 256ull * 256 * 256);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("802 x 802 x 802"), std::string::npos) << m;
    EXPECT_NE(m.find("16777216"), std::string::npos) << m;
  }
  EXPECT_THROW(make_voxel_grid(scene, -1.0f, 1u << 20), InputError);
}

// Paraxial optics: a ball lens of index n and radius R focuses parallel light at
// f = nR / (2(n - 1)) from its centre (1.5 for n = 1.5, R = 1). Move the floor and find where
// the spot of near-axis photons is smallest.
TEST(Optics, BallLensFocusesWhereParaxialOpticsSays) {
  const float f = 1.5f * 1.0f / (2.0f * (1.5f - 1.0f));
  float best_height = 0, best_rms = 1e9f;
  for (float c = 1.1f; c <= 1.9f; c += 0.02f) {  // sphere centre above the floor
    Scene scene = ball_lens(c, 0.08f, 16);
    RenderSettings s = small_settings(GATHER_NONE);
    FrameParams frame = make_frame_params(scene, s, make_voxel_grid(scene, 0.1f, 1u << 24));
    std::vector<Photon> map = cpu::trace_photons(cpu::scene_buffers(scene, frame), 1);
    double sum2 = 0;
    int n = 0;
    for (const Photon& p : map) {
      if (!(p.flags & PHOTON_VALID)) continue;
      sum2 += p.position.x * p.position.x + p.position.z * p.position.z;
      n++;
    }
    ASSERT_GT(n, 200);
    float rms = float(std::sqrt(sum2 / n));
    if (rms < best_rms) best_rms = rms, best_height = c;
  }
  EXPECT_NEAR(best_height, f, 0.03f);
  EXPECT_LT(best_rms, 0.005f);
}

// What the photons carry onto the floor comes back, integrated over the floor, as the
// caustic's total power: the kernels integrate to one.
TEST(Energy, CausticPowerOnTheReceiverEqualsStoredPhotonPower) {
  Scene scene = ball_lens(2.0f, 0.9f, 48);
  RenderSettings s = small_settings(GATHER_VOXEL);
  s.eps = 0.1f;
  for (uint kernel : {KERNEL_LINEAR, KERNEL_SMOOTHSTEP}) {
    s.kernel = kernel;
    VoxelGrid grid = make_voxel_grid(scene, s.eps, 1u << 24);
    FrameParams frame = make_frame_params(scene, s, grid);
    SceneBuffers b = cpu::scene_buffers(scene, frame);
    std::vector<Photon> map = cpu::trace_photons(b, 2);
    vec3 stored(0.0f);
    for (const Photon& p : map)
      if (p.flags & PHOTON_VALID) stored += p.power;
    ASSERT_GT(stored.x, 0.0f);
    cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
    cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
    b.photons = sorted.photons.data();
    b.voxels = voxels.data();
    b.frame.photon_count = sorted.valid_count;
    const float step = 0.01f;
    double integral = 0;
    for (float x = -3.0f; x < 3.0f; x += step)
      for (float z = -3.0f; z < 3.0f; z += step)
        integral += caustic_irradiance(b, vec3(x + 0.5f * step, 0.0f, z + 0.5f * step)).x * step * step;
    EXPECT_NEAR(integral / stored.x, 1.0, 0.01) << names::kernels.name(kernel);
  }
}

// The photon count and eps change the noise and blur of the caustic, not its brightness.
TEST(Energy, BrightnessDoesNotDependOnPhotonCountOrEps) {
  auto mean_irradiance = [](uint grid_side, float eps) {
    Scene scene = ball_lens(2.0f, 0.9f, grid_side);
    RenderSettings s = small_settings(GATHER_VOXEL);
    s.eps = eps;
    VoxelGrid grid = make_voxel_grid(scene, eps, 1u << 24);
    SceneBuffers b = cpu::scene_buffers(scene, make_frame_params(scene, s, grid));
    std::vector<Photon> map = cpu::trace_photons(b, 2);
    cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
    cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
    b.photons = sorted.photons.data();
    b.voxels = voxels.data();
    b.frame.photon_count = sorted.valid_count;
    // Mean over a ring of the out-of-focus disc (floor 2 below the centre: defocused).
    double sum = 0;
    int n = 0;
    for (float x = -0.5f; x <= 0.5f; x += 0.02f)
      for (float z = -0.5f; z <= 0.5f; z += 0.02f, ++n) sum += caustic_irradiance(b, vec3(x, 0.0f, z)).x;
    return sum / n;
  };
  double base = mean_irradiance(64, 0.05f);
  ASSERT_GT(base, 0.0);
  EXPECT_NEAR(mean_irradiance(128, 0.05f) / base, 1.0, 0.03);
  EXPECT_NEAR(mean_irradiance(64, 0.1f) / base, 1.0, 0.05);
}

TEST(Gather, ThreeMethodsAgreeOnTheDefaultScene) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 96, 96);
  Image images[3];
  uint stored = 0;
  for (uint g : {GATHER_BRUTE, GATHER_LEXICOGRAPHIC, GATHER_VOXEL}) {
    FrameResult r = cpu::render_frame(scene, small_settings(g, 96, 54), 2);
    images[g] = r.image;
    stored = r.stored;
  }
  ASSERT_GT(stored, 1000u);
  Image direct = cpu::render_frame(scene, small_settings(GATHER_NONE, 96, 54), 2).image;
  double caustic = 0;
  for (size_t i = 0; i < images[0].pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      caustic += std::max(0.0f, images[0].pixels[i][c] - direct.pixels[i][c]);
      double scale = 1e-4 * std::max(1.0f, images[0].pixels[i][c]);
      EXPECT_NEAR(images[1].pixels[i][c], images[0].pixels[i][c], scale) << i;
      EXPECT_NEAR(images[2].pixels[i][c], images[0].pixels[i][c], scale) << i;
    }
  }
  EXPECT_GT(caustic, 1.0);  // the caustic term is there to agree on
}

// The CPU's dense-run sum, four photons at a time (gather_dense_simd_add), against the plain
// sum of photon_contribution: runs of every length to 13 (the masked last block, and the tail
// where the map ends), photons inside and outside eps and on its edge, both kernels; each run
// alone, and after another run in the same lanes (as a gather's runs are summed).
TEST(Gather, TheCpusFourWideSumIsThePlainSum) {
#ifndef CAUSTICS_SIMD_GATHER
  GTEST_SKIP() << "no SSE2 on this target: the plain sum is the only one";
#else
  const float eps = 0.04f;
  const vec3 p(0.3f, 1.0f, -0.2f);
  std::vector<Photon> map;
  for (uint i = 0; i < 64; ++i) {
    uint h = hash_u32(i + 11u);
    float r = (i % 9u == 0u) ? eps : u01(h) * 1.6f * eps;  // a few exactly on the edge
    vec3 dir = normalize(vec3(u01(hash_u32(h)) - 0.5f, u01(hash_u32(h + 1u)) - 0.5f, 0.3f));
    map.push_back(photon_at(p + r * dir, true,
                            vec3(u01(hash_u32(h + 2u)), 2.0f, 0.5f + float(i))));
  }
  for (uint kernel : {KERNEL_LINEAR, KERNEL_SMOOTHSTEP})
    for (uint begin : {0u, 3u, 50u})
      for (uint n = 0; n <= 13 && begin + n <= map.size(); ++n) {
        vec3 want(0.0f);
        for (uint i = begin; i < begin + n; ++i) want += photon_contribution(map[i], p, kernel, eps);
        // The whole map readable from `begin` on, then only the run itself.
        for (uint readable : {uint(map.size()) - begin, n}) {
          SimdGatherSum lanes = simd_gather_sum();
          gather_dense_simd_add(lanes, map.data() + begin, n, readable, p, kernel, eps);
          vec3 got = simd_gather_total(lanes);
          for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(got[c], want[c], 1e-5f * std::max(1.0f, want[c]))
                << names::kernels.name(kernel) << " begin " << begin << " n " << n;
          // After a first run of 5 photons in the same lanes: both runs' sum.
          vec3 first(0.0f);
          for (uint i = 40; i < 45; ++i) first += photon_contribution(map[i], p, kernel, eps);
          SimdGatherSum both = simd_gather_sum();
          gather_dense_simd_add(both, map.data() + 40, 5, uint(map.size()) - 40, p, kernel, eps);
          gather_dense_simd_add(both, map.data() + begin, n, readable, p, kernel, eps);
          vec3 got_both = simd_gather_total(both);
          for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(got_both[c], first[c] + want[c],
                        1e-5f * std::max(1.0f, first[c] + want[c]))
                << names::kernels.name(kernel) << " begin " << begin << " n " << n;
        }
      }
#endif
}

// The block mask (shared/voxel.h) marks exactly the blocks of 4^3 voxels that hold photons, and
// a gather that it turns away would have found none: with and without it, every gather's sum
// is the same, on points all over a grid whose photons lie in a few clusters.
TEST(Gather, TheBlockMaskTurnsAwayOnlyGathersThatFindNothing) {
  Scene scene = ball_lens(1.5f, 0.5f, 4);
  VoxelGrid grid = make_voxel_grid(scene, 0.05f, 1u << 24);
  std::vector<Photon> map;
  const vec3 clusters[] = {vec3(0.0f, 0.0f, 0.0f), vec3(-3.9f, 0.02f, 3.9f), vec3(1.3f, 2.6f, -0.7f)};
  for (uint i = 0; i < 30000; ++i) {
    uint h = hash_u32(i);
    vec3 off(u01(h) - 0.5f, u01(hash_u32(h)) - 0.5f, u01(hash_u32(h + 3u)) - 0.5f);
    map.push_back(photon_at(clusters[i % 3] + 0.6f * off, (h & 7u) != 0u));
  }
  cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
  cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
  std::vector<uint32_t> blocks;
  cpu::fill_voxel_blocks(sorted.keys, sorted.valid_count, grid.dims, blocks);
  const uvec3 bd = voxel_block_dims(grid.dims);
  ASSERT_EQ(blocks.size(), (size_t(bd.x) * bd.y * bd.z + 31) / 32);
  std::set<uint> want;
  for (uint i = 0; i < sorted.valid_count; ++i) {
    ivec3 v = voxel_coords(sorted.photons[i].position, grid.origin, grid.cell);
    want.insert(voxel_index(uvec3(v) / 4u, bd));
  }
  uint set_bits = 0;
  for (uint b = 0; b < bd.x * bd.y * bd.z; ++b) {
    bool bit = (blocks[b / 32] >> (b % 32)) & 1u;
    set_bits += bit;
    ASSERT_EQ(bit, want.count(b) == 1u) << "block " << b;
  }
  ASSERT_GT(set_bits, 10u);
  ASSERT_LT(set_bits, bd.x * bd.y * bd.z / 4);

  RenderSettings s = small_settings(GATHER_VOXEL);
  s.eps = 0.05f;
  SceneBuffers b = cpu::scene_buffers(scene, make_frame_params(scene, s, grid));
  b.photons = sorted.photons.data();
  b.voxels = voxels.data();
  b.frame.photon_count = sorted.valid_count;
  SceneBuffers masked = b;
  masked.voxel_blocks = blocks.data();
  uint found = 0;
  for (uint i = 0; i < 40000; ++i) {
    uint h = hash_u32(i * 7u + 5u);
    vec3 q = grid.origin + vec3(u01(h), u01(hash_u32(h)), u01(hash_u32(h + 1u))) *
                               vec3(grid.dims) * grid.cell;
    if (i % 2u) q = clusters[i % 3u] + 0.7f * (q - grid.origin) / (vec3(grid.dims) * grid.cell) - 0.35f;
    vec3 plain = caustic_irradiance(b, q);
    ASSERT_EQ(caustic_irradiance(masked, q), plain) << i;
    found += plain.x > 0.0f;
  }
  EXPECT_GT(found, 1000u);
}

TEST(Gather, AWorkspaceKeptFromFrameToFrameGivesEachFramesOwnImage) {
  // A renderer keeps its buffers (map, sort, voxel array, image) between frames and empties
  // only the last frame's voxels: every frame must still be the one a fresh frame gives, bit for
  // bit, when the grid, the gather, the photon count and the image size change in between.
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 96, 96);
  Scene fewer = scene;
  set_photon_grid(fewer, 64, 48);
  RenderSettings dense = small_settings(GATHER_VOXEL, 96, 54);
  RenderSettings wide = dense;
  wide.eps = 0.09f;  // another grid: other cells, another cell count
  RenderSettings hashed = dense;
  hashed.grid = GRID_HASHED;
  RenderSettings bounds = dense;
  bounds.grid = GRID_BOUNDS;  // one grid for both photon counts: the cells change, not the array
  RenderSettings lexicographic = small_settings(GATHER_LEXICOGRAPHIC, 64, 36);
  cpu::FrameWorkspace workspace;
  const std::pair<const Scene*, RenderSettings> frames[] = {
      {&scene, dense},  {&scene, wide},   {&fewer, dense},  {&scene, hashed},
      {&scene, bounds}, {&fewer, bounds}, {&scene, bounds}, {&fewer, wide},
      {&scene, lexicographic}, {&scene, dense}};
  for (size_t f = 0; f < std::size(frames); ++f) {
    const auto& [frame_scene, settings] = frames[f];
    const FrameResult kept = cpu::render_frame(*frame_scene, settings, 2, {}, {}, workspace);
    const FrameResult fresh = cpu::render_frame(*frame_scene, settings, 2);
    EXPECT_TRUE(kept.image.pixels.empty());  // the image is the workspace's
    EXPECT_EQ(kept.stored, fresh.stored) << "frame " << f;
    EXPECT_EQ(kept.voxels_used, fresh.voxels_used) << "frame " << f;
    ASSERT_EQ(workspace.image.width, fresh.image.width);
    ASSERT_EQ(workspace.image.height, fresh.image.height);
    size_t differ = 0;
    for (size_t i = 0; i < fresh.image.pixels.size(); ++i)
      differ += workspace.image.pixels[i] != fresh.image.pixels[i];
    EXPECT_EQ(differ, 0u) << "frame " << f;
  }
}

TEST(Gather, TheHashedGridGivesTheDenseGridsImageThroughItsCollisions) {
  // 96^2 photons in a table of 16384 slots, cells of side eps: cells share slots (counted
  // below), columns wrap past the table's end, and still every photon counts once.
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 96, 96);
  RenderSettings dense = small_settings(GATHER_VOXEL, 96, 54);
  RenderSettings hashed = dense;
  hashed.grid = GRID_HASHED;
  const FrameResult a = cpu::render_frame(scene, dense, 2);
  const FrameResult b = cpu::render_frame(scene, hashed, 2);
  ASSERT_TRUE(b.grid.hashed());
  EXPECT_EQ(b.grid.dims.x, 16384u);
  EXPECT_EQ(b.grid.cell, dense.eps);
  // And squeezed into 64 slots by the voxel limit: most columns of a gather share slots.
  RenderSettings tiny = hashed;
  tiny.max_voxels = 100;
  const FrameResult t = cpu::render_frame(scene, tiny, 2);
  EXPECT_EQ(t.grid.dims.x, 64u);
  for (size_t i = 0; i < a.image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double tolerance = 1e-4 * std::max(1.0f, a.image.pixels[i][c]);
      EXPECT_NEAR(b.image.pixels[i][c], a.image.pixels[i][c], tolerance) << i;
      EXPECT_NEAR(t.image.pixels[i][c], a.image.pixels[i][c], tolerance) << i;
    }
  // Collisions happened: more occupied cells than occupied slots.
  cpu::PreparedFrame f = cpu::prepare_frame(scene, hashed, 2);
  std::set<std::tuple<int, int, int>> cells;
  std::set<uint> slots;
  for (const Photon& p : f.map) {
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    const ivec3 v = hashed_voxel_coords(p.position, b.grid.origin, b.grid.cell);
    cells.insert({v.x, v.y, v.z});
    slots.insert(hashed_voxel_key(v, b.grid.dims.x));
  }
  EXPECT_GT(cells.size(), slots.size() + 10) << cells.size() << " cells in " << slots.size();
}

TEST(Photons, StoredOnlyAfterASpecularBounceUnlessAskedForDirect) {
  Scene scene = ball_lens(2.0f, 1.5f, 32);
  RenderSettings s = small_settings(GATHER_NONE);
  VoxelGrid grid = make_voxel_grid(scene, 0.1f, 1u << 24);
  auto count = [&](uint flags, uint& direct) {
    s.flags = flags;
    std::vector<Photon> map =
        cpu::trace_photons(cpu::scene_buffers(scene, make_frame_params(scene, s, grid)), 2);
    uint valid = 0;
    direct = 0;
    for (const Photon& p : map) {
      valid += (p.flags & PHOTON_VALID) != 0;
      direct += (p.flags & PHOTON_VALID) && ((p.flags >> 8) & 255u) == 0;
    }
    return valid;
  };
  uint direct_a, direct_b;
  uint caustic_only = count(0u, direct_a);
  uint with_direct = count(FRAME_STORE_DIRECT, direct_b);
  EXPECT_EQ(direct_a, 0u);
  EXPECT_GT(direct_b, 0u);
  EXPECT_EQ(with_direct, caustic_only + direct_b);
  EXPECT_GT(with_direct, 32u * 32u * 95u / 100u);  // nearly all reach the floor somehow
}

TEST(Photons, RouletteAndWeightingCarryTheSamePowerOnAverage) {
  Scene scene = ball_lens(2.0f, 0.9f, 128);
  RenderSettings s = small_settings(GATHER_NONE);
  VoxelGrid grid = make_voxel_grid(scene, 0.1f, 1u << 24);
  // Weighting carries the power of the path that refracts at both surfaces, (1 - F1)(1 - F2)
  // of it; roulette takes that path with that probability, with the whole power. (Its other
  // photons, reflected inside the sphere once or more before they leave, are light the
  // weighting drops.)
  auto total = [&](uint flags, bool twice_refracted_only) {
    s.flags = flags;
    std::vector<Photon> map =
        cpu::trace_photons(cpu::scene_buffers(scene, make_frame_params(scene, s, grid)), 2);
    double sum = 0;
    for (const Photon& p : map)
      if ((p.flags & PHOTON_VALID) && (!twice_refracted_only || ((p.flags >> 8) & 255u) == 2u))
        sum += p.power.x;
    return sum;
  };
  const double weighted = total(0u, false);
  EXPECT_NEAR(total(FRAME_PHOTON_ROULETTE, true) / weighted, 1.0, 0.02);
  EXPECT_GT(total(FRAME_PHOTON_ROULETTE, false) / weighted, 1.02);  // the inner reflections
}

// Pass 4's work counters against what the three gathers must share: each finds exactly the
// photons within eps (the same count); brute force reads every photon per gather; the voxel
// gather reads at most 27 voxel entries per gather, and fewer photons than the x-slab.
// Voxels larger than eps (--voxel-side, or a grid grown to fit the voxel limit): each gather
// walks only the voxels its box of side 2 eps overlaps, 8 at most from a side of 2 eps on, and
// finds the same photons within eps as brute force; dense and hashed grids alike.
TEST(Pass4Work, LargerVoxelsFindTheSamePhotonsInFewerOfThem) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 64, 64);
  auto work = [&](RenderSettings s) {
    const cpu::PreparedFrame f = cpu::prepare_frame(scene, s, 2);
    EXPECT_GE(f.buffers.frame.cell, s.eps * s.voxel_side);
    return cpu::count_pass4_work(f.buffers, 2);
  };
  const Pass4Work brute = work(small_settings(GATHER_BRUTE));
  ASSERT_GT(brute.within, 50u);
  for (uint grid : {GRID_PHOTONS, GRID_HASHED, GRID_BOUNDS}) {
    for (float side : {1.0f, 1.5f, 2.0f, 3.7f}) {
      RenderSettings s = small_settings(GATHER_VOXEL);
      s.grid = grid;
      s.voxel_side = side;
      const Pass4Work w = work(s);
      EXPECT_EQ(w.within, brute.within) << grid << " " << side;
      EXPECT_LE(w.voxel_reads, (side >= 2.0f ? 8u : 27u) * w.gathers) << grid << " " << side;
    }
  }
  // A grid grown to twice eps and more by the voxel limit walks 8 voxels too.
  RenderSettings grown = small_settings(GATHER_VOXEL);
  grown.max_voxels = 4000;
  const cpu::PreparedFrame f = cpu::prepare_frame(scene, grown, 2);
  ASSERT_GE(f.buffers.frame.cell, 2.0f * grown.eps);
  const Pass4Work w = cpu::count_pass4_work(f.buffers, 2);
  EXPECT_EQ(w.within, brute.within);
  EXPECT_LE(w.voxel_reads, 8u * w.gathers);
}

TEST(Pass4Work, TheGathersFindTheSamePhotonsWithinEps) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 64, 64);
  auto work = [&](uint gather, uint* photon_count = nullptr) {
    const cpu::PreparedFrame f = cpu::prepare_frame(scene, small_settings(gather), 2);
    if (photon_count) *photon_count = f.buffers.frame.photon_count;
    return cpu::count_pass4_work(f.buffers, 2);
  };
  uint brute_count = 0;
  const Pass4Work brute = work(GATHER_BRUTE, &brute_count);
  const Pass4Work lex = work(GATHER_LEXICOGRAPHIC);
  const Pass4Work voxel = work(GATHER_VOXEL);
  const Pass4Work none = work(GATHER_NONE);
  EXPECT_GT(brute.within, 50u);
  EXPECT_EQ(lex.within, brute.within);
  EXPECT_EQ(voxel.within, brute.within);
  EXPECT_EQ(brute.visited, brute.gathers * brute_count);
  EXPECT_EQ(brute.visited_max, brute_count);
  EXPECT_LT(voxel.visited, lex.visited);
  EXPECT_GT(lex.search_reads, 0u);
  EXPECT_LE(voxel.voxel_reads, 27u * voxel.gathers);
  EXPECT_GT(voxel.voxel_reads, 0u);
  EXPECT_LE(voxel.visited_p50, voxel.visited_p99);
  EXPECT_LE(voxel.visited_p99, double(voxel.visited_max));
  // The camera paths do not depend on the gather; no gather reads nothing.
  EXPECT_EQ(voxel.rays, brute.rays);
  EXPECT_EQ(voxel.pixels, 64u * 36u);
  EXPECT_GE(voxel.rays, voxel.pixels);
  EXPECT_EQ(none.gathers, 0u);
  EXPECT_EQ(none.visited, 0u);
  EXPECT_EQ(none.rays, voxel.rays);
  EXPECT_EQ(voxel.gather_bytes(), voxel.visited * 32u + voxel.voxel_reads * 8u);
}

// The traversals' counts: the paper's scene is one leaf, so each camera or shadow ray tests the
// root's box once; a mesh's rays go down the tree, testing boxes two at a time, and triangles.
// The late gathers (a pixel's third and on) are among the gathers.
TEST(Pass4Work, EachRayCountsTheBoxesAndPrimitivesItTests) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 64, 64);
  const cpu::PreparedFrame f = cpu::prepare_frame(scene, small_settings(GATHER_VOXEL), 2);
  const Pass4Work w = cpu::count_pass4_work(f.buffers, 2);
  EXPECT_EQ(w.node_tests, w.rays + w.shadow_rays);
  EXPECT_GT(w.primitive_tests, 0u);
  EXPECT_LE(w.primitive_tests, w.rays + w.shadow_rays);  // one shape in the leaf
  EXPECT_LE(w.late_gathers, w.gathers);
  // The metaball walk: a test per ray that reaches the blobs' box, at most one; the bound
  // turns some away, the others walk segments, some of them one blob's alone.
  EXPECT_GT(w.metaball_tests, 0u);
  EXPECT_LE(w.metaball_tests, w.primitive_tests);
  EXPECT_GT(w.metaball_culled, 0u);
  EXPECT_LT(w.metaball_culled, w.metaball_tests);
  EXPECT_GT(w.sphere_segments, 0u);
  EXPECT_LT(w.sphere_segments, w.metaball_segments);
  EXPECT_GE(w.bernstein_steps, w.metaball_segments - w.sphere_segments);
  EXPECT_GT(w.polish_steps, 0u);

  Scene mesh = test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 8, 32, 48);
  RenderSettings s = small_settings(GATHER_VOXEL);
  const cpu::PreparedFrame g = cpu::prepare_frame(mesh, s, 2);
  const Pass4Work m = cpu::count_pass4_work(g.buffers, 2);
  const uint64_t traversals = m.rays + m.shadow_rays;
  EXPECT_GT(m.node_tests, traversals);
  EXPECT_EQ((m.node_tests - traversals) % 2u, 0u) << "the root once, then children in pairs";
  EXPECT_GT(m.primitive_tests, 0u);
  EXPECT_GT(m.late_gathers, 0u) << "pixels that see the floor through the glass and beside it";
  // Every pixel in one bin of the points it met; the gathers past a pixel's second are those of
  // the pixels with three or more.
  for (const Pass4Work& work : {w, m}) {
    uint64_t pixels = 0, gathers = 0, late = 0;
    for (size_t k = 0; k < Pass4Work::kPointBins; ++k) {
      pixels += work.pixels_by_points[k];
      gathers += k * work.pixels_by_points[k];
      if (k > 2) late += (k - 2) * work.pixels_by_points[k];
    }
    EXPECT_EQ(pixels, work.pixels);
    EXPECT_EQ(work.pixels_by_points[Pass4Work::kPointBins - 1], 0u) << "no pixel meets eight";
    EXPECT_EQ(gathers, work.gathers);
    EXPECT_EQ(late, work.late_gathers);
  }
  EXPECT_GT(m.pixels_by_points[3], 0u);
}
