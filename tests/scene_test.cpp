// Tests of the scene model (src/core/scene.cpp), the JSON format (scene_file.cpp) and the
// built-in scenes (builtin_scenes.cpp): every shipped file loads, each built-in name has its
// file and the embedded copy loads to the same arrays (the build's embedding is current),
// derived fields are filled, and a bad file names the right line and field in one line.
#include "core/scene.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

using namespace caustics;

namespace {

const std::filesystem::path kScenesDir = std::filesystem::path(CAUSTICS_SOURCE_DIR) / "scenes";

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_vec(vec3 a, vec3 b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

// The metaball field of a shape at p (the kernel of Blob's comment).
float field(const Scene& s, const Shape& shape, vec3 p) {
  float f = 0.0f;
  for (uint i = shape.first; i < shape.first + shape.count; ++i) {
    const Blob& b = s.blobs[i];
    float q = 1.0f - dot(p - b.center, p - b.center) * b.inv_radius2;
    if (q > 0.0f) f += b.weight * q * q * q;
  }
  return f;
}

// A small valid scene, one field per line where the tests below break it; line numbers are
// 1-based indices into this list.
std::vector<std::string> base_lines() {
  return {
      "{",                                                                // 1
      "  \"camera\": {\"position\": [0, 2, 5], \"target\": [0, 0, 0]},",  // 2
      "  \"materials\": {",                                               // 3
      "    \"white\": {\"type\": \"diffuse\", \"albedo\": 0.8},",         // 4
      "    \"glass\": {\"type\": \"glass\", \"ior\": 1.5}",               // 5
      "  },",                                                             // 6
      "  \"shapes\": [",                                                  // 7
      "    {\"type\": \"plane\", \"normal\": [0, 1, 0], \"offset\": 0, \"material\": \"white\"},",
      "    {\"type\": \"sphere\", \"center\": [0, 1, 0], \"radius\": 1, \"material\": \"glass\"},",
      "    {\"type\": \"sphere\",",                                          // 10
      "     \"center\": [2, 1, 0],",                                         // 11
      "     \"radius\": 0.5,",                                               // 12
      "     \"material\": \"white\"}",                                       // 13
      "  ],",                                                                // 14
      "  \"lights\": [",                                                     // 15
      "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100}",  // 16
      "  ]",                                                                 // 17
      "}",                                                                   // 18
  };
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// The base scene with line `line` (1-based) replaced.
std::string with_line(int line, const std::string& text) {
  std::vector<std::string> lines = base_lines();
  lines[size_t(line - 1)] = text;
  return join_lines(lines);
}

// Loads text expecting a SceneError at the given line and field whose message contains `what`;
// every message must be one line.
void expect_scene_error(const std::string& text, int line, const std::string& field,
                        const std::string& what) {
  try {
    load_scene_json(text, "x.json");
    ADD_FAILURE() << "no error; expected line " << line << " field '" << field << "'";
  } catch (const SceneError& e) {
    std::string msg = e.what();
    EXPECT_EQ(e.file(), "x.json") << msg;
    EXPECT_EQ(e.line(), line) << msg;
    EXPECT_EQ(e.field(), field) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    std::string prefix =
        "x.json:" + std::to_string(line) + ": " + (field.empty() ? "" : field + ": ");
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
  }
}

// A scene built in code: a plane, a sphere and a metaballs shape, two lights.
Scene code_scene() {
  Scene s;
  s.name = "code";
  s.materials = {test_scenes::diffuse(vec3(0.8f)), test_scenes::glass(1.5f)};
  s.material_names = {"white", "glass"};
  Shape plane{};
  plane.type = SHAPE_PLANE;
  plane.p0 = vec4(0.0f, 2.0f, 0.0f, 1.0f);  // y = 0.5 once normalised
  Shape sphere{};
  sphere.type = SHAPE_SPHERE;
  sphere.material = 1u;
  sphere.p0 = vec4(3.0f, 1.0f, 0.0f, 0.5f);
  Shape balls{};
  balls.type = SHAPE_METABALLS;
  balls.material = 1u;
  balls.first = 0u;
  balls.count = 2u;
  balls.p0.w = 0.25f;
  s.shapes = {plane, sphere, balls};
  s.blobs = {Blob{vec3(0.0f, 1.0f, 0.0f), 2.0f, 1.0f, 0.0f, 0.0f, 0.0f},
             Blob{vec3(1.0f, 2.0f, -1.0f), 1.0f, 0.5f, 0.0f, 0.0f, 0.0f}};
  Light a{};
  a.type = LIGHT_POINT;
  a.grid_x = 16u;
  a.grid_y = 8u;
  a.position = vec3(0.0f, 5.0f, 0.0f);
  a.power = vec3(100.0f);
  Light b = a;
  b.type = LIGHT_RECT;
  b.grid_x = 4u;
  b.grid_y = 4u;
  b.shadow_samples = 2u;
  b.corner = vec3(-1.0f, 5.0f, -1.0f);
  b.edge_u = vec3(2.0f, 0.0f, 0.0f);
  b.edge_v = vec3(0.0f, 0.0f, -2.0f);
  s.lights = {a, b, a};
  return s;
}

void expect_input_error(Scene s, const std::string& what) {
  try {
    finalize_scene(s);
    ADD_FAILURE() << "no error; expected '" << what << "'";
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("scene 'code'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

}  // namespace

// ---- Shipped scenes -----------------------------------------------------------------------------

TEST(SceneFiles, EveryShippedFileLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenesDir)) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    Scene s;
    EXPECT_NO_THROW(s = load_scene_file(entry.path().string()));
    EXPECT_FALSE(s.shapes.empty());
    EXPECT_FALSE(s.lights.empty());
    EXPECT_GT(emitted_photon_count(s), 0u);
  }
  EXPECT_GE(count, 7);
}

TEST(SceneFiles, BuiltinsEqualTheirFiles) {
  std::vector<std::string> names = builtin_scene_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "metaballs");  // the default
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    Scene b = builtin_scene(name);
    Scene f = load_scene_file((kScenesDir / (name + ".json")).string());
    EXPECT_EQ(b.name, name);
    EXPECT_EQ(b.source, "");
    EXPECT_TRUE(same_bytes(b.materials, f.materials));
    EXPECT_EQ(b.material_names, f.material_names);
    EXPECT_TRUE(same_bytes(b.shapes, f.shapes));
    EXPECT_TRUE(same_bytes(b.blobs, f.blobs));
    EXPECT_TRUE(same_bytes(b.lights, f.lights));
    EXPECT_TRUE(same_vec(b.camera.position, f.camera.position));
    EXPECT_TRUE(same_vec(b.camera.target, f.camera.target));
    EXPECT_TRUE(same_vec(b.camera.up, f.camera.up));
    EXPECT_EQ(b.camera.fov_y_degrees, f.camera.fov_y_degrees);
    EXPECT_EQ(b.defaults.eps, f.defaults.eps);
    EXPECT_EQ(b.defaults.max_depth, f.defaults.max_depth);
    EXPECT_EQ(b.defaults.kernel, f.defaults.kernel);
    EXPECT_EQ(b.defaults.image_width, f.defaults.image_width);
    EXPECT_EQ(b.defaults.image_height, f.defaults.image_height);
    EXPECT_EQ(b.defaults.exposure, f.defaults.exposure);
    EXPECT_TRUE(same_vec(b.ambient, f.ambient));
    EXPECT_TRUE(same_vec(b.background, f.background));
    EXPECT_EQ(b.has_bounds, f.has_bounds);
    EXPECT_TRUE(same_vec(b.bounds_min, f.bounds_min));
    EXPECT_TRUE(same_vec(b.bounds_max, f.bounds_max));
  }
}

