// The Renderer interface (src/render) on every backend this build has, written once (TEST_P):
// each backend's image is the CPU reference's, a renderer that update()s gives what a new one
// gives, submitted frames report their times, and each backend refuses what it cannot run with
// the setting named. Then the names table (core/names.h) and the CLI's mapping of settings to
// flags (src/cli).
//
// Tolerances as tests/gl_pipeline_test.cpp's: against the CPU reference the mean absolute
// difference under 0.2% of the mean and 99% of the channels within 1% (+0.001); frames of one
// backend on the same photons (another gather, a moved and moved-back scene) 1e-4 relative, the
// rounding of summing in another order.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>

#include "cli/options.h"
#include "core/error.h"
#include "core/names.h"
#include "cpu/pipeline.h"
#include "render/progressive.h"
#include "render/renderer.h"
#ifdef CAUSTICS_HAVE_GL
#include "gl/backend.h"
#endif
#ifdef CAUSTICS_HAVE_OPENCL
#include "cl/device.h"
#endif

namespace caustics {
namespace {

Scene small_scene(uint grid = 48) {
  Scene scene = load_scene("metaballs");
  set_photon_grid(scene, grid, grid);
  return scene;
}

RenderSettings small_settings(const Scene& scene, uint gather = GATHER_VOXEL) {
  RenderSettings s = default_settings(scene);
  s.image_width = 40;
  s.image_height = 24;
  s.gather = gather;
  return s;
}

struct Diff {
  double mean_abs = 0, mean = 0, outside = 0, max_abs = 0;
};

Diff compare(const Image& a, const Image& b, double rel, double abs) {
  Diff d;
  size_t n = 0, outside = 0;
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i) {
    for (int c = 0; c < 3; ++c, ++n) {
      const double e = std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
      d.mean_abs += e;
      d.mean += std::abs(double(b.pixels[i][c]));
      d.max_abs = std::max(d.max_abs, e);
      outside += e > rel * std::abs(double(b.pixels[i][c])) + abs;
    }
  }
  d.mean_abs /= double(std::max<size_t>(n, 1));
  d.mean /= double(std::max<size_t>(n, 1));
  d.outside = double(outside) / double(std::max<size_t>(n, 1));
  return d;
}

void expect_same_frame(const Image& a, const Image& b) {
  const Diff d = compare(a, b, 1e-4, 1e-6);
  EXPECT_EQ(d.outside, 0.0) << "max " << d.max_abs;
}

// The setting a SettingError names, or "" where `f` throws none.
template <class F>
std::string refused_setting(F&& f) {
  try {
    f();
  } catch (const SettingError& e) {
    return e.setting();
  }
  return "";
}

std::vector<Backend> built_backends() {
  std::vector<Backend> b = {Backend::cpu};
#ifdef CAUSTICS_HAVE_GL
  b.push_back(Backend::gl);
#endif
  return b;
}

// Opens `backend`, or (no GL context here) fails the test under CI and CAUSTICS_REQUIRE_GL and
// skips it elsewhere. Called from SetUp(), whose test body then does not run.
void open_or_skip(Backend backend, std::unique_ptr<Device>& device) {
  try {
    device = open_device({.backend = backend, .threads = 2});
  } catch (const RuntimeError& e) {
    if (std::getenv("CI") != nullptr || std::getenv("CAUSTICS_REQUIRE_GL") != nullptr)
      FAIL() << e.what();
    GTEST_SKIP() << e.what();
  }
}

class RendererTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override { open_or_skip(GetParam(), device); }
  std::unique_ptr<Device> device;
};

// The GL backend's own choices.
class GlRendererTest : public ::testing::Test {
 protected:
  void SetUp() override { open_or_skip(Backend::gl, device); }
  std::unique_ptr<Device> device;
};

