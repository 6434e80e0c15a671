// Caustics that stay right at any scale (docs/scene-format.md, "Scale"): photons and camera rays
// from far away, and the same scene at other sizes. Each test checks optics against what the
// geometry says, not the code against itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/scene.h"
#include "cpu/pipeline.h"
#include "shared/trace.h"
#include "test_scenes.h"

using namespace caustics;

namespace {

using test_scenes::glass_over_floor;
using test_scenes::scaled;

std::vector<Photon> trace(const Scene& scene) {
  RenderSettings s;
  FrameParams frame = make_frame_params(scene, s, make_voxel_grid(scene, s.eps, s.max_voxels));
  return cpu::trace_photons(cpu::scene_buffers(scene, frame), 2);
}

// Caustic irradiance at `p` from the scene's voxel photon map with gather radius eps.
double caustic_at(const Scene& scene, float eps, vec3 p) {
  RenderSettings s;
  s.eps = eps;
  SceneBuffers b = cpu::scene_buffers(scene, make_frame_params(scene, s, initial_grid(scene, s)));
  std::vector<Photon> map = cpu::trace_photons(b, 2);
  vec3 lo, hi;
  cpu::stored_photon_box(map, lo, hi);
  VoxelGrid grid = photon_voxel_grid(scene, lo, hi, eps, s.max_voxels);
  EXPECT_EQ(grid.fit, GRID_FIT_EXACT);
  b.frame.grid_origin = grid.origin;
  b.frame.cell = grid.cell;
  b.frame.grid_dims = grid.dims;
  cpu::SortedMap sorted = cpu::sort_by_voxel(map, grid, 2);
  cpu::VoxelArray voxels = cpu::build_voxel_array(sorted.keys, grid.cell_count(), 2);
  b.photons = sorted.photons.data();
  b.voxels = voxels.data();
  b.frame.photon_count = sorted.valid_count;
  return caustic_irradiance(b, p).x;
}

}  // namespace

// Light that passes through a sphere, or a lone blob (a sphere too), leaves it after exactly
// two refractions: inside a sphere a ray meets the surface at the angle it entered at, so it
// cannot be totally reflected. A box lit through its top face only leaves through its bottom.
// A hit point off the surface by more than the secondary ray's offset adds a bounce or loses
// one, which is what a float hit point from 10^3 units away did.
TEST(Scale, PhotonsThroughASphereABoxOrABlobBounceExactlyTwice) {
  for (uint type : {SHAPE_SPHERE, SHAPE_BOX, SHAPE_METABALLS}) {
    for (float height : {1e2f, 1e3f, 1e4f, 1e5f}) {
      // The box's aim stays inside its top face, so that no photon meets a side wall.
      Scene scene = glass_over_floor(type, 1.5f, height, type == SHAPE_BOX ? 0.9f : 1.0f, 128);
      uint stored = 0, two = 0;
      for (const Photon& p : trace(scene)) {
        if (!(p.flags & PHOTON_VALID)) continue;
        stored++;
        two += ((p.flags >> 8) & 255u) == 2u;
      }
      // The sphere (and blob) catch about pi/4 of the square's photons; the box all of them.
      EXPECT_GT(stored, type == SHAPE_BOX ? 16000u : 8000u) << "shape " << type << " at " << height;
      EXPECT_EQ(two, stored) << "shape " << type << ", light " << height << " units up";
    }
  }
}