TEST(SceneFiles, LoadSceneDispatchesByName) {
  EXPECT_EQ(load_scene("ball-lens").name, "ball-lens");
  std::string path = (kScenesDir / "box.json").string();
  EXPECT_EQ(load_scene(path).source, path);
  try {
    load_scene("metaball");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown scene 'metaball' (built-in scenes: metaballs, ball-lens, mirror, "
                 "rect-light, glass-sphere, empty-room, dispersive-metaballs, prism; or a .json file)");
  }
  try {
    load_scene("/nonexistent/none.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot open scene file '/nonexistent/none.json': ", 0),
              0u)
        << e.what();
  }
}

// The paper's setting: 10x10x10 room, eps 0.04, depth 5, 1920x1080, 256x256 aimed photons, a
// merged blob about 1 unit above the floor.
TEST(SceneFiles, MetaballsIsThePapersScene) {
  Scene s = builtin_scene("metaballs");
  EXPECT_TRUE(same_vec(s.bounds_min, vec3(-5.0f, 0.0f, -5.0f)));
  EXPECT_TRUE(same_vec(s.bounds_max, vec3(5.0f, 10.0f, 5.0f)));
  EXPECT_FLOAT_EQ(s.defaults.eps, 0.04f);
  EXPECT_EQ(s.defaults.max_depth, 5u);
  EXPECT_EQ(s.defaults.kernel, KERNEL_LINEAR);
  EXPECT_EQ(s.defaults.image_width, 1920u);
  EXPECT_EQ(s.defaults.image_height, 1080u);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, LIGHT_POINT_AIMED);
  EXPECT_EQ(emitted_photon_count(s), 256u * 256u);

  int planes = 0;
  const Shape* balls = nullptr;
  for (const Shape& sh : s.shapes) {
    if (sh.type == SHAPE_PLANE) {
      ++planes;
      // Inward facing: the room's centre is on the normal's side.
      EXPECT_GT(dot(vec3(sh.p0), vec3(0.0f, 5.0f, 0.0f)) - sh.p0.w, 0.0f);
    }
    if (sh.type == SHAPE_METABALLS) balls = &sh;
  }
  EXPECT_EQ(planes, 6);
  ASSERT_NE(balls, nullptr);
  EXPECT_EQ(balls->count, 6u);
  EXPECT_EQ(s.materials[balls->material].type, MATERIAL_GLASS);

  // The lowest point of the surface, scanned on a 0.05 grid: about 1 above the floor, and the
  // blobs form one lump (the field at the cluster's centre is above the threshold).
  float lowest = 1e30f;
  for (float x = -3.0f; x <= 3.0f; x += 0.05f)
    for (float z = -3.0f; z <= 3.0f; z += 0.05f)
      for (float y = 0.0f; y < lowest && y < 5.0f; y += 0.05f)
        if (field(s, *balls, vec3(x, y, z)) >= balls->p0.w) lowest = y;
  EXPECT_NEAR(lowest, 1.0f, 0.2f);
  EXPECT_GT(field(s, *balls, vec3(0.0f, 2.2f, 0.0f)), balls->p0.w);

  // Every blob centre is seen from the light through the aim rectangle.
  const Light& l = s.lights[0];
  vec3 n = normalize(cross(l.edge_u, l.edge_v));
  for (uint i = 0; i < balls->count; ++i) {
    vec3 c = s.blobs[balls->first + i].center;
    vec3 d = c - l.position;
    float t = dot(l.corner - l.position, n) / dot(d, n);
    vec3 q = l.position + t * d - l.corner;
    float a = dot(q, l.edge_u) / dot(l.edge_u, l.edge_u);
    float b = dot(q, l.edge_v) / dot(l.edge_v, l.edge_v);
    EXPECT_TRUE(a > 0.0f && a < 1.0f && b > 0.0f && b < 1.0f) << "blob " << i;
  }
}

