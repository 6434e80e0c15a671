// The whole GL frame against the CPU reference, on the default scene at small sizes: the photon
// map of pass 1, the voxel array of passes 2-3, the image of pass 4; and the gathers and sorts
// against each other.
//
// Tolerances: the GPU rounds differently (fused multiply-adds, its own sqrt and exp), so a
// photon that grazes a blob may go another way. Photons: at least 99% agree on being stored,
// and of those stored by both at least 99.5% lie within 1e-3 scene units of each other with the
// same power to 1e-3, and all within 2e-2 (Fresnel factors near grazing incidence and paths
// through a blob's neck amplify rounding: on an H200 one photon of 4096 was 1.25e-3 apart). Images: mean absolute
// difference under 0.2% of the mean, and 99% of the pixel channels within 1% (+0.001
// absolute); llvmpipe measures 2e-6 of the mean and all channels within. Gathers and sorts on
// one photon map: 1e-4 relative, the float rounding of summing in another order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.h"
#include "core/scene.h"
#include "core/settings.h"
#include "cpu/pipeline.h"
#include "gl/backend.h"
#include "gl_testing.h"
#include "test_scenes.h"

namespace caustics::gl {
namespace {

Scene small_scene(uint grid = 64) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, grid, grid);
  return scene;
}

RenderSettings small_settings(const Scene& scene, uint gather, uint w = 48, uint h = 27) {
  RenderSettings s = default_settings(scene);
  s.image_width = w;
  s.image_height = h;
  s.gather = gather;
  return s;
}

struct ImageDiff {
  double mean_abs = 0;
  double mean = 0;
  double outside_fraction = 0;  // channels beyond rel * value + abs
  double max_abs = 0;
};

ImageDiff compare(const Image& a, const Image& b, double rel, double abs) {
  ImageDiff d;
  size_t outside = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c, ++n) {
      double x = a.pixels[i][c];
      double y = b.pixels[i][c];
      double e = std::abs(x - y);
      d.mean_abs += e;
      d.mean += std::abs(y);
      d.max_abs = std::max(d.max_abs, e);
      outside += e > rel * std::abs(y) + abs;
    }
  }
  d.mean_abs /= double(n);
  d.mean /= double(n);
  d.outside_fraction = double(outside) / double(n);
  return d;
}

class GlPipelineTest : public testing::GlTest {};

TEST_F(GlPipelineTest, ProbeFindsTheContext) {
  Availability a = probe();
  EXPECT_TRUE(a.available) << a.reason;
  EXPECT_EQ(a.software, device().is_software());
  EXPECT_FALSE(a.device.empty());
}

TEST_F(GlPipelineTest, PhotonMapMatchesTheCpu) {
  Scene scene = small_scene();
  RenderSettings settings = small_settings(scene, GATHER_VOXEL, 8, 8);
  Renderer renderer(scene, settings);
  FrameResult r = renderer.render_frame({SortMethod::counting, {}, true, false});
  std::vector<Photon> gpu = renderer.read_traced_photons();
  std::vector<Photon> cpu =
      cpu::trace_photons(cpu::scene_buffers(scene, renderer.frame_params()), 2);
  ASSERT_EQ(gpu.size(), cpu.size());
  size_t disagree = 0;
  size_t both = 0;
  size_t apart = 0;  // stored by both, but further apart than 1e-3 or with powers 1e-3 apart
  uint gpu_stored = 0;
  for (size_t i = 0; i < gpu.size(); ++i) {
    bool gv = gpu[i].flags & PHOTON_VALID;
    bool cv = cpu[i].flags & PHOTON_VALID;
    gpu_stored += gv;
    if (gv != cv) {
      ++disagree;
      continue;
    }
    if (!gv) continue;
    ++both;
    const float distance = length(gpu[i].position - cpu[i].position);
    const float power = length(gpu[i].power - cpu[i].power) / length(cpu[i].power);
    apart += distance >= 1e-3f || power >= 1e-3f;
    EXPECT_LT(distance, 2e-2f) << "photon " << i;
    EXPECT_LT(power, 2e-2f) << "photon " << i;
    EXPECT_EQ(gpu[i].flags, cpu[i].flags) << "photon " << i;
  }
  EXPECT_GT(both, gpu.size() / 10) << "a caustic to compare";
  EXPECT_LE(disagree, gpu.size() / 100);
  EXPECT_LE(apart, both / 200) << apart << " of " << both << " photons apart";
  EXPECT_EQ(r.emitted, gpu.size());
  EXPECT_EQ(r.stored, gpu_stored);
  EXPECT_LE(r.gathered, r.stored);
  EXPECT_GT(r.voxels_used, 0u);
}