// A ball lens (n = 1.5, R = 1) focuses parallel light nR / (2 (n - 1)) = 1.5 below its centre.
// From a point u units from the centre the image lies v below it, 1/u + 1/v = 1/f (a ball lens's
// principal planes pass through its centre). With the floor there and the light's power scaled
// with the square of its distance, the irradiance at the focus is the same from 10^2 to 10^4
// units away.
TEST(Scale, BallLensPutsTheSameIrradianceAtItsFocusFromAnyDistance) {
  const float f = 1.5f;
  double reference = 0;
  for (float height : {1e4f, 1e2f, 1e3f, 3e3f}) {
    const float u = height - 1.5f;
    const float v = 1.0f / (1.0f / f - 1.0f / u);
    Scene scene = glass_over_floor(SHAPE_SPHERE, 1.5f, height, 0.25f, 256);
    scene.shapes[0].p0.w = 1.5f - v;  // the floor through the focus
    double e = caustic_at(scene, 0.01f, vec3(0.0f, 1.5f - v, 0.0f));
    if (reference == 0) {
      reference = e;
      // The paraxial light of the 0.5 x 0.5 aim, 1 W per unit area, focused to a spot that
      // spherical aberration widens: many times the incident irradiance.
      ASSERT_GT(reference, 50.0);
      continue;
    }
    EXPECT_NEAR(e / reference, 1.0, 0.05) << "light " << height << " units up";
  }
}

// The same scene at a hundred times and a hundredth of its size renders the same picture
// (lengths, eps, bounds and the light's distance scaled; power by the square): analytic shapes,
// a prism, a mirror mesh (the ring) and meshes that touch (the glass of water's interfaces).
TEST(Scale, TheSameSceneAtAnotherScaleRendersTheSameImage) {
  // (Not rect-light: its shadow rays are jittered by a hash of the shaded point's bits, so at
  // another scale they draw other noise, 0.5% of the mean.)
  for (const char* name : {"metaballs", "ball-lens", "mirror", CAUSTICS_SOURCE_DIR "/scenes/prism.json",
                           CAUSTICS_SOURCE_DIR "/scenes/ring.json",
                           CAUSTICS_SOURCE_DIR "/scenes/glass-of-water.json"}) {
    Scene base = load_scene(name);
    set_photon_grid(base, 96, 96);
    RenderSettings settings;
    settings.image_width = 96;
    settings.image_height = 54;
    settings.eps = base.defaults.eps;
    FrameResult want = cpu::render_frame(base, settings, 2);
    double mean = 0;
    for (const vec3& p : want.image.pixels) mean += p.x + p.y + p.z;
    mean /= 3.0 * double(want.image.pixels.size());
    ASSERT_GT(mean, 0.0);
    for (float k : {100.0f, 0.01f}) {
      Scene big = scaled(base, k);
      RenderSettings s = settings;
      s.eps = big.defaults.eps;
      FrameResult got = cpu::render_frame(big, s, 2);
      EXPECT_EQ(got.stored, want.stored) << name << " x" << k;
      double diff = 0;
      for (size_t i = 0; i < got.image.pixels.size(); ++i) {
        vec3 d = abs(got.image.pixels[i] - want.image.pixels[i]);
        diff += d.x + d.y + d.z;
      }
      diff /= 3.0 * double(got.image.pixels.size());
      EXPECT_LT(diff / mean, 2e-3) << name << " x" << k;
    }
  }
}