// The ball lens focuses on the floor: paraxial focus nR / (2(n - 1)) beyond the centre.
TEST(SceneFiles, BallLensFocusesOnTheFloor) {
  Scene s = builtin_scene("ball-lens");
  const Shape* sphere = nullptr;
  for (const Shape& sh : s.shapes)
    if (sh.type == SHAPE_SPHERE) sphere = &sh;
  ASSERT_NE(sphere, nullptr);
  const Material& glass = s.materials[sphere->material];
  ASSERT_EQ(glass.type, MATERIAL_GLASS);
  EXPECT_TRUE(same_vec(glass.absorption, vec3(0.0f)));
  float r = sphere->p0.w;
  float focus = glass.ior * r / (2.0f * (glass.ior - 1.0f));
  EXPECT_NEAR(sphere->p0.y - focus, 0.0f, 1e-6f);  // the floor is y = 0
  EXPECT_GT(sphere->p0.y - r, 0.0f);               // the sphere does not touch it
  EXPECT_EQ(s.lights[0].type, LIGHT_POINT_AIMED);
  EXPECT_GE(s.lights[0].position.y, 100.0f);  // nearly parallel rays
}

TEST(SceneFiles, LightTypesOfTheBuiltins) {
  EXPECT_EQ(builtin_scene("mirror").lights[0].type, LIGHT_POINT);
  Scene rect = builtin_scene("rect-light");
  ASSERT_EQ(rect.lights[0].type, LIGHT_RECT);
  // Emits downwards from just below the ceiling.
  EXPECT_LT(cross(rect.lights[0].edge_u, rect.lights[0].edge_v).y, 0.0f);
  EXPECT_EQ(rect.lights[0].shadow_samples, 4u);
  bool has_mirror = false;
  for (const Material& m : builtin_scene("mirror").materials)
    has_mirror |= m.type == MATERIAL_MIRROR;
  EXPECT_TRUE(has_mirror);
}

// ---- finalize_scene, photon grids, camera -------------------------------------------------------

TEST(SceneModel, FinalizeFillsDerivedFields) {
  Scene s = code_scene();
  finalize_scene(s);
  // Plane normal made unit, the plane itself unchanged (y = 0.5).
  EXPECT_FLOAT_EQ(s.shapes[0].p0.y, 1.0f);
  EXPECT_FLOAT_EQ(s.shapes[0].p0.w, 0.5f);
  // Blobs.
  EXPECT_FLOAT_EQ(s.blobs[0].inv_radius2, 0.25f);
  EXPECT_FLOAT_EQ(s.blobs[1].inv_radius2, 1.0f);
  // Metaballs: the union of the boxes of the spheres where each of the n = 2 blobs' kernels
  // reaches T / n (radius R sqrt(1 - (T / (n w))^(1/3)), widened by 1e-4), threshold kept in
  // p0.w. Blob 0: T / (n w) = 1/8, radius 2 sqrt(1/2); blob 1: 1/4, radius sqrt(1 - 4^(-1/3)).
  const Shape& m = s.shapes[2];
  const float r0 = float(2.0 * std::sqrt(0.5) * 1.0001);
  const float r1 = float(std::sqrt(1.0 - std::cbrt(0.25)) * 1.0001);
  EXPECT_NEAR(m.p0.x, -r0, 1e-6f);
  EXPECT_NEAR(m.p0.y, 1.0f - r0, 1e-6f);
  EXPECT_NEAR(m.p0.z, -1.0f - r1, 1e-6f);
  EXPECT_NEAR(m.p1.x, 1.0f + r1, 1e-6f);
  EXPECT_NEAR(m.p1.y, 2.0f + r1, 1e-6f);
  EXPECT_NEAR(m.p1.z, r0, 1e-6f);
  EXPECT_FLOAT_EQ(m.p0.w, 0.25f);
  // Lights: running sum of the grids.
  EXPECT_EQ(s.lights[0].first_photon, 0u);
  EXPECT_EQ(s.lights[1].first_photon, 128u);
  EXPECT_EQ(s.lights[2].first_photon, 144u);
  EXPECT_EQ(emitted_photon_count(s), 272u);
  // Bounds: the sphere's box (3, 1, 0) +- 0.5 and the metaballs', not the plane.
  EXPECT_LT(distance(s.bounds_min, vec3(-r0, 1.0f - r0, -1.0f - r1)), 1e-6f);
  EXPECT_LT(distance(s.bounds_max, vec3(3.5f, 2.0f + r1, r0)), 1e-6f);
  EXPECT_FALSE(s.has_bounds);

  // Idempotent.
  Scene again = s;
  finalize_scene(again);
  EXPECT_TRUE(same_bytes(s.shapes, again.shapes));
  EXPECT_TRUE(same_bytes(s.blobs, again.blobs));
  EXPECT_TRUE(same_bytes(s.lights, again.lights));
  EXPECT_TRUE(same_vec(s.bounds_min, again.bounds_min));

  // Given bounds are kept.
  s.has_bounds = true;
  s.bounds_min = vec3(-10.0f);
  s.bounds_max = vec3(10.0f);
  finalize_scene(s);
  EXPECT_TRUE(same_vec(s.bounds_min, vec3(-10.0f)));
}

