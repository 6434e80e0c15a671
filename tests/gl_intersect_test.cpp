// The shared intersect_scene() compiled as GLSL gives the C++ result: the first equivalence test
// of the two builds of src/shared (it is what shakes out GLSL incompatibilities there).
#include <gtest/gtest.h>

#include <cmath>

#include "core/scene.h"
#include "core/settings.h"
#include "cpu/pipeline.h"
#include "gl/backend.h"
#include "gl/gpu_scene.h"
#include "gl/shaders/layout.h"
#include "gl/kernel.h"
#include "gl_testing.h"
#include "shared/intersect.h"
#include "shared/sampling.h"
#include "test_scenes.h"

namespace caustics::gl {
namespace {

struct RayResult {  // as in gl/shaders/test_intersect.comp
  Hit hit;
  uint found;
  uint pad[3];
};
static_assert(sizeof(RayResult) == 64);

class GlIntersectTest : public testing::GlTest {};

// Camera rays over the image and random rays from inside the room, against the scene as `gpu`
// holds it, intersected by test_intersect.comp compiled with `defines`.
void check_scene(const Scene& scene, GpuScene& gpu, const Defines& defines = {}) {
  const std::string& name = scene.name;
  RenderSettings settings = default_settings(scene);
  settings.image_width = 32;
  settings.image_height = 24;
  VoxelGrid grid = make_voxel_grid(scene, settings.eps, settings.max_voxels);
  FrameParams frame = make_frame_params(scene, settings, grid);
  SceneBuffers cpu_scene = cpu::scene_buffers(scene, frame);

  std::vector<Ray> rays;
  for (uint y = 0; y < settings.image_height; ++y) {
    for (uint x = 0; x < settings.image_width; ++x) {
      vec3 target = frame.camera.position + frame.camera.forward +
                    ((2.0f * (float(x) + 0.5f) / float(settings.image_width) - 1.0f) *
                     frame.camera.tan_half_fov * frame.camera.aspect) *
                        frame.camera.right +
                    ((1.0f - 2.0f * (float(y) + 0.5f) / float(settings.image_height)) *
                     frame.camera.tan_half_fov) *
                        frame.camera.up;
      rays.push_back(make_ray(frame.camera.position, normalize(target - frame.camera.position),
                              0.0f, T_INFINITY));
    }
  }
  vec3 centre = 0.5f * (scene.bounds_min + scene.bounds_max);
  for (uint i = 0; i < 256; ++i) {
    vec3 d = sphere_direction(u01(hash_u32(2 * i)), u01(hash_u32(2 * i + 1)));
    rays.push_back(make_ray(centre, d, 0.0f, T_INFINITY));
  }

  gpu.set_frame(frame);
  gpu.bind();
  Buffer ray_buffer = Buffer::from_vector(rays);
  Buffer result_buffer(rays.size() * sizeof(RayResult));
  ray_buffer.bind_storage(10);  // test_intersect.comp's bindings
  result_buffer.bind_storage(11);
  ComputeKernel kernel("gl/shaders/test_intersect.comp", defines);
  DispatchParams params{};
  params.count = uint32_t(rays.size());
  kernel.dispatch(params, group_count(rays.size(), 64));
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<RayResult> results = result_buffer.read<RayResult>(rays.size());
  throw_gl_errors("test_intersect.comp");

  // Floats round differently on the GPU (fused multiply-adds, its own sqrt): a grazing ray may
  // flip. Allow one in a hundred, and require the others to agree closely.
  size_t mismatched = 0;
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    Hit expected;
    bool found = intersect_scene(cpu_scene, rays[i], expected);
    const RayResult& r = results[i];
    if (found != (r.found != 0) || (found && expected.shape != r.hit.shape)) {
      ++mismatched;
      continue;
    }
    if (!found) continue;
    ++hits;
    EXPECT_NEAR(r.hit.t, expected.t, 1e-3f * std::max(1.0f, expected.t)) << name << " ray " << i;
    EXPECT_GT(dot(r.hit.normal, expected.normal), 0.999f) << name << " ray " << i;
    EXPECT_EQ(r.hit.material, expected.material) << name << " ray " << i;
  }
  const std::string how = defines.empty() ? "" : " (" + defines[0].name + ")";
  EXPECT_LE(mismatched, rays.size() / 100) << name << how;
  EXPECT_GT(hits, rays.size() / 2) << name << how;
}

void check_scene(const Scene& scene) {
  GpuScene gpu(scene);
  check_scene(scene, gpu);
}

// The geometry (BVH, vertices) is uploaded again where it changed, and only there: moved blobs
// refit the BVH, whose boxes the GPU must then have; a still scene is not sent again.
TEST_F(GlIntersectTest, MovedBlobsReachTheGpuAndAStillSceneStaysThere) {
  Scene scene = load_scene("metaballs");
  GpuScene gpu(scene);
  EXPECT_FALSE(gpu.update(scene)) << "nothing changed, nothing to upload";
  for (Blob& blob : scene.blobs) blob.center += vec3(0.45f, 0.15f, -0.35f);
  blobs_moved(scene);
  EXPECT_TRUE(gpu.update(scene));
  check_scene(scene, gpu);
  EXPECT_FALSE(gpu.update(scene));
}

// Another scene of the same shapes, made apart and changed by as many steps (the viewer
// switching scene files, a posed copy made anew): its geometry is another, and goes up too.
TEST_F(GlIntersectTest, AnotherSceneOfTheSameShapesIsUploaded) {
  auto moved = [](vec3 by) {
    Scene scene = load_scene("metaballs");
    for (Blob& blob : scene.blobs) blob.center += by;
    blobs_moved(scene);
    return scene;
  };
  const Scene first = moved(vec3(-0.45f, 0.0f, 0.3f));
  const Scene second = moved(vec3(0.45f, 0.15f, -0.35f));
  ASSERT_EQ(first.bvh_key, second.bvh_key);
  GpuScene gpu(first);
  EXPECT_TRUE(gpu.update(second));
  check_scene(second, gpu);
}

// Through the BVH, and where the renderer would trace a scene without it (few shapes, no
// mesh), also with the shapes tested one by one.
TEST_F(GlIntersectTest, MatchesCppOnEveryBuiltinScene) {
  for (const std::string& name : builtin_scene_names()) {
    const Scene scene = builtin_scene(name);
    GpuScene gpu(scene);
    check_scene(scene, gpu);
    if (const int64_t flat = flat_primitive_count(scene); flat >= 0)
      check_scene(scene, gpu, {{"SCENE_FLAT_PRIMITIVES", std::to_string(flat) + "u"}});
  }
}

// Few shapes and no mesh go without the BVH; one shape more, or a mesh, through it.
TEST_F(GlIntersectTest, OnlyAFewShapesAndNoMeshGoWithoutTheBvh) {
  Scene scene = load_scene("glass-sphere");
  const int64_t planes = scene.unbounded_count;
  Scene many = scene;
  while (many.prims.size() - many.unbounded_count < MAX_FLAT_PRIMITIVES) {
    const float x = -3.0f + float(many.shapes.size() % 7);
    many.shapes.push_back(Shape{SHAPE_SPHERE, 1, 0, 0, vec4(x, 1.0f, 2.0f, 0.3f), vec4(0.0f)});
    finalize_scene(many);
  }
  EXPECT_EQ(flat_primitive_count(many), int64_t(MAX_FLAT_PRIMITIVES));
  GpuScene gpu(many);
  check_scene(many, gpu, {{"SCENE_FLAT_PRIMITIVES", std::to_string(MAX_FLAT_PRIMITIVES) + "u"}});
  many.shapes.push_back(Shape{SHAPE_SPHERE, 1, 0, 0, vec4(3.0f, 1.0f, -2.0f, 0.3f), vec4(0.0f)});
  finalize_scene(many);
  EXPECT_EQ(flat_primitive_count(many), -1);
  EXPECT_EQ(int64_t(many.unbounded_count), planes);
  EXPECT_EQ(flat_primitive_count(test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 8, 8, 8)),
            -1);
}

