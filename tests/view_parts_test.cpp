// The viewer's parts, without a window: the orbit camera and the blobs' animation (plain
// math), then, in the shared headless GL context, what the viewer adds to gl::Renderer (moving
// the scene and resizing without re-creating it, frames that wait for nothing) and its display
// pass (the tone map the window shows against the one a screenshot is written with).
#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "gl/backend.h"
#include "gl_testing.h"
#include "view/animation.h"
#include "view/display.h"
#include "view/orbit_camera.h"
#include "view/viewer.h"

namespace caustics::view {
namespace {

void expect_near(vec3 a, vec3 b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

// ---- Camera ----------------------------------------------------------------------------------

TEST(OrbitCamera, KeepsTheScenesView) {
  const CameraDesc desc = load_scene("metaballs").camera;
  const CameraDesc back = OrbitCamera(desc).desc();
  expect_near(back.position, desc.position, 1e-5f);
  expect_near(back.target, desc.target, 0.0f);
  EXPECT_EQ(back.fov_y_degrees, desc.fov_y_degrees);
}

TEST(OrbitCamera, OrbitsAtItsDistanceAndStopsShortOfThePoles) {
  OrbitCamera camera(load_scene("metaballs").camera);
  const CameraDesc start = camera.desc();
  camera.orbit(1.0f, 0.3f);
  EXPECT_NEAR(length(camera.desc().position - start.target), camera.distance(), 1e-4f);
  camera.orbit(-1.0f, -0.3f);
  expect_near(camera.desc().position, start.position, 1e-4f);
  camera.orbit(0.0f, 10.0f);  // over the top: held below it, so up and the view stay apart
  const vec3 view = normalize(camera.desc().target - camera.desc().position);
  EXPECT_LT(std::abs(view.y), 0.9999f);
  EXPECT_NO_THROW(make_camera(camera.desc(), 64, 36));
}

TEST(OrbitCamera, PansTargetAndCameraTogetherAndZoomsTowardsTheTarget) {
  OrbitCamera camera(load_scene("metaballs").camera);
  const CameraDesc start = camera.desc();
  camera.pan(0.5f, 0.0f);
  const CameraDesc panned = camera.desc();
  expect_near(panned.position - panned.target, start.position - start.target, 1e-4f);
  EXPECT_NEAR(panned.target.y, start.target.y, 1e-5f);  // sideways: along the horizontal right
  // Half a view height: tan(fov / 2) * distance.
  const float half_height =
      camera.distance() * std::tan(0.5f * start.fov_y_degrees * 3.14159265f / 180.0f);
  EXPECT_NEAR(length(panned.target - start.target), half_height, 1e-4f);
  const float distance = camera.distance();
  camera.zoom(2.0f);
  EXPECT_NEAR(camera.distance(), distance / 2.0f, 1e-5f);
  expect_near(normalize(camera.desc().position - camera.target()),
              normalize(panned.position - panned.target), 1e-5f);
}

// ---- Animation -------------------------------------------------------------------------------

TEST(BlobAnimation, StartsAtRestAndDriftsWithinItsReach) {
  Scene scene = load_scene("metaballs");
  const Scene rest = scene;
  BlobAnimation animation(scene);
  ASSERT_GT(animation.reach(), 0.0f);
  animation.apply(0.0f, scene);
  for (size_t i = 0; i < rest.blobs.size(); ++i)
    expect_near(scene.blobs[i].center, rest.blobs[i].center, 1e-6f);
  float moved = 0.0f;
  for (float t = 0.5f; t < 60.0f; t += 0.5f) {
    animation.apply(t, scene);
    for (size_t i = 0; i < rest.blobs.size(); ++i) {
      const float d = length(scene.blobs[i].center - rest.blobs[i].center);
      EXPECT_LE(d, animation.reach() + 1e-5f);
      moved = std::max(moved, d);
    }
  }
  EXPECT_GT(moved, 0.5f * animation.reach());  // they do part and merge, not just tremble
}

TEST(BlobAnimation, TheMetaballsBoxFollowsTheBlobs) {
  Scene scene = load_scene("metaballs");
  BlobAnimation animation(scene);
  animation.apply(7.0f, scene);
  const Shape& metaballs = scene.shapes.back();
  ASSERT_EQ(metaballs.type, SHAPE_METABALLS);
  vec3 lo;
  vec3 hi;
  metaball_box(scene.blobs.data() + metaballs.first, metaballs.count, metaballs.p0.w, lo, hi);
  EXPECT_EQ(vec3(metaballs.p0), lo);
  EXPECT_EQ(vec3(metaballs.p1), hi);
  Scene still = load_scene("metaballs");
  EXPECT_NE(vec3(still.shapes.back().p0), lo) << "the blobs moved, and their box with them";
}

TEST(BlobAnimation, FreezeBoundsGrowsDerivedBoundsOnly) {
  Scene given = load_scene("metaballs");  // its file gives the room's bounds
  const vec3 before = given.bounds_min;
  freeze_bounds(given, 1.0f);
  expect_near(given.bounds_min, before, 0.0f);

  Scene derived = load_scene(CAUSTICS_SOURCE_DIR "/scenes/absorption.json");  // gives none
  ASSERT_FALSE(derived.has_bounds);
  const vec3 lo = derived.bounds_min;
  freeze_bounds(derived, 0.5f);
  EXPECT_TRUE(derived.has_bounds);
  expect_near(derived.bounds_min, lo - vec3(0.5f), 1e-6f);
  finalize_scene(derived);  // stays as frozen
  expect_near(derived.bounds_min, lo - vec3(0.5f), 1e-6f);
}

// ---- What the viewer adds to the renderer ---------------------------------------------------

// The viewer's device: the GL backend in the test's current context, as caustics-view opens it.
class ViewGlTest : public gl::testing::GlTest {
 protected:
  void SetUp() override {
    gl::testing::GlTest::SetUp();
    if (!IsSkipped() && !HasFatalFailure())
      view_device = open_device({.backend = Backend::gl, .use_current_context = true});
  }
  std::unique_ptr<Device> view_device;
};

Scene small_scene() {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, 48, 48);
  return scene;
}

RenderSettings small_settings(const Scene& scene, uint w = 40, uint h = 24) {
  RenderSettings s = default_settings(scene);
  s.image_width = w;
  s.image_height = h;
  return s;
}

void expect_same_image(const Image& a, const Image& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  double diff = 0.0, sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      diff += std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
      sum += std::abs(double(b.pixels[i][c]));
    }
  }
  EXPECT_LE(diff, 1e-6 * sum) << "mean difference " << diff / double(a.pixels.size());
}