TEST(SceneModel, SetPhotonGridRefinalises) {
  Scene s = code_scene();
  finalize_scene(s);
  set_photon_grid(s, 32u, 16u);
  EXPECT_EQ(emitted_photon_count(s), 3u * 512u);
  EXPECT_EQ(s.lights[2].first_photon, 1024u);
  EXPECT_THROW(set_photon_grid(s, 0u, 16u), InputError);
  EXPECT_THROW(set_photon_grid(s, 65536u, 65536u), InputError);  // 3 * 2^32 photons
}

// The viewer's cheap refresh after moving blobs leaves the scene as a full finalize_scene would,
// and says the geometry changed (the GPU copy of the BVH's boxes is stale).
TEST(SceneModel, BlobsMovedIsWhatFinalizeSceneMakes) {
  Scene moved = load_scene("metaballs");
  moved.has_bounds = false;  // the bounds derived from the shapes, so that they move too
  finalize_scene(moved);
  for (size_t i = 0; i < moved.blobs.size(); ++i)
    moved.blobs[i].center += vec3(0.3f, 0.2f * float(i % 3), -0.4f);
  Scene full = moved;
  const uint64_t version = moved.geometry_version;
  blobs_moved(moved);
  finalize_scene(full);
  EXPECT_GT(moved.geometry_version, version);
  ASSERT_EQ(moved.shapes.size(), full.shapes.size());
  for (size_t i = 0; i < moved.shapes.size(); ++i) {
    EXPECT_EQ(moved.shapes[i].p0, full.shapes[i].p0) << i;
    EXPECT_EQ(moved.shapes[i].p1, full.shapes[i].p1) << i;
  }
  EXPECT_EQ(moved.bounds_min, full.bounds_min);
  EXPECT_EQ(moved.bounds_max, full.bounds_max);
  ASSERT_EQ(moved.nodes.size(), full.nodes.size());
  for (size_t i = 0; i < moved.nodes.size(); ++i) {
    EXPECT_EQ(moved.nodes[i].lo, full.nodes[i].lo) << i;
    EXPECT_EQ(moved.nodes[i].hi, full.nodes[i].hi) << i;
  }
}

TEST(SceneModel, FinalizeRejectsWhatTheShadersCannotUse) {
  Scene s = code_scene();
  s.shapes[1].material = 7u;
  expect_input_error(s, "material index 7 out of range");

  s = code_scene();
  s.lights.clear();
  expect_input_error(s, "no lights");

  s = code_scene();
  s.shapes.resize(1);  // the plane only: nothing finite
  expect_input_error(s, "no bounds given");

  s = code_scene();
  s.blobs.resize(40, s.blobs[0]);
  s.shapes[2].count = 40u;
  expect_input_error(s, "40 blobs, at most 32");

  s = code_scene();
  s.blobs[1].radius = -1.0f;
  expect_input_error(s, "radius must be > 0");

  s = code_scene();
  s.shapes[2].p0.w = 0.0f;
  expect_input_error(s, "threshold must be > 0");

  s = code_scene();
  s.shapes[0].p0 = vec4(0.0f);
  expect_input_error(s, "normal");

  s = code_scene();
  s.materials[1].ior = 0.0f;
  expect_input_error(s, "ior must be > 0");

  s = code_scene();
  s.lights[0].grid_y = 0u;
  expect_input_error(s, "photon grid must be at least 1x1");

  s = code_scene();
  s.lights[0].grid_x = 1u << 16;
  s.lights[0].grid_y = 1u << 15;
  expect_input_error(s, "too many photons");

  s = code_scene();
  s.defaults.eps = 0.0f;
  expect_input_error(s, "eps must be > 0");
}