TEST_P(RendererTest, TheImageIsTheCpuReferences) {
  const Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
  const FrameResult r = renderer->render_frame();
  const FrameResult reference = cpu::render_frame(scene, s, 2);
  const Diff d = compare(r.image, reference.image, 0.01, 0.001);
  EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
  EXPECT_LT(d.outside, 0.01);
  EXPECT_GT(d.mean, 0.0);
  EXPECT_EQ(r.emitted, 48u * 48u);
  EXPECT_NEAR(double(r.stored), double(reference.stored), 0.01 * reference.stored);
  EXPECT_EQ(r.gathered, r.stored);  // every stored photon is inside the photons' grid
  EXPECT_GT(r.total_ms, 0.0);
  EXPECT_GE(r.total_ms, r.render_ms);
  EXPECT_EQ(renderer->sort_description(), device->backend() == Backend::cpu ? "radix" : "counting");
  EXPECT_GT(renderer->count_voxels_used(), 0u);
  EXPECT_EQ(renderer->read_image().pixels.size(), r.image.pixels.size());
  EXPECT_EQ(device->can_present(), renderer->gl_image_texture() != 0u);
}

// A small pool: a 24 x 24-cell water surface with two wave trains over a floor.
Scene small_pool() {
  Scene scene = load_scene_json(R"({
    "camera": {"position": [0, 2.5, 2.5], "target": [0, 0, 0]},
    "materials": {"floor": {"type": "diffuse", "albedo": 0.7}, "water": {"type": "glass", "ior": 1.33}},
    "shapes": [{"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "floor"},
               {"type": "water", "center": [0, 0.6, 0], "size": [2, 2], "cells": [24, 24],
                "waves": [{"amplitude": 0.03, "wavelength": 0.8},
                          {"amplitude": 0.02, "wavelength": 0.5, "direction": [0.3, 1]}],
                "material": "water"}],
    "lights": [{"type": "point", "position": [0.3, 3, 0.2], "power": 120, "photons": [48, 48],
                "aim": {"center": [0, 0.6, 0], "size": [2, 2], "normal": [0, 1, 0]}}]})",
                                 "small-pool");
  return scene;
}

// Animated water: each frame's vertices and refitted BVH give the CPU reference's image of the
// scene moved to the frame's time, frame after frame, and the frames differ.
TEST_P(RendererTest, MovingWaterIsTheCpuReferencesAtEachTime) {
  const Scene scene = small_pool();
  RenderSettings s = small_settings(scene);
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
  Image first;
  for (float t : {0.0f, 0.37f, 1.1f}) {
    SCOPED_TRACE(t);
    s.time = t;
    renderer->update(scene, s, {});
    const FrameResult r = renderer->render_frame();
    Scene moved = scene;
    animate_scene(moved, t);
    const FrameResult reference = cpu::render_frame(moved, s, 2);
    const Diff d = compare(r.image, reference.image, 0.01, 0.001);
    EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
    EXPECT_LT(d.outside, 0.01);
    if (t == 0.0f) {
      first = r.image;
    } else {
      EXPECT_GT(compare(r.image, first, 0.01, 0.001).outside, 0.05);  // the water moved
      EXPECT_GT(r.animate_ms, 0.0);  // the move and the refit are timed
    }
  }
}

TEST_P(RendererTest, ProgressivePassesAreTheCpuReferencesPasses) {
  // Four passes, each with its own photons, radius and camera offset: the backend's mean is the
  // CPU reference's mean, within the single frame's tolerance.
  const Scene scene = small_scene(32);
  const RenderSettings s = small_settings(scene);
  auto mean_of = [&](Device& d) {
    std::unique_ptr<Renderer> renderer = d.make_renderer(scene, s, {});
    ProgressiveRender passes(*renderer, scene, s, {});
    passes.run({.passes = 4});
    EXPECT_EQ(passes.passes(), 4u);
    return passes.image();
  };
  const Image image = mean_of(*device);
  std::unique_ptr<Device> cpu = open_device({.backend = Backend::cpu, .threads = 2});
  const Image reference = mean_of(*cpu);
  const Diff d = compare(image, reference, 0.01, 0.001);
  EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
  EXPECT_LT(d.outside, 0.01);
  // And the passes are not one frame four times: the mean differs from the first pass.
  std::unique_ptr<Renderer> single = cpu->make_renderer(scene, pass_settings(s, 0, DEFAULT_PPM_ALPHA), {});
  EXPECT_GT(compare(single->render_frame().image, reference, 0.0, 0.0).mean_abs, 1e-3 * d.mean);
}