// An open floor carries a ball's caustic outside the scene's bounds (scenes/open-floor.json: no
// bounds given, so they are the ball's box). The grid laid over the photons keeps every photon
// the brute-force gather sees, so the three gathers agree; the paper's fixed grid over the
// bounds loses the caustic, and says so.
TEST(Grid, AnOpenFloorsCausticIsGatheredByAllThreeMethods) {
  Scene scene = load_scene(std::string(CAUSTICS_SOURCE_DIR) + "/scenes/open-floor.json");
  set_photon_grid(scene, 64, 64);
  RenderSettings s = default_settings(scene);
  s.image_width = 64;
  s.image_height = 36;
  s.gather = GATHER_NONE;
  const Image direct = cpu::render_frame(scene, s, 2).image;
  Image images[3];
  for (uint g : {GATHER_BRUTE, GATHER_LEXICOGRAPHIC, GATHER_VOXEL}) {
    s.gather = g;
    FrameResult r = cpu::render_frame(scene, s, 2);
    images[g] = r.image;
    if (g == GATHER_VOXEL) {
      EXPECT_LT(r.outside.power_share, 1e-2) << r.outside.photons << " photons left out";
      EXPECT_GT(r.stored, 1000u);
    }
  }
  double caustic = 0, worst = 0;
  for (size_t i = 0; i < direct.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      caustic += std::max(0.0f, images[GATHER_BRUTE].pixels[i][c] - direct.pixels[i][c]);
      const double want = images[GATHER_BRUTE].pixels[i][c];
      for (uint g : {GATHER_LEXICOGRAPHIC, GATHER_VOXEL})
        worst = std::max(worst, std::abs(images[g].pixels[i][c] - want) / std::max(1.0, want));
    }
  }
  EXPECT_GT(caustic, 1.0);  // the caustic is there to agree on
  // The voxel gather leaves out the few photons that landed hundreds of units away (outside
  // the picture); everything in it agrees to float rounding.
  EXPECT_LT(worst, 1e-4);

  // The hashed grid has cells of side eps everywhere: it leaves out none, even hundreds of
  // units away, and gives brute force's image.
  s.grid = GRID_HASHED;
  s.gather = GATHER_VOXEL;
  FrameResult hashed = cpu::render_frame(scene, s, 2);
  EXPECT_EQ(hashed.outside.photons, 0u);
  EXPECT_TRUE(hashed.grid.hashed());
  EXPECT_TRUE(grid_warning(hashed.grid, s.eps, hashed.outside).empty());
  double hashed_worst = 0;
  for (size_t i = 0; i < direct.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double want = images[GATHER_BRUTE].pixels[i][c];
      hashed_worst =
          std::max(hashed_worst, std::abs(hashed.image.pixels[i][c] - want) / std::max(1.0, want));
    }
  EXPECT_LT(hashed_worst, 1e-4);

  s.grid = GRID_BOUNDS;
  FrameResult fixed = cpu::render_frame(scene, s, 2);
  EXPECT_GT(fixed.outside.power_share, 0.99);  // all of the caustic is beyond the ball's box
  EXPECT_FALSE(grid_warning(fixed.grid, s.eps, fixed.outside).empty());
}

// A box of photons too large for the limit grows the cells (the gather stays exact), and one
// far too large is cut down around the bounds, the widest part that fits.
TEST(Grid, PhotonGridGrowsItsCellsThenCutsTheBoxDown) {
  Scene scene = load_scene("ball-lens");  // bounds [-4, 4] x [0, 8] x [-4, 4]
  VoxelGrid exact = photon_voxel_grid(scene, vec3(-1.0f), vec3(1.0f), 0.1f, 1u << 20);
  EXPECT_EQ(exact.fit, GRID_FIT_EXACT);
  EXPECT_FLOAT_EQ(exact.cell, 0.1f);
  EXPECT_EQ(exact.dims, uvec3(21u));  // 2 units and a thousandth on each side
  VoxelGrid grown = photon_voxel_grid(scene, vec3(-1.0f), vec3(1.0f), 0.1f, 4096);
  EXPECT_EQ(grown.fit, GRID_FIT_GREW);
  EXPECT_LE(grown.cell_count(), 4096u);
  EXPECT_GT(grown.cell, 0.1f);
  EXPECT_LE(grown.cell, GRID_MAX_GROWTH * 0.1f);
  VoxelGrid cut = photon_voxel_grid(scene, vec3(-1e4f, 0.0f, -1.0f), vec3(1e4f, 0.0f, 1.0f), 0.1f,
                                    1u << 20);
  EXPECT_TRUE(cut.clipped());
  EXPECT_LE(cut.cell_count(), uint64_t(1) << 20);
  EXPECT_LE(cut.cell, GRID_MAX_GROWTH * 0.1f);
  // It still covers the bounds in x, and the photons' own extent in z.
  EXPECT_LE(cut.origin.x, -4.0f);
  EXPECT_GE(cut.origin.x + float(cut.dims.x) * cut.cell, 4.0f);
  EXPECT_LE(cut.origin.z, -1.0f);
  EXPECT_GE(cut.origin.z + float(cut.dims.z) * cut.cell, 1.0f);
  // No photon: one cell, nothing to grow.
  VoxelGrid empty = photon_voxel_grid(scene, vec3(1.0f), vec3(-1.0f), 0.1f, 1u << 20);
  EXPECT_EQ(empty.cell_count(), 1u);
}