TEST(SceneModel, CameraFrameIsOrthonormal) {
  CameraDesc d;
  d.position = vec3(1.0f, 6.5f, 4.8f);
  d.target = vec3(0.0f, 1.0f, -0.3f);
  d.up = vec3(0.0f, 2.0f, 0.0f);  // need not be unit nor perpendicular
  d.fov_y_degrees = 55.0f;
  Camera c = make_camera(d, 1920u, 1080u);
  EXPECT_NEAR(length(c.forward), 1.0f, 1e-6f);
  EXPECT_NEAR(length(c.right), 1.0f, 1e-6f);
  EXPECT_NEAR(length(c.up), 1.0f, 1e-6f);
  EXPECT_NEAR(dot(c.forward, c.right), 0.0f, 1e-6f);
  EXPECT_NEAR(dot(c.forward, c.up), 0.0f, 1e-6f);
  EXPECT_NEAR(dot(c.right, c.up), 0.0f, 1e-6f);
  vec3 f = normalize(d.target - d.position);
  EXPECT_NEAR(length(c.forward - f), 0.0f, 1e-6f);
  EXPECT_GT(c.up.y, 0.0f);  // up stays on the side of the given up
  // Right-handed: right = forward x up, so right x up = -forward.
  EXPECT_NEAR(length(cross(c.right, c.up) + c.forward), 0.0f, 1e-6f);
  EXPECT_NEAR(c.tan_half_fov, std::tan(27.5f * 3.14159265f / 180.0f), 1e-6f);
  EXPECT_FLOAT_EQ(c.aspect, 1920.0f / 1080.0f);
  EXPECT_EQ(c.position, d.position);

  CameraDesc same = d;
  same.target = same.position;
  EXPECT_THROW(make_camera(same, 640u, 480u), InputError);
  CameraDesc vertical = d;
  vertical.up = d.target - d.position;
  EXPECT_THROW(make_camera(vertical, 640u, 480u), InputError);
}

// ---- Bad scene files: one-line messages with line and field -------------------------------------

TEST(SceneErrors, TheBaseSceneIsValid) {
  Scene s = load_scene_json(join_lines(base_lines()), "x.json");
  EXPECT_EQ(s.shapes.size(), 3u);
  EXPECT_EQ(s.lights[0].type, LIGHT_POINT);
  EXPECT_EQ(s.lights[0].grid_x, 256u);                                        // default grid
  EXPECT_EQ(s.material_names, (std::vector<std::string>{"white", "glass"}));  // file order
}

TEST(SceneErrors, ExactMessageOfANegativeRadius) {
  try {
    load_scene_json(with_line(12, "     \"radius\": -1,"), "x.json");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "x.json:12: shapes[2].radius: must be > 0 (got -1)");
  }
}

TEST(SceneErrors, SyntaxError) {
  // A missing comma after line 11's value: reported where the next token is.
  expect_scene_error(with_line(11, "     \"center\": [2, 1, 0]"), 12, "", "syntax error");
  // An unfinished literal.
  expect_scene_error(with_line(12, "     \"radius\": tru,"), 12, "", "syntax error");
  // Truncated file.
  std::vector<std::string> lines = base_lines();
  lines.resize(9);
  expect_scene_error(join_lines(lines), 9, "", "syntax error");
  expect_scene_error("", 1, "", "syntax error");
}

TEST(SceneErrors, WrongType) {
  expect_scene_error(with_line(12, "     \"radius\": \"big\","), 12, "shapes[2].radius",
                     "expected a number, got a string");
  expect_scene_error(with_line(11, "     \"center\": [2, 1],"), 11, "shapes[2].center",
                     "expected [x, y, z], got an array of 2");
  expect_scene_error(with_line(4, "    \"white\": {\"type\": \"diffuse\", \"albedo\": [1, 1]},"), 4,
                     "materials.white.albedo", "expected a number or [r, g, b]");
  expect_scene_error(with_line(16, "    \"sun\""), 16, "lights[0]",
                     "expected an object, got a string");
  expect_scene_error(with_line(16,
                               "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100, "
                               "\"photons\": [64.5, 64]}"),
                     16, "lights[0].photons[0]", "expected an integer");
}

TEST(SceneErrors, NumberAtTheEndOfALineKeepsItsLine) {
  // The lexer only knows the number ended when it reads the newline after it.
  std::vector<std::string> lines = base_lines();
  lines[11] = "     \"radius\": -2";
  lines[12] = "     , \"material\": \"white\"}";
  expect_scene_error(join_lines(lines), 12, "shapes[2].radius", "must be > 0 (got -2)");
}