TEST_F(GlPipelineTest, VoxelArrayMatchesTheCpuOnTheSamePhotons) {
  Scene scene = small_scene();
  RenderSettings settings = small_settings(scene, GATHER_VOXEL, 8, 8);
  settings.eps = 0.08f;  // 2M voxels: the reads of the arrays stay quick
  Renderer renderer(scene, settings);
  for (SortMethod sort : {SortMethod::counting, SortMethod::radix, SortMethod::bitonic}) {
    SCOPED_TRACE(name_of(sort));
    FrameResult r = renderer.render_frame({sort, {}, true, false});
    const VoxelGrid grid = r.grid;  // laid by the GPU over its photons (GRID_PHOTONS)
    cpu::SortedMap sorted = cpu::sort_by_voxel(renderer.read_traced_photons(), grid, 2);
    cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
    std::vector<VoxelRange> gpu = renderer.read_voxels();
    ASSERT_EQ(gpu.size(), voxels.size());
    EXPECT_EQ(std::memcmp(gpu.data(), voxels.data(), gpu.size() * sizeof(VoxelRange)), 0);
    EXPECT_EQ(r.gathered, sorted.valid_count);
    uint64_t used = 0;
    for (const VoxelRange& v : voxels) used += v.begin != v.end;
    EXPECT_EQ(r.voxels_used, used);
  }
}

// The image against the CPU reference is tests/renderer_test.cpp's, on every backend.

TEST_F(GlPipelineTest, GathersAndSortsAgree) {
  Scene scene = small_scene();
  struct Variant {
    uint gather;
    SortMethod sort;
    bool fuse;
  };
  // One renderer switching between them: a voxel frame after a lexicographic one must still
  // empty the voxels of the voxel frame before.
  const Variant variants[] = {
      {GATHER_VOXEL, SortMethod::counting, true},
      {GATHER_BRUTE, SortMethod::counting, true},
      {GATHER_LEXICOGRAPHIC, SortMethod::radix, true},
      {GATHER_VOXEL, SortMethod::counting, false},
      {GATHER_LEXICOGRAPHIC, SortMethod::bitonic, true},
      {GATHER_VOXEL, SortMethod::radix, true},
      {GATHER_VOXEL, SortMethod::bitonic, true},
  };
  Renderer renderer(scene, small_settings(scene, GATHER_NONE));
  Image direct = renderer.render_frame().image;  // render.comp without gather code
  {
    FrameOptions raster;  // render.frag: the gather code, skipped for GATHER_NONE
    raster.raster = true;
    raster.sort = SortMethod::bitonic;
    const ImageDiff d = compare(renderer.render_frame(raster).image, direct, 1e-5, 1e-6);
    EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
  }
  Image reference;
  for (const Variant& v : variants) {
    SCOPED_TRACE(std::string(names::gathers.name(v.gather)) + " / " + name_of(v.sort) +
                 (v.fuse ? "" : " unfused"));
    Image image = renderer.render_frame({v.sort, v.gather, v.fuse, true}).image;
    if (reference.pixels.empty()) {
      reference = image;
      ImageDiff caustic = compare(reference, direct, 0.0, 0.0);
      EXPECT_GT(caustic.mean_abs, 1e-3) << "a caustic term to agree on";
      continue;
    }
    ImageDiff d = compare(image, reference, 1e-4, 1e-6);
    EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
  }
}