TEST_P(RendererTest, TheHashedGridGivesTheDenseGridsFrame) {
  // The same photons through the hashed table (4096 slots for 48^2 photons: cells share
  // slots) and through the dense grid over the photons: the same sums, up to their order.
  const Scene scene = small_scene();
  RenderSettings s = small_settings(scene);
  const Image dense = device->make_renderer(scene, s, {})->render_frame().image;
  s.grid = GRID_HASHED;
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
  const FrameResult r = renderer->render_frame();
  EXPECT_TRUE(r.grid.hashed());
  expect_same_frame(r.image, dense);
  // Squeezed into 64 slots by the voxel limit (most columns of a gather share slots), and on
  // the GL backend with every gather shared by a work group (gather_shared.comp's loop).
  RenderSettings tiny = s;
  tiny.max_voxels = 100;
  PipelineOptions shared;
  if (device->backend() == Backend::gl) shared.shared_gather_visits = 0;
  const FrameResult t = device->make_renderer(scene, tiny, shared)->render_frame();
  EXPECT_EQ(t.grid.dims.x, 64u);
  expect_same_frame(t.image, dense);
  // And a smaller radius on the same renderer (progressive passes): the table stays.
  RenderSettings narrow = s;
  narrow.eps = 0.5f * s.eps;
  ASSERT_TRUE(renderer->accepts(scene, narrow, {}));
  renderer->update(scene, narrow, {});
  RenderSettings narrow_dense = narrow;
  narrow_dense.grid = GRID_PHOTONS;
  expect_same_frame(renderer->render_frame().image,
                    device->make_renderer(scene, narrow_dense, {})->render_frame().image);
}

TEST_P(RendererTest, LargerVoxelsGiveTheSameFrame) {
  // Voxels of side 2 eps and 3 eps (each gather walks 2 x 2 x 2 of them), dense and hashed,
  // and on GL with every gather shared by a work group too: the same photons within eps.
  const Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  const Image want = device->make_renderer(scene, s, {})->render_frame().image;
  for (uint grid : {GRID_PHOTONS, GRID_HASHED}) {
    for (float side : {2.0f, 3.0f}) {
      RenderSettings large = s;
      large.grid = grid;
      large.voxel_side = side;
      const FrameResult r = device->make_renderer(scene, large, {})->render_frame();
      EXPECT_GE(r.grid.cell, side * s.eps);
      expect_same_frame(r.image, want);
      if (device->backend() == Backend::gl) {
        PipelineOptions shared;
        shared.shared_gather_visits = 0;
        expect_same_frame(device->make_renderer(scene, large, shared)->render_frame().image, want);
      }
    }
  }
}

TEST_P(RendererTest, ProgressivePassesConvergeToTheStoredReferences) {
  // tests/data/<scene>-96x54.exr: 4096 passes of 256^2 photons on the CPU reference
  // (tools/make-references.sh). 64 passes of 128^2 photons from another seed come within a few
  // percent of it (RMSE over the image's mean radiance), much closer than two passes do, on
  // every backend: the backends converge to the same image.
  for (const char* name : {"metaballs", "glass-sphere"}) {
    SCOPED_TRACE(name);
    Scene scene = load_scene(name);
    set_photon_grid(scene, 128, 128);
    RenderSettings s = default_settings(scene);
    s.image_width = 96;
    s.image_height = 54;
    s.grid = GRID_HASHED;
    s.seed = 3;
    const Image reference =
        read_hdr_image(std::string(CAUSTICS_SOURCE_DIR) + "/tests/data/" + name + "-96x54.exr");
    const double mean = mean_radiance(reference);
    std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
    ProgressiveRender passes(*renderer, scene, s, {});
    passes.run({.passes = 2});
    const double two = rms_difference(passes.image(), reference) / mean;
    passes.run({.passes = 64});
    const double many = rms_difference(passes.image(), reference) / mean;
    EXPECT_LT(many, 0.4 * two) << "2 passes " << two << ", 64 passes " << many;
    EXPECT_LT(many, 0.06);
  }
}

TEST_P(RendererTest, GathersAgreeOnOneRenderer) {
  const Scene scene = small_scene();
  std::unique_ptr<Renderer> renderer =
      device->make_renderer(scene, small_settings(scene, GATHER_NONE), {});
  const Image direct = renderer->render_frame().image;
  Image reference;
  for (uint gather : {GATHER_VOXEL, GATHER_BRUTE, GATHER_LEXICOGRAPHIC, GATHER_VOXEL}) {
    SCOPED_TRACE(names::gathers.name(gather));
    renderer->update(scene, small_settings(scene, gather), {});
    const Image image = renderer->render_frame().image;
    if (reference.pixels.empty()) {
      reference = image;
      EXPECT_GT(compare(reference, direct, 0.0, 0.0).mean_abs, 1e-3) << "a caustic to agree on";
      continue;
    }
    expect_same_frame(image, reference);
  }
}