TEST(SceneErrors, UnknownField) {
  expect_scene_error(with_line(12, "     \"raduis\": 0.5,"), 12, "shapes[2]",
                     "unknown field 'raduis'");
  expect_scene_error(
      with_line(5, "    \"glass\": {\"type\": \"glass\", \"ior\": 1.5, \"albedo\": 1}"), 5,
      "materials.glass", "unknown field 'albedo'");
  expect_scene_error(with_line(2,
                               "  \"camera\": {\"position\": [0, 2, 5], \"target\": [0, 0, 0]},"
                               " \"lights2\": [],"),
                     2, "", "unknown field 'lights2'");
  expect_scene_error(with_line(12, "     \"radius\": 0.5, \"radius\": 0.6,"), 12, "shapes[2]",
                     "duplicate field 'radius'");
}

TEST(SceneErrors, UnknownMaterialName) {
  expect_scene_error(with_line(13, "     \"material\": \"whit\"}"), 13, "shapes[2].material",
                     "unknown material 'whit' (materials: white, glass)");
}

TEST(SceneErrors, MissingRequiredField) {
  std::vector<std::string> lines = base_lines();
  lines[11] = "";  // no radius
  expect_scene_error(join_lines(lines), 10, "shapes[2]", "missing field 'radius'");
  expect_scene_error(with_line(2, "  \"camera\": {\"position\": [0, 2, 5]},"), 2, "camera",
                     "missing field 'target'");
  expect_scene_error(
      with_line(8, "    {\"type\": \"plane\", \"normal\": [0, 1, 0], \"material\": \"white\"},"), 8,
      "shapes[0]", "missing field 'offset' or 'point'");
}

TEST(SceneErrors, UnknownTypeString) {
  expect_scene_error(with_line(5, "    \"glass\": {\"type\": \"glas\", \"ior\": 1.5}"), 5,
                     "materials.glass.type",
                     "unknown material type 'glas' (diffuse, mirror, glass)");
  expect_scene_error(with_line(10, "    {\"type\": \"sphre\","), 10, "shapes[2].type",
                     "unknown shape type 'sphre'");
  expect_scene_error(
      with_line(16, "    {\"type\": \"spot\", \"position\": [0, 5, 0], \"power\": 100}"), 16,
      "lights[0].type", "unknown light type 'spot' (point, rect)");
  expect_scene_error(with_line(2,
                               "  \"camera\": {\"position\": [0, 2, 5], \"target\": [0, 0, 0]},"
                               " \"render\": {\"kernel\": \"gauss\"},"),
                     2, "render.kernel", "unknown kernel 'gauss' (linear, smoothstep)");
}

TEST(SceneErrors, ValuesOutOfRange) {
  expect_scene_error(
      with_line(2, "  \"camera\": {\"position\": [0, 2, 5], \"target\": [0, 2, 5]},"), 2,
      "camera.target", "must differ from position");
  expect_scene_error(with_line(4, "    \"white\": {\"type\": \"diffuse\", \"albedo\": 1.5},"), 4,
                     "materials.white.albedo", "must be in [0, 1.0]");
  expect_scene_error(with_line(5, "    \"glass\": {\"type\": \"glass\", \"ior\": 0}"), 5,
                     "materials.glass.ior", "must be > 0 (got 0)");
  expect_scene_error(with_line(16,
                               "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100, "
                               "\"photons\": [65536, 65536]}"),
                     16, "lights[0].photons", "fewer than 2^31");
  expect_scene_error(
      with_line(16,
                "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100, "
                "\"aim\": {\"corner\": [0, 0, 0], \"u\": [1, 0, 0], \"v\": [2, 0, 0]}}"),
      16, "lights[0].aim.v", "must not be parallel to u");
}

TEST(SceneErrors, DispersionForms) {
  auto glass = [](const std::string& rest) {
    return with_line(5, "    \"glass\": {\"type\": \"glass\"" + rest + "}");
  };
  expect_scene_error(glass(", \"dispersion\": \"crown\""), 5, "materials.glass.dispersion",
                     "unknown glass 'crown' (BK7, fused-silica, flint, diamond, water)");
  expect_scene_error(glass(", \"ior\": 1.5, \"dispersion\": \"BK7\""), 5,
                     "materials.glass.dispersion", "gives the index itself");
  expect_scene_error(glass(", \"dispersion\": {\"abbe\": 0}"), 5,
                     "materials.glass.dispersion.abbe", "must be > 0");
  expect_scene_error(glass(", \"dispersion\": {\"cauchy\": [0, 0.004]}"), 5,
                     "materials.glass.dispersion.cauchy[0]", "A must be > 0");
  expect_scene_error(glass(", \"dispersion\": {\"sellmeier\": [[1.0, -0.1]]}"), 5,
                     "materials.glass.dispersion.sellmeier[0]", "C must be >= 0");
  expect_scene_error(glass(", \"dispersion\": {\"abbe\": 30, \"cauchy\": [1.5, 0.004]}"), 5,
                     "materials.glass.dispersion", "expected one of abbe, cauchy, sellmeier");
  // The accepted forms give the glass its d-line index and a series about it.
  const Scene bk7 = load_scene_json(glass(", \"dispersion\": \"BK7\""), "bk7.json");
  EXPECT_NEAR(bk7.materials[1].ior, 1.5168f, 2e-4f);
  EXPECT_GT(bk7.materials[1].dispersion.x, 0.0f);
  const Scene cauchy = load_scene_json(glass(", \"dispersion\": {\"cauchy\": [1.5, 0.0042]}"), "c.json");
  EXPECT_NEAR(cauchy.materials[1].ior, 1.5f + 0.0042f / (0.58756f * 0.58756f), 1e-5f);
  EXPECT_NEAR(cauchy.materials[1].dispersion.x, 0.0042f, 1e-6f);
}