// The GPU lays a GRID_PHOTONS frame's grid with the CPU's function over the box of its own
// photons, on a scene whose caustic lies outside its bounds (scenes/open-floor.json), and its
// picture is the CPU's.
TEST_F(GlPipelineTest, GridOverThePhotonsIsTheCpusOnAnOpenFloor) {
  Scene scene = load_scene(std::string(CAUSTICS_SOURCE_DIR) + "/scenes/open-floor.json");
  set_photon_grid(scene, 64, 64);
  RenderSettings settings = small_settings(scene, GATHER_VOXEL, 64, 36);
  Renderer renderer(scene, settings);
  FrameResult gpu = renderer.render_frame();
  std::vector<Photon> traced = renderer.read_traced_photons();
  vec3 lo, hi;
  cpu::stored_photon_box(traced, lo, hi);
  const VoxelGrid want = photon_voxel_grid(scene, lo, hi, settings.eps, settings.max_voxels);
  EXPECT_EQ(gpu.grid.fit, want.fit);
  EXPECT_NEAR(gpu.grid.cell, want.cell, 1e-5f * want.cell);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(gpu.grid.origin[a], want.origin[a], 1e-5f * (1.0f + std::abs(want.origin[a])));
    EXPECT_NEAR(double(gpu.grid.dims[a]), double(want.dims[a]), 1.0);
  }
  EXPECT_EQ(gpu.outside.photons, photons_outside(traced, gpu.grid).photons);
  FrameResult cpu = cpu::render_frame(scene, settings, 2);
  ImageDiff d = compare(gpu.image, cpu.image, 0.01, 0.001);
  EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
  EXPECT_LT(d.outside_fraction, 0.01);
  // The brute-force gather on the GPU sees what the voxel one does.
  FrameResult brute = renderer.render_frame({.gather = GATHER_BRUTE});
  d = compare(gpu.image, brute.image, 1e-4, 1e-6);
  EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
}

// The GPU rounds as it likes (fused multiply-adds), so the scale invariance the CPU shows
// (scale_test.cpp) is checked on it too: the default scene at 100 times and a hundredth of its
// size gives the same picture.
TEST_F(GlPipelineTest, TheSameSceneAtAnotherScaleRendersTheSameImage) {
  Scene scene = small_scene();
  RenderSettings settings = small_settings(scene, GATHER_VOXEL);
  Image want = Renderer(scene, settings).render_frame().image;
  for (float k : {100.0f, 0.01f}) {
    Scene other = test_scenes::scaled(scene, k);
    RenderSettings s = settings;
    s.eps = other.defaults.eps;
    ImageDiff d = compare(Renderer(other, s).render_frame().image, want, 0.01, 0.001);
    EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "x" << k << ", max " << d.max_abs;
    EXPECT_LT(d.outside_fraction, 0.01) << "x" << k;
  }
}

// The paper's fixed grid over the bounds, which lets pass 1 build the histogram as it traces,
// gives the grid over the photons' picture.
TEST_F(GlPipelineTest, BoundsGridWithTheFusedHistogramGivesTheSameImage) {
  Scene scene = small_scene();
  RenderSettings settings = small_settings(scene, GATHER_VOXEL);
  Image photons = Renderer(scene, settings).render_frame().image;
  settings.grid = GRID_BOUNDS;
  Renderer bounds(scene, settings);
  for (SortMethod sort : {SortMethod::counting, SortMethod::radix}) {
    FrameResult r = bounds.render_frame({.sort = sort});
    EXPECT_EQ(r.grid.cell_count(), make_voxel_grid(scene, settings.eps, settings.max_voxels).cell_count());
    ImageDiff d = compare(r.image, photons, 1e-4, 1e-6);
    EXPECT_EQ(d.outside_fraction, 0.0) << name_of(sort) << ", max " << d.max_abs;
  }
}

// CAUSTICS_BUILD_STEPS=1: each frame's build is timed step by step, printed at the next
// frame's start, one line with every step of the counting sort; without it, nothing.
TEST_F(GlPipelineTest, BuildStepsArePrintedWhenAsked) {
  Scene scene = small_scene();
  auto two_frames = [&] {
    Renderer renderer(scene, small_settings(scene, GATHER_VOXEL));
    ::testing::internal::CaptureStderr();
    renderer.render_frame();
    renderer.render_frame();
    return ::testing::internal::GetCapturedStderr();
  };
  EXPECT_EQ(two_frames(), "");
  ASSERT_EQ(::setenv("CAUSTICS_BUILD_STEPS", "1", 1), 0);
  const std::string printed = two_frames();
  ::unsetenv("CAUSTICS_BUILD_STEPS");
  EXPECT_EQ(std::count(printed.begin(), printed.end(), '\n'), 1) << printed;
  for (const char* step : {"voxel_reset", "pass_1", "bucket_sums", "scan_0", "scan_1", "scan_2",
                           "voxel_ranges", "fill"}) {
    EXPECT_NE(printed.find(std::string(" ") + step + " "), std::string::npos) << step;
  }
}