TEST_P(RendererTest, AnUpdatedRendererGivesWhatANewOneGives) {
  const Scene scene = small_scene();
  Scene moved = scene;
  moved.blobs[0].center += vec3(0.3f, 0.1f, -0.2f);
  moved.camera.position += vec3(0.5f, 0.0f, 0.0f);
  RenderSettings wide = small_settings(scene);
  wide.image_width = 56;
  wide.max_depth = 4;
  ASSERT_TRUE(device->make_renderer(scene, small_settings(scene), {})->accepts(moved, wide, {}));

  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, small_settings(scene), {});
  const Image before = renderer->render_frame().image;
  renderer->update(moved, wide, {});
  const Image after = renderer->render_frame().image;
  expect_same_frame(after, device->make_renderer(moved, wide, {})->render_frame().image);
  EXPECT_GT(compare(after, device->make_renderer(scene, wide, {})->render_frame().image, 0, 0)
                .mean_abs,
            1e-4)
      << "the move shows";
  renderer->update(scene, small_settings(scene), {});
  expect_same_frame(renderer->render_frame().image, before);
}

TEST_P(RendererTest, SubmittedFramesReportTheirTimes) {
  const Scene scene = small_scene();
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, small_settings(scene), {});
  renderer->submit_frame();
  EXPECT_EQ(renderer->read_image().pixels.size(), 40u * 24u);  // waits for the frame
  std::optional<PassTimes> times;
  for (int i = 0; i < 2000 && !times; ++i) {  // the GPU's queries arrive a little later
    times = renderer->poll_times();
    if (!times) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(times.has_value());
  EXPECT_GT(times->render_ms, 0.0);
  EXPECT_GE(times->total_ms, times->render_ms);
  EXPECT_FALSE(renderer->poll_times().has_value()) << "each frame's times once";
}

TEST_P(RendererTest, RefusesWhatTheBackendCannotRunNamingTheSetting) {
  const Scene scene = small_scene();
  const RenderSettings voxel = small_settings(scene);
  const RenderSettings brute = small_settings(scene, GATHER_BRUTE);
  PipelineOptions opencl;
  opencl.sort_engine = SortEngine::opencl;
  PipelineOptions handover;
  handover.handover = HandoverPath::staged;
  EXPECT_EQ(refused_setting([&] { device->check(brute, opencl); }), "sort_engine");
  EXPECT_EQ(refused_setting([&] { device->check(voxel, handover); }), "handover");
  PipelineOptions raster;
  raster.raster = true;
  PipelineOptions counting;
  counting.sort = SortMethod::counting;
  if (device->backend() == Backend::cpu) {
    EXPECT_EQ(refused_setting([&] { device->check(voxel, raster); }), "raster");
    EXPECT_EQ(refused_setting([&] { device->check(voxel, counting); }), "sort");
  } else {
    EXPECT_EQ(refused_setting([&] { device->check(voxel, raster); }), "");
    EXPECT_EQ(refused_setting([&] {
                device->check(small_settings(scene, GATHER_LEXICOGRAPHIC), counting);
              }),
              "sort");
    opencl.raster = true;
    EXPECT_EQ(refused_setting([&] { device->check(voxel, opencl); }), "raster");
  }
  // make_renderer and update check the same, before anything changes.
  EXPECT_EQ(refused_setting([&] { device->make_renderer(scene, brute, handover); }), "handover");
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, voxel, {});
  EXPECT_EQ(refused_setting([&] { renderer->update(scene, voxel, handover); }), "handover");
  EXPECT_EQ(renderer->render_frame().image.pixels.size(), 40u * 24u);
}