// Meshes through the BVH: a smooth tessellated sphere over the floor, and the same scene with
// every analytic shape type beside a soup of small triangles.
TEST_F(GlIntersectTest, MatchesCppOnMeshes) {
  Scene sphere = test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 8, 32, 48);
  check_scene(sphere);
  Scene mixed = test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 8, 16, 24);
  mixed.shapes.push_back(Shape{SHAPE_SPHERE, 1, 0, 0, vec4(2.0f, 1.0f, 0.0f, 0.7f), vec4(0.0f)});
  mixed.shapes.push_back(Shape{SHAPE_PRISM, 1, 0, 0, vec4(-2.0f, 2.0f, 2.0f, 0.5f), vec4(0.5f, 1.0f, 0.0f, 0.0f)});
  TriangleMesh soup;
  for (uint i = 0; i < 2000; ++i) {
    vec3 c = vec3(u01(hash_u32(3 * i)), u01(hash_u32(3 * i + 1)), u01(hash_u32(3 * i + 2)));
    c = vec3(-3.5f, 3.0f, -3.5f) + c * vec3(7.0f, 4.0f, 7.0f);
    soup.positions.push_back(c);
    soup.positions.push_back(c + vec3(0.3f, 0.05f, 0.0f));
    soup.positions.push_back(c + vec3(0.0f, 0.1f, 0.3f));
    soup.triangles.push_back(uvec3(3 * i, 3 * i + 1, 3 * i + 2));
  }
  add_mesh(mixed, soup, 0u);
  finalize_scene(mixed);
  check_scene(mixed);
}

}  // namespace
}  // namespace caustics::gl