TEST_F(GlPipelineTest, RasterisedModeGivesTheComputeResult) {
  Scene scene = small_scene();
  Renderer renderer(scene, small_settings(scene, GATHER_VOXEL));
  // Against compute pass 4 with its gathers in the ray trees, as render.frag makes them.
  FrameOptions compute_options{SortMethod::bitonic, {}, true, true, false};
  compute_options.deferred_gather = false;
  FrameResult compute = renderer.render_frame(compute_options);
  std::vector<Photon> compute_map = renderer.read_traced_photons();
  FrameResult raster = renderer.render_frame({SortMethod::bitonic, {}, true, true, true});
  std::vector<Photon> raster_map = renderer.read_traced_photons();
  // The same functions in another stage: the same photons and (summed in the same order, as
  // bitonic sort is deterministic) nearly the same image.
  ASSERT_EQ(raster_map.size(), compute_map.size());
  size_t differ = 0;
  for (size_t i = 0; i < raster_map.size(); ++i) {
    differ += raster_map[i].flags != compute_map[i].flags ||
              length(raster_map[i].position - compute_map[i].position) > 1e-5f;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(raster.stored, compute.stored);
  ImageDiff d = compare(raster.image, compute.image, 1e-5, 1e-6);
  EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
}

// The deferred gather lists its heavy pixels for gather_shared.comp up to the device's limit on
// work groups (65,535 on llvmpipe); gather.comp makes the gathers of those beyond it. With
// lists of 7 nearly every heavy pixel is beyond them, and the frame is still the inline one.
TEST_F(GlPipelineTest, SharedGathersBeyondTheListAreMadeOneInvocationEach) {
  Scene scene = small_scene();
  Renderer renderer(scene, small_settings(scene, GATHER_VOXEL));
  FrameOptions inline_gather;
  inline_gather.deferred_gather = false;
  const Image reference = renderer.render_frame(inline_gather).image;
  for (uint32_t wide : {UINT32_MAX, 0u}) {  // the narrow groups' list, the wide groups'
    SCOPED_TRACE("wide above " + std::to_string(wide));
    FrameOptions short_list;
    short_list.shared_gather_visits = 0;
    short_list.wide_gather_visits = wide;
    short_list.shared_gather_list = 7;
    const Image image = renderer.render_frame(short_list).image;
    const ImageDiff d = compare(image, reference, 1e-4, 1e-6);
    EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
    EXPECT_GT(d.mean, 0.0);
    const SharedGatherCounts counts = renderer.read_shared_gathers().value();
    EXPECT_EQ(counts.narrow + counts.wide, 7u);
  }
}

// A pixel's diffuse points past GATHER_SLOTS (the glass sphere's pixels that see the floor
// through it meet four) are chained in the overflow by the ray trees of DEFERRED_GATHER (where
// FrameOptions::gather_planes allows no more planes) and reach gather.comp and
// gather_shared.comp like the others; a pixel with one past the overflow's places is traced
// again with its gathers inline (RETRACE_LIST), over what the deferred passes made. Each way,
// the inline frame.
TEST_F(GlPipelineTest, ChainedGatherPointsGoToTheOverflowOrAreGatheredInline) {
  Scene scene = load_scene("glass-sphere");
  set_photon_grid(scene, 64, 64);
  Renderer renderer(scene, small_settings(scene, GATHER_VOXEL, 64, 36));
  FrameOptions inline_gather;
  inline_gather.deferred_gather = false;
  const Image reference = renderer.render_frame(inline_gather).image;
  EXPECT_EQ(renderer.read_gather_overflow(), 0u);
  for (uint32_t capacity : {UINT32_MAX, 3u, 0u}) {
    for (uint32_t shared : {UINT32_MAX, 0u, 1u}) {  // 1: every shared pixel's groups wide
      SCOPED_TRACE("overflow " + std::to_string(capacity) + ", shared above " +
                   std::to_string(shared));
      FrameOptions deferred;
      deferred.gather_planes = GATHER_SLOTS;
      deferred.gather_overflow = capacity;
      deferred.shared_gather_visits = shared;
      if (shared == 1u) deferred.wide_gather_visits = 0;
      const Image image = renderer.render_frame(deferred).image;
      const ImageDiff d = compare(image, reference, 1e-4, 1e-6);
      EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
      const SharedGatherCounts counts = renderer.read_shared_gathers().value();
      EXPECT_TRUE(counts.chained);
      EXPECT_EQ(counts.planes, GATHER_SLOTS);
      EXPECT_GT(renderer.read_gather_overflow(), 3u) << "points past the slots";
      if (capacity == UINT32_MAX) {
        EXPECT_EQ(counts.retraced, 0u);
      } else {
        EXPECT_GT(counts.retraced, 0u);
      }
    }
  }
}

// By default every point of a pixel goes to a plane of its own (DEFERRED_PLANES), as many
// planes as the most points a pixel had in the frames before: the first frame has
// GATHER_SLOTS + GATHER_OVERFLOW_PLANES, and its pixels with more are traced again for their
// later points (DEFERRED_TAIL), chained in the overflow, or gathered inline where that is full;
// the next frame has planes for them all. Where the most a pixel had is more than
// FrameOptions::gather_planes allows, the ray trees chain them instead. Each frame, the inline
// frame.
TEST_F(GlPipelineTest, GatherPointsGoToPlanesAsManyAsThePixelsNeed) {
  Scene scene = load_scene("glass-sphere");
  set_photon_grid(scene, 64, 64);
  const RenderSettings settings = small_settings(scene, GATHER_VOXEL, 64, 36);
  Image reference;
  {
    Renderer renderer(scene, settings);
    FrameOptions inline_gather;
    inline_gather.deferred_gather = false;
    reference = renderer.render_frame(inline_gather).image;
  }
  auto matches = [&](const Image& image) {
    const ImageDiff d = compare(image, reference, 1e-4, 1e-6);
    EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
  };
  const uint32_t first_planes = GATHER_SLOTS + GATHER_OVERFLOW_PLANES;
  {
    SCOPED_TRACE("the planes learnt");
    Renderer renderer(scene, settings);
    matches(renderer.render_frame().image);
    SharedGatherCounts counts = renderer.read_shared_gathers().value();
    EXPECT_FALSE(counts.chained);
    EXPECT_EQ(counts.planes, first_planes);
    EXPECT_GT(counts.past_planes, 3u) << "pixels that see the floor through the sphere";
    EXPECT_EQ(counts.retraced, 0u);
    EXPECT_GE(renderer.read_gather_overflow(), counts.past_planes) << "a point each at least";
    for (int frame = 2; frame <= 3; ++frame) {
      SCOPED_TRACE("frame " + std::to_string(frame));
      matches(renderer.render_frame().image);
      counts = renderer.read_shared_gathers().value();
      EXPECT_FALSE(counts.chained);
      EXPECT_GT(counts.planes, first_planes);
      EXPECT_LE(counts.planes, kDefaultGatherPlanes);
      EXPECT_EQ(counts.past_planes, 0u) << "planes for every point";
      EXPECT_EQ(renderer.read_gather_overflow(), 0u);
    }
  }
  {
    SCOPED_TRACE("frames submitted without waiting (a viewer's)");
    Renderer renderer(scene, settings);
    for (int frame = 0; frame < 4; ++frame) renderer.submit_frame();
    matches(renderer.render_frame().image);
    const SharedGatherCounts counts = renderer.read_shared_gathers().value();
    EXPECT_GT(counts.planes, first_planes) << "learnt from the frames whose counts came back";
    EXPECT_EQ(counts.past_planes, 0u);
  }
  {
    SCOPED_TRACE("the tail's overflow full");
    Renderer renderer(scene, settings);
    FrameOptions full;
    full.gather_overflow = 0;
    matches(renderer.render_frame(full).image);
    const SharedGatherCounts counts = renderer.read_shared_gathers().value();
    EXPECT_GT(counts.past_planes, 3u);
    EXPECT_EQ(counts.retraced, counts.past_planes) << "every one finds the overflow full";
  }
  {
    SCOPED_TRACE("fewer planes allowed than a pixel needs");
    Renderer renderer(scene, settings);
    FrameOptions few;
    few.gather_planes = first_planes;
    matches(renderer.render_frame(few).image);
    EXPECT_FALSE(renderer.read_shared_gathers().value().chained);
    matches(renderer.render_frame(few).image);
    const SharedGatherCounts counts = renderer.read_shared_gathers().value();
    EXPECT_TRUE(counts.chained);
    EXPECT_EQ(counts.planes, GATHER_SLOTS);
    EXPECT_GT(renderer.read_gather_overflow(), 3u);
  }
}

// A pixel's gathers made by one invocation (gather.comp), by a narrow work group or by a wide
// one (gather_shared.comp, compiled twice) give the same sums up to their order: on the paper's
// scene (smooth caustics on the floor) and the glass sphere (points through the glass, a
// focused caustic), with voxels of side eps and 2 eps, and thresholds that send some pixels
// each way. The counts say which groups ran.
TEST_F(GlPipelineTest, NarrowAndWideGroupsMakeTheOneInvocationSums) {
  for (const char* name : {"metaballs", "glass-sphere"}) {
    for (float side : {1.0f, 2.0f}) {
      SCOPED_TRACE(std::string(name) + ", voxel side " + std::to_string(side));
      Scene scene = load_scene(name);
      set_photon_grid(scene, 128, 128);
      RenderSettings settings = small_settings(scene, GATHER_VOXEL, 96, 54);
      settings.voxel_side = side;
      settings.eps *= 6.0f;  // gathers of hundreds of photons, as at 1920 x 1080 with 1M
      Renderer renderer(scene, settings);
      FrameOptions alone;
      alone.shared_gather_visits = UINT32_MAX;
      const Image reference = renderer.render_frame(alone).image;
      SharedGatherCounts counts = renderer.read_shared_gathers().value();
      EXPECT_EQ(counts.narrow + counts.wide, 0u);
      struct Case {
        uint32_t shared, wide;
      };
      for (Case c : {Case{0u, UINT32_MAX}, Case{0u, 0u}, Case{16u, 256u}}) {
        SCOPED_TRACE("shared above " + std::to_string(c.shared) + ", wide above " +
                     std::to_string(c.wide));
        FrameOptions o;
        o.shared_gather_visits = c.shared;
        o.wide_gather_visits = c.wide;
        const ImageDiff d = compare(renderer.render_frame(o).image, reference, 1e-5, 1e-6);
        EXPECT_EQ(d.outside_fraction, 0.0) << "max " << d.max_abs;
        EXPECT_GT(d.mean, 0.0);
        counts = renderer.read_shared_gathers().value();
        EXPECT_EQ(counts.narrow > 0u, c.wide > 0u) << counts.narrow << " narrow";
        EXPECT_EQ(counts.wide > 0u, c.wide < UINT32_MAX) << counts.wide << " wide";
      }
    }
  }
}

TEST_F(GlPipelineTest, RefusesAPhotonMapBeyondTheLimitsBeforeAllocating) {
  Scene scene = small_scene(8192);  // 64M photons: 2 GiB of map
  RenderSettings settings = small_settings(scene, GATHER_VOXEL);
  try {
    Renderer renderer(scene, settings);
    if (device().max_storage_block_size >= (int64_t(1) << 31)) GTEST_SKIP() << "a large GPU";
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("67108864 photons"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("GL_MAX_"), std::string::npos) << e.what();
  }
  Scene ok = small_scene();
  RenderSettings huge_image = small_settings(ok, GATHER_VOXEL, 100000, 10);
  EXPECT_THROW(Renderer(ok, huge_image), InputError);
}

}  // namespace
}  // namespace caustics::gl