TEST_F(ViewGlTest, UpdateRendersWhatANewRendererRenders) {
  Scene scene = small_scene();
  const RenderSettings first = small_settings(scene);
  gl::Renderer renderer(scene, first);
  renderer.render_frame();

  // Move the blobs and the light, turn the camera, change the kernel, depth and size.
  BlobAnimation(scene).apply(3.0f, scene);
  scene.lights[0].position += vec3(0.4f, -0.5f, 0.2f);
  OrbitCamera camera(scene.camera);
  camera.orbit(0.4f, 0.1f);
  scene.camera = camera.desc();
  RenderSettings next = small_settings(scene, 36, 30);
  next.kernel = KERNEL_SMOOTHSTEP;
  next.max_depth = 3;
  ASSERT_TRUE(renderer.accepts(scene, next));
  renderer.update(scene, next);
  const Image updated = renderer.render_frame().image;
  expect_same_image(updated, gl::Renderer(scene, next).render_frame().image);
}

TEST_F(ViewGlTest, AcceptsOnlyWhatItsAllocationsFit) {
  Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  gl::Renderer renderer(scene, s);
  EXPECT_TRUE(renderer.accepts(scene, s));
  // A frame lays its own grid over its photons (GRID_PHOTONS), within the capacity: eps may
  // change, the capacity may not.
  RenderSettings other_eps = s;
  other_eps.eps = 0.05f;
  EXPECT_TRUE(renderer.accepts(scene, other_eps));
  RenderSettings other_limit = s;
  other_limit.max_voxels = s.max_voxels / 2;
  EXPECT_FALSE(renderer.accepts(scene, other_limit));
  // The paper's grid over the bounds is sized by eps.
  RenderSettings b = s;
  b.grid = GRID_BOUNDS;
  gl::Renderer bounds_renderer(scene, b);
  EXPECT_TRUE(bounds_renderer.accepts(scene, b));
  other_eps.grid = GRID_BOUNDS;
  EXPECT_FALSE(bounds_renderer.accepts(scene, other_eps));
  RenderSettings over_limit = b;
  over_limit.eps = 0.001f;  // a grid over --max-voxels: not accepted, and no throw
  EXPECT_FALSE(bounds_renderer.accepts(scene, over_limit));
  EXPECT_FALSE(renderer.accepts(scene, b));  // another grid mode
  Scene more_photons = scene;
  set_photon_grid(more_photons, 64, 64);
  EXPECT_FALSE(renderer.accepts(more_photons, s));
  EXPECT_THROW(renderer.update(more_photons, s), InputError);
}