#ifdef CAUSTICS_HAVE_OPENCL
// Passes 2-3 by the OpenCL engine: the CPU reference's map through the host, or GL's through the
// staged handover (every machine has it); the same frame as the backend's own engine.
TEST_P(RendererTest, TheOpenClEngineGivesTheNativeFrame) {
  if (cl::list_devices().empty()) {
    if (std::getenv("CI") != nullptr) FAIL() << "no OpenCL platform";
    GTEST_SKIP() << "no OpenCL platform";
  }
  const Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
  const FrameResult native = renderer->render_frame();
  PipelineOptions opencl;
  opencl.sort_engine = SortEngine::opencl;
  if (device->backend() == Backend::gl) opencl.handover = HandoverPath::staged;
  for (SortMethod sort : names::sorts.values()) {
    SCOPED_TRACE(name_of(sort));
    opencl.sort = sort;
    renderer->update(scene, s, opencl);
    const FrameResult r = renderer->render_frame();
    expect_same_frame(r.image, native.image);
    EXPECT_EQ(renderer->count_voxels_used(), native.voxels_used);
    EXPECT_NE(renderer->sort_description().find(std::string("opencl ") + name_of(sort)),
              std::string::npos)
        << renderer->sort_description();
    ASSERT_TRUE(renderer->engine_report().has_value());
    EXPECT_FALSE(renderer->engine_report()->device.empty());
  }
  std::vector<std::string> notes;
  std::string why;
  EXPECT_FALSE(device->engine_variants(opencl, notes, why).empty()) << why;
}
#endif

INSTANTIATE_TEST_SUITE_P(Backends, RendererTest, ::testing::ValuesIn(built_backends()),
                         [](const ::testing::TestParamInfo<Backend>& p) {
                           return std::string(name_of(p.param));
                         });

#ifdef CAUSTICS_HAVE_GL
// The GL backend's deferred gather (gl/shaders/gather.comp, gather_shared.comp) gives the frame of
// the gather made inside the ray trees, whichever gathers a work group shares: none, all of
// them, or those over a few photons. In the paper's scene and in the focused caustic of the
// glass sphere, where one gather visits most of the map, with each gather.
TEST_F(GlRendererTest, TheDeferredGatherGivesTheInlineFrameWhicheverGathersAreShared) {
  for (const char* name : {"metaballs", "glass-sphere"}) {
    Scene scene = load_scene(name);
    set_photon_grid(scene, 64, 64);
    for (uint gather : {GATHER_VOXEL, GATHER_LEXICOGRAPHIC, GATHER_BRUTE}) {
      SCOPED_TRACE(std::string(name) + ", " + names::gathers.name(gather));
      RenderSettings s = small_settings(scene, gather);
      s.image_width = 64;
      s.image_height = 36;
      PipelineOptions inline_gather;
      inline_gather.deferred_gather = false;
      std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, inline_gather);
      const Image reference = renderer->render_frame().image;
      RenderSettings direct = s;
      direct.gather = GATHER_NONE;
      EXPECT_GT(compare(reference, cpu::render_frame(scene, direct, 2).image, 0.0, 0.0).mean_abs,
                1e-4)
          << "a caustic to agree on";
      // Gathers by one invocation each, by narrow groups, by wide groups, and some each way.
      for (auto [shared, wide] : {std::pair{UINT32_MAX, 0u}, std::pair{0u, UINT32_MAX},
                                  std::pair{0u, 0u}, std::pair{16u, 64u}}) {
        SCOPED_TRACE("shared above " + std::to_string(shared) + " photons, wide above " +
                     std::to_string(wide));
        PipelineOptions deferred;
        deferred.shared_gather_visits = shared;
        deferred.wide_gather_visits = wide;
        renderer->update(scene, s, deferred);
        expect_same_frame(renderer->render_frame().image, reference);
      }
    }
  }
}