TEST(SceneErrors, PlanesAloneNeedBounds) {
  std::vector<std::string> lines = base_lines();
  lines[7] =
      "    {\"type\": \"plane\", \"normal\": [0, 1, 0], \"offset\": 0, \"material\": \"white\"}";
  for (size_t i = 8; i < 13; ++i) lines[i] = "";
  expect_scene_error(join_lines(lines), 7, "shapes", "needs 'bounds'");
  lines[1] += " \"bounds\": {\"min\": [-1, 0, -1], \"max\": [1, 1, 1]},";
  EXPECT_NO_THROW(load_scene_json(join_lines(lines), "x.json"));
}

TEST(SceneErrors, BlobLimits) {
  std::string blobs;
  for (int i = 0; i < 33; ++i)
    blobs += std::string(i ? ", " : "") + "{\"center\": [0, 1, 0], \"radius\": 1}";
  expect_scene_error(
      with_line(
          9, "    {\"type\": \"metaballs\", \"material\": \"glass\", \"blobs\": [" + blobs + "]},"),
      9, "shapes[1].blobs", "at most 32 blobs");
  expect_scene_error(with_line(9,
                               "    {\"type\": \"metaballs\", \"material\": \"glass\", "
                               "\"threshold\": 2, \"blobs\": [{\"center\": [0, 1, 0], "
                               "\"radius\": 1}]},"),
                     9, "shapes[1].blobs", "below the blobs' total weight");
}

TEST(SceneErrors, AimRectangleForms) {
  // center/size without a normal faces the light; cross(u, v) is along the normal.
  Scene s = load_scene_json(
      with_line(16,
                "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100, "
                "\"aim\": {\"center\": [0, 1, 0], \"size\": [2, 3]}}"),
      "x.json");
  const Light& l = s.lights[0];
  EXPECT_EQ(l.type, LIGHT_POINT_AIMED);
  EXPECT_NEAR(length(l.edge_u), 2.0f, 1e-6f);
  EXPECT_NEAR(length(l.edge_v), 3.0f, 1e-6f);
  EXPECT_NEAR(length(normalize(cross(l.edge_u, l.edge_v)) - vec3(0.0f, 1.0f, 0.0f)), 0.0f, 1e-6f);
  vec3 centre = l.corner + 0.5f * l.edge_u + 0.5f * l.edge_v;
  EXPECT_NEAR(length(centre - vec3(0.0f, 1.0f, 0.0f)), 0.0f, 1e-6f);
  expect_scene_error(with_line(16,
                               "    {\"type\": \"point\", \"position\": [0, 5, 0], \"power\": 100, "
                               "\"aim\": {\"center\": [0, 1, 0], \"u\": [1, 0, 0]}}"),
                     16, "lights[0].aim", "either as corner/u/v or as center/size/normal");
}

TEST(SceneErrors, MissingFileIsAnInputError) {
  try {
    load_scene_file("/nonexistent/scene.json");
    ADD_FAILURE() << "no error";
  } catch (const SceneError&) {
    ADD_FAILURE() << "a missing file has no line";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "cannot open scene file '/nonexistent/scene.json': No such file or directory");
  }
}

// ---- Hostile files: bounded work, the documented one-line errors (issue 9) ----------------------

TEST(SceneHostile, NestingDeeperThan64IsRefusedAtItsLine) {
  // One bracket a line: the 64th '[' opens level 65 (the root object is level 1).
  std::string text = "{\n\"description\":\n";
  for (int i = 0; i < 100; ++i) text += "[\n";
  for (int i = 0; i < 100; ++i) text += "]";
  text += "}\n";
  expect_scene_error(text, 66, "", "nested deeper than 64 levels");
}

TEST(SceneHostile, NestingOf64LevelsIsParsed) {
  // 63 arrays in the root object: parsed, then refused for what it is.
  std::string text = "{\"description\": " + std::string(63, '[') + std::string(63, ']') + "}";
  expect_scene_error(text, 1, "description", "expected a string, got an array");
}

TEST(SceneHostile, DeepNestingOfAHugeFileIsRefusedWithoutExhaustingMemory) {
  // 200,000 levels (the reproduction, which ended in std::bad_alloc).
  for (char open : {'[', '{'}) {
    std::string text = "{\"description\": ";
    for (int i = 0; i < 200000; ++i) text += open == '[' ? "[" : "{\"a\":";
    expect_scene_error(text, 1, "", "nested deeper than 64 levels");
  }
}