TEST_F(ViewGlTest, SubmittedFramesReportTheirTimesLater) {
  Scene scene = small_scene();
  gl::Renderer renderer(scene, small_settings(scene));
  EXPECT_FALSE(renderer.poll_times());  // nothing submitted
  for (int i = 0; i < 3; ++i) renderer.submit_frame();
  glFinish();
  const std::optional<PassTimes> times = renderer.poll_times();
  ASSERT_TRUE(times);
  EXPECT_GT(times->total_ms, 0.0);
  EXPECT_GE(times->total_ms + 1e-9, times->trace_ms + times->render_ms);
  EXPECT_FALSE(renderer.poll_times());  // each frame's times once
  // A synchronous frame after submitted ones still reports its own times.
  EXPECT_GT(renderer.render_frame().total_ms, 0.0);
  EXPECT_FALSE(renderer.poll_times());
}

TEST_F(ViewGlTest, TheWindowShowsWhatAScreenshotSaves) {
  Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  gl::Renderer renderer(scene, s);
  const Image image = renderer.render_frame().image;
  Display display;
  const OffscreenTarget target(uvec2(s.image_width, s.image_height));
  const float exposure = 1.7f;
  display.show(renderer.image_texture(), uvec2(s.image_width, s.image_height), exposure,
               target.framebuffer.id());

  const size_t n = size_t(s.image_width) * s.image_height;
  std::vector<unsigned char> ldr(n * 4), shown(n * 4);
  glGetTextureImage(display.texture(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(ldr.size()),
                    ldr.data());
  glGetTextureImage(target.color.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(shown.size()),
                    shown.data());
  int worst = 0;
  for (uint y = 0; y < s.image_height; ++y) {
    for (uint x = 0; x < s.image_width; ++x) {
      const size_t i = size_t(y) * s.image_width + x;
      // The framebuffer's row 0 is the bottom: the blit turned the image upright.
      const size_t flipped = size_t(s.image_height - 1 - y) * s.image_width + x;
      for (int c = 0; c < 3; ++c) {
        const int expected = tonemap_srgb8(image.pixels[i][c], exposure);
        worst = std::max(worst, std::abs(int(ldr[i * 4 + c]) - expected));
        EXPECT_EQ(shown[flipped * 4 + c], ldr[i * 4 + c]);
      }
    }
  }
  EXPECT_LE(worst, 1) << "8-bit codes apart from core/image.cpp's tone map";
}

TEST_F(ViewGlTest, AFailedChangeLeavesTheViewerAsItWas) {
  ViewSettings settings;
  settings.photons = uvec2(32u, 32u);
  settings.render = small_settings(small_scene());
  Viewer viewer(settings, uvec2(32u, 20u), *view_device);
  ViewSettings bad = viewer.settings();
  bad.render.grid = GRID_BOUNDS;
  bad.render.eps = 0.001f;  // the bounds' voxel grid over the limit
  EXPECT_THROW(viewer.apply(bad), InputError);
  EXPECT_EQ(viewer.settings().render.eps, settings.render.eps);
  bad = viewer.settings();
  bad.scene = "no-such-scene";
  EXPECT_THROW(viewer.apply(bad), InputError);
  EXPECT_EQ(viewer.settings().scene, "metaballs");
  bad = viewer.settings();
  bad.render.gather = GATHER_LEXICOGRAPHIC;
  bad.pipeline.sort = SortMethod::counting;
  EXPECT_THROW(viewer.apply(bad), InputError);

  ViewSettings good = viewer.settings();
  good.photons = uvec2(40u, 24u);
  good.render.eps = 0.06f;
  viewer.apply(good);
  EXPECT_EQ(viewer.photons_emitted(), 40u * 24u);
  const OffscreenTarget target(uvec2(32u, 20u));
  viewer.frame(0.1f, uvec2(32u, 20u), target.framebuffer.id());

  // Another scene: its own photon grid, camera and light.
  viewer.camera().orbit(1.0f, 0.0f);
  viewer.light_offset = vec3(1.0f);
  ViewSettings other = viewer.settings();
  other.scene = "ball-lens";
  other.photons = uvec2(0u);
  viewer.apply(other);
  const Scene ball_lens = load_scene("ball-lens");
  EXPECT_EQ(viewer.photons_emitted(), emitted_photon_count(ball_lens));
  EXPECT_EQ(viewer.settings().photons,
            uvec2(ball_lens.lights[0].grid_x, ball_lens.lights[0].grid_y));
  expect_near(viewer.camera().desc().position, ball_lens.camera.position, 1e-4f);
  expect_near(viewer.light_position(), ball_lens.lights[0].position, 0.0f);
  viewer.frame(0.1f, uvec2(32u, 20u), target.framebuffer.id());
  EXPECT_NO_THROW(gl::throw_gl_errors("a viewer frame"));
}

#ifdef CAUSTICS_HAVE_INTEROP
// The panel's OpenCL switch: the OpenCL engine takes passes 2-3 (and a new one when the renderer
// is remade), a choice it cannot take leaves the viewer as it was, and off gives the GL engine.
TEST_F(ViewGlTest, TheOpenClEngineComesAndGoes) {
  ViewSettings settings;
  settings.photons = uvec2(32u, 32u);
  settings.render = small_settings(small_scene());
  Viewer viewer(settings, uvec2(32u, 20u), *view_device);
  const OffscreenTarget target(uvec2(32u, 20u));
  EXPECT_EQ(viewer.engine_description(), "GL engine");
  ViewSettings cl = viewer.settings();
  cl.pipeline.sort_engine = SortEngine::opencl;
  cl.pipeline.handover = HandoverPath::staged;  // every machine has it
  try {
    viewer.apply(cl);
  } catch (const RuntimeError& e) {
    if (std::getenv("CI") == nullptr) GTEST_SKIP() << e.what();
    throw;
  }
  EXPECT_NE(viewer.engine_description().find("opencl counting"), std::string::npos)
      << viewer.engine_description();
  viewer.frame(0.1f, uvec2(32u, 20u), target.framebuffer.id());
  cl.photons = uvec2(40u, 24u);  // a new renderer, and with it a new builder
  viewer.apply(cl);
  viewer.frame(0.1f, uvec2(32u, 20u), target.framebuffer.id());
  EXPECT_EQ(viewer.photons_emitted(), 40u * 24u);

  ViewSettings bad = viewer.settings();
  bad.render.gather = GATHER_BRUTE;
  EXPECT_THROW(viewer.apply(bad), InputError);
  bad = viewer.settings();
  bad.pipeline.handover = HandoverPath::gl_sharing;  // PoCL and NVIDIA offer none
  if (viewer.engine_description().find("NVIDIA") != std::string::npos ||
      viewer.engine_description().find("pthread") != std::string::npos) {
    EXPECT_THROW(viewer.apply(bad), InputError);
  }
  EXPECT_NE(viewer.engine_description().find("staged"), std::string::npos);
  EXPECT_EQ(viewer.settings().render.gather, uint(GATHER_VOXEL));

  ViewSettings off = viewer.settings();
  off.pipeline = PipelineOptions{};
  viewer.apply(off);
  EXPECT_EQ(viewer.engine_description(), "GL engine");
  viewer.frame(0.1f, uvec2(32u, 20u), target.framebuffer.id());
  EXPECT_NO_THROW(gl::throw_gl_errors("a viewer frame"));
}
#endif

}  // namespace
}  // namespace caustics::view