// Each GL program is compiled on the first frame that runs it, and the renderer lists it with
// its time: a default frame (the deferred gather) builds no pass 4 with its gathers inside the
// ray trees, the largest program; a frame with --inline-gather builds it then, once.
TEST_F(GlRendererTest, ProgramsAreBuiltByTheFramesThatRunThem) {
  const Scene scene = small_scene();
  const RenderSettings s = small_settings(scene);
  std::unique_ptr<Renderer> renderer = device->make_renderer(scene, s, {});
  // The pass-4 programs built so far of one kind: "deferred" (the default's ray trees, their
  // points in planes), "tail" (its pixels past the planes traced again), "chained" (the ray
  // trees that chain a pixel's later points, where the planes cannot hold them), "retrace"
  // (those past the overflow traced again, gathering inline), "plain" (--gather none) or
  // "inline" (the gathers inside the ray trees).
  auto render_kernels = [&](const std::string& kind) {
    int n = 0;
    for (const ProgramBuild& b : renderer->program_builds().value_or(std::vector<ProgramBuild>{})) {
      EXPECT_GT(b.ms, 0.0) << b.what << ": its time recorded";
      if (b.what.rfind("gl/shaders/render.comp", 0) != 0) continue;
      const bool deferred = b.what.find("DEFERRED_PLANES") != std::string::npos;
      const bool tail = b.what.find("DEFERRED_TAIL") != std::string::npos;
      const bool chained = b.what.find("DEFERRED_GATHER") != std::string::npos;
      const bool retrace = b.what.find("RETRACE_LIST") != std::string::npos;
      const bool plain = b.what.find("WITHOUT_CAUSTIC") != std::string::npos;
      n += kind == (deferred  ? "deferred"
                    : tail    ? "tail"
                    : chained ? "chained"
                    : retrace ? "retrace"
                    : plain   ? "plain"
                              : "inline");
    }
    return n;
  };
  ASSERT_TRUE(renderer->program_builds().has_value());
  EXPECT_EQ(render_kernels("deferred"), 0) << "nothing of pass 4 before a frame";
  renderer->render_frame();
  const size_t built = renderer->program_builds()->size();
  EXPECT_GT(built, 3u) << "pass 1, pass 4, the sort and the gather";
  EXPECT_EQ(render_kernels("deferred"), 1);
  EXPECT_EQ(render_kernels("tail"), 1);
  EXPECT_EQ(render_kernels("chained"), 0) << "the planes hold every point of a pixel here";
  EXPECT_EQ(render_kernels("retrace"), 1);
  EXPECT_EQ(render_kernels("inline"), 0) << "the ray trees with their gathers inside are not run";
  EXPECT_EQ(render_kernels("plain"), 0);
  // The second frame has planes for the most points a pixel had in the first, its own kernel
  // (compiled for that count); the third compiles nothing.
  renderer->render_frame();
  const size_t learnt = renderer->program_builds()->size();
  EXPECT_LE(learnt, built + 1);
  EXPECT_EQ(render_kernels("deferred"), int(learnt - built) + 1);
  renderer->render_frame();
  EXPECT_EQ(renderer->program_builds()->size(), learnt) << "a third frame compiles nothing";
  PipelineOptions inline_gather;
  inline_gather.deferred_gather = false;
  renderer->update(scene, s, inline_gather);
  renderer->render_frame();
  EXPECT_EQ(render_kernels("inline"), 1);
  renderer->update(scene, small_settings(scene, GATHER_NONE), {});
  renderer->render_frame();
  EXPECT_EQ(render_kernels("plain"), 1);
  EXPECT_EQ(render_kernels("deferred"), int(learnt - built) + 1);
}

TEST(CpuRenderer, BuildsNoPrograms) {
  const Scene scene = small_scene();
  std::unique_ptr<Device> cpu = open_device({.backend = Backend::cpu, .threads = 2});
  EXPECT_FALSE(cpu->make_renderer(scene, small_settings(scene), {})->program_builds().has_value());
}

// The GL backend compiles its tracing passes for the scene's shape and material types
// (shared/types.h's SCENE_SHAPE_TYPES): each built-in scene, and the box scene, still renders the
// CPU reference's image, whatever its types (planes alone, spheres, boxes, metaballs; diffuse
// alone, mirrors, glass).
// Pass 4 is compiled with a ray stack for its depth (gl::trace_stack_size: 6, 9 or 17
// entries). A depth-first tree of `depth` levels holds at most depth + 1 pending branches (one
// sibling per level above, two children at the deepest), which the first loop checks; the
// frames check that each size compiles and renders the CPU reference's frame (a stack of 17)
// at the depths on either side of it. (The glass sphere's trees are shallow: its frames would
// not see a stack a few entries short, only one that drops the refraction through the ball.)
TEST_F(GlRendererTest, EachDepthsRayStackHoldsItsPaths) {
  for (uint32_t depth = 1; depth <= MAX_TRACE_DEPTH; ++depth)
    EXPECT_GE(gl::trace_stack_size(depth), depth + 1) << "depth " << depth;
  Scene scene = load_scene("glass-sphere");
  set_photon_grid(scene, 32, 32);
  for (uint32_t depth : {2u, 5u, 6u, 8u, 9u, 16u}) {
    SCOPED_TRACE("depth " + std::to_string(depth));
    RenderSettings s = small_settings(scene);
    s.max_depth = depth;
    s.gather = GATHER_NONE;
    const Image image = device->make_renderer(scene, s, {})->render_frame().image;
    const Diff d = compare(image, cpu::render_frame(scene, s, 2).image, 0.01, 0.001);
    EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
    EXPECT_LT(d.outside, 0.01);
  }
}