TEST(SceneHostile, ManyMaterialsLoadInOrderAndShapesFindTheirs) {
  // 50,000 keys in one object (quadratic before: 27 s); file order is kept.
  std::vector<std::string> lines = base_lines();
  std::string materials;
  for (int i = 0; i < 50000; ++i)
    materials += "\"m" + std::to_string(i) + "\": {\"type\": \"diffuse\", \"albedo\": " +
                 (i == 49999 ? "0.25" : "0.5") + "}, ";
  lines[3] = "    " + materials + lines[3].substr(4);
  lines[12] = "     \"material\": \"m49999\"}";
  Scene s = load_scene_json(join_lines(lines), "x.json");
  ASSERT_EQ(s.materials.size(), 50002u);
  EXPECT_EQ(s.material_names[0], "m0");
  EXPECT_EQ(s.material_names[49999], "m49999");
  EXPECT_EQ(s.material_names[50000], "white");
  EXPECT_EQ(s.shapes[2].material, 49999u);
  EXPECT_EQ(s.materials[49999].color.x, 0.25f);
  // The lines still point at the right member, the duplicate check still holds.
  lines[3] = "    " + materials + "\"m7\": {\"type\": \"diffuse\"},";
  expect_scene_error(join_lines(lines), 4, "materials", "duplicate field 'm7'");
  lines[3] = "    " + materials + "\n\"w\": {\"type\": \"diffuse\", \"albedo\": 2},";
  expect_scene_error(join_lines(lines), 5, "materials.w.albedo", "must be in [0, 1.0]");
}

TEST(SceneHostile, BytesAfterANulAreNotIgnored) {
  std::string valid = join_lines(base_lines());
  ASSERT_NO_THROW(load_scene_json(valid, "x.json"));
  expect_scene_error(valid + std::string(1, '\0') + "junk", 19, "", "a NUL byte");
  std::string inside = with_line(12, "     \"radius\": 0.5,");
  inside.insert(inside.find("0.5,"), 1, '\0');
  expect_scene_error(inside, 12, "", "a NUL byte");
}

TEST(SceneHostile, NumbersBeyondTheFloatRangeAreNamedAsWritten) {
  expect_scene_error(with_line(12, "     \"radius\": 1e39,"), 12, "shapes[2].radius",
                     "number out of range (got 1e+39)");
  // Beyond the double range too: infinity would print as "null".
  expect_scene_error(with_line(12, "     \"radius\": -1e400,"), 12, "shapes[2].radius",
                     "number out of range (got -1e400)");
  expect_scene_error(with_line(11, "     \"center\": [2, 1e999, 0],"), 11, "shapes[2].center[1]",
                     "number out of range (got 1e999)");
}

TEST(SceneHostile, ACameraFarAwayIsNamedAsSuch) {
  // 3e38 is a float, but the view vector's length is not: not "the view direction is vertical".
  expect_scene_error(
      with_line(2, "  \"camera\": {\"position\": [3e38, 3e38, 0], \"target\": [0, 0, 0]},"), 2,
      "camera.target", "too far from position");
  expect_scene_error(
      with_line(2, "  \"camera\": {\"position\": [0, 3e38, 0], \"target\": [0, -3e38, 0]},"), 2,
      "camera.target", "too far from position");
}

TEST(SceneHostile, AFileThatIsNotAFileOrDoesNotFitIsRefusedBeforeReading) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "caustics_scene_test";
  std::filesystem::create_directories(dir / "folder.json");
  try {
    load_scene_file((dir / "folder.json").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_scene_file("/dev/zero"), InputError);  // a device: endless
  // 2 MiB of valid JSON against 16 MiB of memory: refused before it is read.
  const std::filesystem::path big = dir / "big.json";
  std::ofstream(big) << join_lines(base_lines()) << std::string(2u << 20, ' ');
  ASSERT_EQ(::setenv("CAUSTICS_MAX_MEMORY", "16M", 1), 0);
  try {
    load_scene_file(big.string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(2 MiB) needs about 32 MiB of memory to load, but 16 MiB"),
              std::string::npos)
        << e.what();
  }
  ::unsetenv("CAUSTICS_MAX_MEMORY");
  EXPECT_NO_THROW(load_scene_file(big.string()));
}

TEST(SceneHostile, NamesFromTheFileCannotBreakTheOneLineRule) {
  // "\n" in a JSON string is a newline in the name; the message shows it escaped.
  expect_scene_error(with_line(5, "    \"glass\": {\"type\": \"gl\\nass\\u001b\", \"ior\": 1.5}"), 5,
                     "materials.glass.type", "unknown material type 'gl\\nass\\x1b'");
  expect_scene_error(with_line(13, "     \"m\\ta\\r\": \"white\"}"), 13, "shapes[2]",
                     "unknown field 'm\\ta\\r'");
  // Thousands of materials are not listed in full.
  std::vector<std::string> lines = base_lines();
  std::string materials;
  for (int i = 0; i < 1000; ++i)
    materials += "\"m" + std::to_string(i) + "\": {\"type\": \"diffuse\"}, ";
  lines[3] = "    " + materials + lines[3].substr(4);
  lines[12] = "     \"material\": \"none\"}";
  expect_scene_error(join_lines(lines), 13, "shapes[2].material",
                     "(materials: m0, m1, m2, m3, m4, m5, m6, m7, m8, m9, m10, m11, and 990 more)");
}