TEST_F(GlRendererTest, EachSceneRendersTheCpuReferenceWithItsTypesCompiledIn) {
  std::vector<std::string> names = builtin_scene_names();
  names.push_back(CAUSTICS_SOURCE_DIR "/scenes/box.json");
  names.push_back(CAUSTICS_SOURCE_DIR "/scenes/ring.json");  // meshes through the BVH
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    Scene scene = load_scene(name);
    set_photon_grid(scene, 48, 48);
    const RenderSettings s = small_settings(scene);
    const Image image = device->make_renderer(scene, s, {})->render_frame().image;
    const Image reference = cpu::render_frame(scene, s, 2).image;
    const Diff d = compare(image, reference, 0.01, 0.001);
    EXPECT_LT(d.mean_abs, 0.002 * d.mean) << "max " << d.max_abs;
    EXPECT_LT(d.outside, 0.01);
    EXPECT_GT(d.mean, 0.0);
  }
}
#endif

TEST(RendererDevices, AutoSaysWhichBackendAndWhy) {
  std::string note;
  std::unique_ptr<Device> device = open_device({.backend = Backend::automatic}, &note);
  EXPECT_EQ(note.rfind("backend: " + std::string(name_of(device->backend())), 0), 0u) << note;
  if (device->backend() == Backend::cpu) {
    EXPECT_NE(note.find("("), std::string::npos) << note;
  }
  EXPECT_NE(device->backend(), Backend::automatic);
  std::string named_note = "stale";
  open_device({.backend = Backend::cpu}, &named_note);
  EXPECT_EQ(named_note, "") << "a backend named outright needs no note";
}

template <class T, size_t N>
void expect_round_trip(const NameTable<T, N>& table) {
  SCOPED_TRACE(table.what);
  for (const NameEntry<T>& e : table.entries) {
    EXPECT_EQ(table.parse(e.name), e.value);
    EXPECT_STREQ(table.name(e.value), e.name);
    EXPECT_TRUE(table.contains(e.name));
  }
  EXPECT_EQ(table.names().size(), N);
  EXPECT_EQ(table.values().size(), N);
  try {
    table.parse("no-such-choice");
    ADD_FAILURE() << "parsed an unknown name";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(table.what), std::string::npos) << what;
    EXPECT_NE(what.find("'no-such-choice' (" + table.list() + ")"), std::string::npos) << what;
  }
}

TEST(Names, EveryTableParsesWhatItPrintsAndListsItsChoices) {
  expect_round_trip(names::kernels);
  expect_round_trip(names::gathers);
  expect_round_trip(names::grid_modes);
  expect_round_trip(names::backends);
  expect_round_trip(names::sorts);
  expect_round_trip(names::sort_engines);
  expect_round_trip(names::handovers);
  expect_round_trip(names::handover_syncs);
  EXPECT_EQ(names::sorts.list(), "counting, radix, bitonic");
  EXPECT_EQ(default_sort(GATHER_VOXEL), SortMethod::counting);
  EXPECT_EQ(default_sort(GATHER_LEXICOGRAPHIC), SortMethod::radix);
}

TEST(Names, TheCommandLineSaysWhichFlagGaveASetting) {
  EXPECT_EQ(cli::error_line(SettingError("max_voxels", "too many cells")),
            "--max-voxels: too many cells");
  EXPECT_EQ(cli::error_line(SettingError("image_size", "too wide")), "--size: too wide");
  EXPECT_EQ(cli::error_line(InputError("plain\nwords")), "plain\\nwords");
  EXPECT_EQ(std::string(SettingError("raster", "no").what()), "raster: no");
}

}  // namespace
}  // namespace caustics
