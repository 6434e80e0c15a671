// Triangle meshes and the BVH: the builder's invariants, traversal against a brute-force loop,
// the loaders (OBJ, glTF) and their errors, the lathe, and the optics that meshes make
// checkable: a tessellated sphere against the analytic one, the flat water surface's
// transmission, glass/water interfaces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/bvh.h"
#include "core/error.h"
#include "core/mesh.h"
#include "core/scene.h"
#include "core/settings.h"
#include "cpu/pipeline.h"
#include "shared/intersect.h"
#include "shared/sampling.h"
#include "shared/trace.h"
#include "test_scenes.h"

#include "core/tinygltf.h"

namespace caustics {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("caustics_mesh_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// ---- The builder --------------------------------------------------------------------------------

std::vector<Aabb> random_boxes(size_t n, uint seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  std::uniform_real_distribution<float> s(0.01f, 0.5f);
  std::vector<Aabb> boxes(n);
  for (Aabb& b : boxes) {
    vec3 c(u(rng), u(rng), u(rng));
    vec3 h(s(rng), s(rng), s(rng));
    b.lo = c - h;
    b.hi = c + h;
  }
  return boxes;
}

TEST(Bvh, EveryPrimitiveOnceInBoxesThatContainTheirChildren) {
  for (size_t n : {size_t(1), size_t(2), size_t(7), size_t(1000), size_t(40000)}) {
    std::vector<Aabb> boxes = random_boxes(n, uint(n));
    Bvh bvh = build_bvh(boxes);
    ASSERT_EQ(bvh.order.size(), n);
    std::vector<int> seen(n, 0);
    for (uint p : bvh.order) seen[p]++;
    for (size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1) << "primitive " << i;
    EXPECT_LT(bvh.depth + 1u, BVH_STACK_SIZE);
    size_t in_leaves = 0;
    for (size_t i = 0; i < bvh.nodes.size(); ++i) {
      const BvhNode& node = bvh.nodes[i];
      auto contains = [&](vec3 lo, vec3 hi) {
        return all(lessThanEqual(node.lo, lo)) && all(greaterThanEqual(node.hi, hi));
      };
      if (node.count > 0u) {
        in_leaves += node.count;
        EXPECT_LE(node.count, 8u);
        for (uint p = node.first; p < node.first + node.count; ++p)
          EXPECT_TRUE(contains(boxes[bvh.order[p]].lo, boxes[bvh.order[p]].hi));
      } else {
        ASSERT_LT(node.first, bvh.nodes.size());
        ASSERT_GT(node.first, i + 1);
        EXPECT_TRUE(contains(bvh.nodes[i + 1].lo, bvh.nodes[i + 1].hi));
        EXPECT_TRUE(contains(bvh.nodes[node.first].lo, bvh.nodes[node.first].hi));
      }
    }
    EXPECT_EQ(in_leaves, n);
  }
}

TEST(Bvh, CoincidentCentresStillSplitAndStayShallow) {
  std::vector<Aabb> boxes(5000);
  for (size_t i = 0; i < boxes.size(); ++i) {
    boxes[i].lo = vec3(-1.0f - float(i) * 1e-4f);
    boxes[i].hi = vec3(1.0f + float(i) * 1e-4f);
  }
  Bvh bvh = build_bvh(boxes);
  EXPECT_LT(bvh.depth + 1u, BVH_STACK_SIZE);
  for (const BvhNode& node : bvh.nodes) EXPECT_LE(node.count, 4u);
}

TEST(Bvh, RefitFollowsMovedPrimitivesAndLevelsOrderChildrenFirst) {
  std::vector<Aabb> boxes = random_boxes(3000, 5u);
  Bvh bvh = build_bvh(boxes);
  std::vector<Aabb> moved(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i) {
    moved[i] = boxes[bvh.order[i]];
    moved[i].lo.y += 3.0f;
    moved[i].hi.y += 3.0f;
  }
  std::vector<BvhNode> nodes = bvh.nodes;
  refit_bvh(nodes, moved);
  EXPECT_NEAR(nodes[0].lo.y, bvh.nodes[0].lo.y + 3.0f, 1e-4f);
  EXPECT_NEAR(nodes[0].hi.y, bvh.nodes[0].hi.y + 3.0f, 1e-4f);
  BvhLevels levels = bvh_levels(bvh.nodes);
  ASSERT_EQ(levels.nodes.size(), bvh.nodes.size());
  std::vector<size_t> place(bvh.nodes.size());
  for (size_t i = 0; i < levels.nodes.size(); ++i) place[levels.nodes[i]] = i;
  for (size_t i = 0; i < bvh.nodes.size(); ++i) {
    if (bvh.nodes[i].count > 0u) continue;
    // Both children come in an earlier group than their parent.
    auto group = [&](size_t node) {
      size_t g = 0;
      while (levels.level_offsets[g + 1] <= place[node]) ++g;
      return g;
    };
    EXPECT_LT(group(i + 1), group(i));
    EXPECT_LT(group(bvh.nodes[i].first), group(i));
  }
}

// A long thin triangle is entered as pieces: each piece's box lies in the triangle's, every
// point of the triangle lies in some piece's box, and the regions, clipped again after the
// corners move, still cover the moved triangle.
TEST(Bvh, TrianglePiecesCoverTheTriangleBeforeAndAfterItMoves) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto point = [&](vec3 a, vec3 b, vec3 c) {
    float r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1.0f) {
      r1 = 1.0f - r1;
      r2 = 1.0f - r2;
    }
    return a + r1 * (b - a) + r2 * (c - a);
  };
  auto inside = [](vec3 p, const Aabb& b) {
    const float slack = 1e-5f;
    return p.x >= b.lo.x - slack && p.y >= b.lo.y - slack && p.z >= b.lo.z - slack &&
           p.x <= b.hi.x + slack && p.y <= b.hi.y + slack && p.z <= b.hi.z + slack;
  };
  size_t split = 0;
  for (int t = 0; t < 200; ++t) {
    // Slivers (a fan's: from a centre to two close points 1-3 units away) and random triangles.
    const vec3 a(u(rng), u(rng), u(rng));
    const vec3 dir = normalize(vec3(u(rng), u(rng), u(rng)) - 0.5f);
    const vec3 b = t % 2 ? a + (1.0f + 2.0f * u(rng)) * dir : vec3(u(rng), u(rng), u(rng)) * 3.0f;
    const vec3 c = b + 0.01f * (vec3(u(rng), u(rng), u(rng)) - 0.5f);
    std::vector<TrianglePiece> pieces;
    split_triangle(a, b, c, 0.1f, 8, pieces);
    ASSERT_FALSE(pieces.empty());
    split += pieces.size() > 1;
    Aabb whole;
    whole.grow(a);
    whole.grow(b);
    whole.grow(c);
    for (const TrianglePiece& piece : pieces) {
      EXPECT_TRUE(inside(piece.box.lo, whole) && inside(piece.box.hi, whole));
      const vec3 d = piece.box.hi - piece.box.lo;
      EXPECT_LE(std::max(d.x, std::max(d.y, d.z)), 0.1f + 1e-5f);  // 8 cuts halve 3 units enough
      const Aabb again = clipped_triangle_bounds(a, b, c, piece.region);
      EXPECT_TRUE(inside(again.lo, piece.box) && inside(again.hi, piece.box));
    }
    for (int k = 0; k < 200; ++k) {
      const vec3 p = point(a, b, c);
      EXPECT_TRUE(std::any_of(pieces.begin(), pieces.end(),
                              [&](const TrianglePiece& piece) { return inside(p, piece.box); }))
          << "triangle " << t;
    }
    // The corners move (a refit): the regions' clipped boxes still hold the whole triangle.
    const vec3 shift(0.7f, -0.4f, 0.2f);
    const vec3 ma = a + shift, mb = b * 1.1f + shift, mc = c - 0.05f * dir;
    std::vector<Aabb> moved;
    for (const TrianglePiece& piece : pieces)
      moved.push_back(clipped_triangle_bounds(ma, mb, mc, piece.region));
    for (int k = 0; k < 200; ++k) {
      const vec3 p = point(ma, mb, mc);
      EXPECT_TRUE(std::any_of(moved.begin(), moved.end(),
                              [&](const Aabb& box) { return inside(p, box); }))
          << "moved triangle " << t;
    }
  }
  EXPECT_GT(split, 100u);  // the slivers, at least, were cut
}

// ---- Traversal against brute force ----------------------------------------------------------------

// A scene of analytic shapes and meshes: a room's planes, spheres, a box, a prism, metaballs,
// a lathe sphere and a soup of random triangles.
Scene mixed_scene() {
  Scene s = test_scenes::glass_over_floor(SHAPE_METABALLS, 2.0f, 7.0f, 1.0f, 8);
  s.shapes.push_back(Shape{SHAPE_SPHERE, 1, 0, 0, vec4(2.0f, 1.0f, 0.0f, 0.7f), vec4(0.0f)});
  s.shapes.push_back(Shape{SHAPE_BOX, 0, 0, 0, vec4(-3.0f, 0.0f, -3.0f, 0.0f), vec4(-2.0f, 1.0f, -2.0f, 0.0f)});
  s.shapes.push_back(Shape{SHAPE_PRISM, 1, 0, 0, vec4(-2.0f, 2.0f, 2.0f, 0.5f), vec4(0.5f, 1.0f, 0.0f, 0.0f)});
  s.shapes.push_back(Shape{SHAPE_PLANE, 0, 0, 0, vec4(1.0f, 0.0f, 0.0f, 3.9f), vec4(0.0f)});
  add_mesh(s, test_scenes::lathe_sphere(vec3(-1.0f, 3.5f, -1.0f), 0.6f, 24, 32), 1u);
  TriangleMesh soup;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.5f, 3.5f);
  std::uniform_real_distribution<float> e(-0.4f, 0.4f);
  for (uint i = 0; i < 3000; ++i) {
    vec3 c(u(rng), 4.0f + 0.5f * u(rng), u(rng));
    for (int k = 0; k < 3; ++k) soup.positions.push_back(c + vec3(e(rng), e(rng), e(rng)));
    soup.triangles.push_back(uvec3(3 * i, 3 * i + 1, 3 * i + 2));
  }
  add_mesh(s, soup, 0u);
  finalize_scene(s);
  return s;
}

std::vector<Ray> random_rays(const Scene& scene, size_t n, uint seed) {
  std::vector<Ray> rays;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t i = 0; i < n; ++i) {
    vec3 o = mix(scene.bounds_min, scene.bounds_max, vec3(u(rng), u(rng), u(rng)));
    rays.push_back(make_ray(o, sphere_direction(u(rng), u(rng)), 0.0f, T_INFINITY));
  }
  return rays;
}

// The shape of the closest hit along the ray over every primitive in turn (~0u: none), and its t.
uint closest_by_brute_force(const Scene& scene, const SceneBuffers& b, const Ray& ray,
                            float& best_t) {
  best_t = ray.tmax;
  uint best_shape = ~0u;
  for (uint p = 0; p < uint(scene.prims.size()); ++p) {
    float t;
    vec3 n;
    vec2 uv;
    if (intersect_primitive(b, p, make_ray(ray.origin, ray.dir, ray.tmin, best_t), false, t, n, uv)) {
      best_t = t;
      best_shape = scene.prims[p].shape;
    }
  }
  return best_shape;
}

// The BVH traversal against closest_by_brute_force on each ray: the same shape hit (or none),
// at the same t, occluded() where anything is hit, a unit normal. Returns the rays that hit
// (that hit shape `counted`, where given).
size_t expect_brute_force_hits(const Scene& scene, const std::vector<Ray>& rays,
                               uint counted = ~0u) {
  RenderSettings settings = default_settings(scene);
  FrameParams frame = make_frame_params(scene, settings, make_voxel_grid(scene, 0.1f, 1u << 20));
  SceneBuffers b = cpu::scene_buffers(scene, frame);
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray& ray = rays[i];
    float best_t;
    const uint best_shape = closest_by_brute_force(scene, b, ray, best_t);
    Hit hit;
    const bool found = intersect_scene(b, ray, hit);
    EXPECT_EQ(found, best_shape != ~0u) << "ray " << i;
    EXPECT_EQ(occluded(b, ray), found) << "ray " << i;
    if (!found || best_shape == ~0u) continue;
    hits += counted == ~0u || hit.shape == counted;
    EXPECT_EQ(hit.shape, best_shape) << "ray " << i;
    EXPECT_NEAR(hit.t, best_t, 1e-5f * std::max(1.0f, best_t)) << "ray " << i;
    EXPECT_NEAR(length(hit.normal), 1.0f, 1e-4f) << "ray " << i;
    EXPECT_GE(dot(hit.shading, hit.normal), 0.0f) << "ray " << i;
  }
  return hits;
}

TEST(BvhTraversal, SameHitsAsEveryPrimitiveInTurn) {
  Scene scene = mixed_scene();
  ASSERT_GT(scene.nodes.size(), 100u);
  EXPECT_GT(expect_brute_force_hits(scene, random_rays(scene, 20000, 3u)), 15000u);
  // (the rest leave through the open top)
}

// A fan of slivers (a lathe's disk from its axis) among short triangles: the slivers enter the
// BVH as pieces, and the traversal still finds what a loop over the triangles finds, before
// and after the vertices move and the BVH is refitted.
TEST(BvhTraversal, SplitTrianglesGiveTheSameHitsBeforeAndAfterARefit) {
  Scene scene = test_scenes::glass_over_floor(SHAPE_SPHERE, 2.0f, 7.0f, 1.0f, 8);
  const uint fan =
      add_mesh(scene, lathe_mesh({vec2(0.0f, 1.0f), vec2(2.0f, 1.0f)}, 128, 30.0f), 0u);
  add_mesh(scene, test_scenes::lathe_sphere(vec3(0.0f, 3.0f, 0.0f), 1.0f, 24, 32), 1u);
  finalize_scene(scene);
  ASSERT_FALSE(scene.pieces.empty());
  const size_t triangles = scene.triangles.size();
  EXPECT_GT(scene.prims.size(), scene.unbounded_count + triangles);  // pieces share triangles
  auto check = [&](const char* when) {
    SCOPED_TRACE(when);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Ray> rays;
    for (int i = 0; i < 6000; ++i) {
      // From above and below the disk, towards it.
      const vec3 o(4.0f * u(rng) - 2.0f, i % 2 ? 2.5f : 0.3f, 4.0f * u(rng) - 2.0f);
      const vec3 target(3.0f * u(rng) - 1.5f, 1.0f, 3.0f * u(rng) - 1.5f);
      rays.push_back(make_ray(o, normalize(target - o), 0.0f, T_INFINITY));
    }
    EXPECT_GT(expect_brute_force_hits(scene, rays, fan), 1500u);  // the rays aim at the fan
  };
  check("built");
  for (Vertex& v : scene.vertices) v.position += vec3(0.3f * v.position.z, 0.2f, -0.1f);  // shear
  finalize_scene(scene);  // the same primitives: a refit
  EXPECT_FALSE(scene.pieces.empty());
  check("refitted");
}

// Pieces stay within their budget (one more a triangle in all): a mesh of short triangles and a
// third as many slivers 2000 times longer, each of which would make 256 pieces at the median's
// length, is cut coarser, and rays still find what a loop over the primitives finds.
TEST(BvhTraversal, SplitTrianglesStayWithinTheirBudget) {
  Scene scene = test_scenes::glass_over_floor(SHAPE_SPHERE, 2.0f, 7.0f, 1.0f, 8);
  TriangleMesh mesh;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const uint n = 3000;
  for (uint i = 0; i < n + n / 3u; ++i) {
    const vec3 a(4.0f * u(rng) - 2.0f, 0.5f + 2.0f * u(rng), 4.0f * u(rng) - 2.0f);
    const vec3 d = normalize(vec3(u(rng), u(rng), u(rng)) - 0.5f);
    const float length = i < n ? 0.002f : 4.0f;
    for (const vec3& p : {a, a + length * d, a + length * d + vec3(0.0f, 0.001f, 0.0f)})
      mesh.positions.push_back(p);
    mesh.triangles.push_back(uvec3(3 * i, 3 * i + 1, 3 * i + 2));
  }
  add_mesh(scene, mesh, 0u);
  finalize_scene(scene);
  ASSERT_FALSE(scene.pieces.empty());
  const size_t bounded = scene.prims.size() - scene.unbounded_count;
  EXPECT_LE(bounded - 1u, 2u * scene.triangles.size());  // the sphere, the triangles, the pieces
  EXPECT_GT(expect_brute_force_hits(scene, random_rays(scene, 3000, 5u)), 1000u);
}

// A closed mesh does not leak: rays from inside a tessellated sphere all meet it, from the
// inside (the geometric normal faces away from them).
TEST(BvhTraversal, ClosedMeshHasNoCracks) {
  Scene scene = test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 8, 37, 53);
  RenderSettings settings = default_settings(scene);
  FrameParams frame = make_frame_params(scene, settings, make_voxel_grid(scene, 0.1f, 1u << 20));
  SceneBuffers b = cpu::scene_buffers(scene, frame);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 100000; ++i) {
    vec3 o = vec3(0.0f, 2.0f, 0.0f) + 0.3f * (vec3(u(rng), u(rng), u(rng)) - 0.5f);
    Hit hit;
    Ray ray = make_ray(o, sphere_direction(u(rng), u(rng)), 0.0f, T_INFINITY);
    ASSERT_TRUE(intersect_scene(b, ray, hit)) << i;
    ASSERT_EQ(hit.shape, 1u) << i;
    ASSERT_GT(dot(hit.normal, ray.dir), 0.0f) << i;
  }
}

// ---- Loaders -------------------------------------------------------------------------------------

const char* kCubeObj = R"(# a unit cube, faces as quads
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 4 8 7 3
f 1 5 8 4
f 2 3 7 6
)";

TEST(MeshFiles, ObjQuadsTriangulatedAndCreasedNormalsSplitAtEdges) {
  fs::path p = temp_dir() / "cube.obj";
  write_file(p, kCubeObj);
  MeshFile f = load_mesh_file(p.string());
  ASSERT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.parts[0].triangles.size(), 12u);
  EXPECT_EQ(f.parts[0].positions.size(), 8u);
  EXPECT_TRUE(f.parts[0].normals.empty());
  TriangleMesh flat = f.parts[0];
  smooth_normals(flat, 60.0f);  // the cube's 90-degree edges stay sharp
  EXPECT_EQ(flat.positions.size(), 24u);
  for (uvec3 t : flat.triangles) {
    vec3 g = normalize(cross(flat.positions[t.y] - flat.positions[t.x],
                             flat.positions[t.z] - flat.positions[t.x]));
    for (int c = 0; c < 3; ++c) EXPECT_GT(dot(flat.normals[t[c]], g), 0.999f);
    // Outward: away from the cube's centre.
    EXPECT_GT(dot(g, flat.positions[t.x] - vec3(0.5f)), 0.0f);
  }
  TriangleMesh round = f.parts[0];
  smooth_normals(round, 100.0f);  // now every corner averages its three faces
  EXPECT_EQ(round.positions.size(), 8u);
  for (size_t v = 0; v < round.positions.size(); ++v)
    EXPECT_NEAR(dot(round.normals[v], normalize(round.positions[v] - vec3(0.5f))), 1.0f, 1e-5f);
}

TEST(MeshFiles, ObjNormalsFromTheFileOrientTheWinding) {
  fs::path p = temp_dir() / "tri.obj";
  // Wound clockwise seen from +z, with normals that say +z.
  write_file(p, "v 0 0 0\nv 0 1 0\nv 1 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  MeshFile f = load_mesh_file(p.string());
  ASSERT_EQ(f.parts[0].normals.size(), 3u);
  TriangleMesh m = f.parts[0];
  orient_by_normals(m);
  uvec3 t = m.triangles[0];
  EXPECT_GT(cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]).z, 0.0f);
}

void expect_mesh_error(const std::string& text, const std::string& name, const std::string& needle) {
  fs::path p = temp_dir() / name;
  if (!text.empty()) write_file(p, text);
  try {
    load_mesh_file(p.string());
    FAIL() << "no error for " << name;
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find(p.string()), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(MeshFiles, ErrorsNameTheFileAndWhatIsWrong) {
  expect_mesh_error("", "missing.obj", "cannot open");
  expect_mesh_error("v 0 0 0\nv 1 0 0\nf 1 2 9\n", "bad-index.obj",
                    "triangle 1: vertex index 9 out of range (2 vertices)");
  expect_mesh_error("v 0 0 0\nv 1 0 0\n", "empty.obj", "no triangles");
  expect_mesh_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "degenerate.obj", "no triangles");
  expect_mesh_error("solid x\n", "model.stl", "unknown mesh format");
  expect_mesh_error("{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [", "broken.gltf", "");
  expect_mesh_error("{\"asset\": {\"version\": \"2.0\"}}", "nothing.gltf", "no triangles");
  expect_mesh_error("not a glb", "bad.glb", "");
}

// A glTF model with two nodes (a translated, scaled child), one triangle each, in a glass and
// a metal material, written by tinygltf itself.
tinygltf::Model two_triangle_model() {
  tinygltf::Model model;
  model.asset.version = "2.0";
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t idx[3] = {0, 1, 2};
  tinygltf::Buffer buffer;
  buffer.data.resize(sizeof pos + sizeof idx + 2);
  std::memcpy(buffer.data.data(), pos, sizeof pos);
  std::memcpy(buffer.data.data() + sizeof pos, idx, sizeof idx);
  model.buffers.push_back(buffer);
  tinygltf::BufferView pv;
  pv.buffer = 0;
  pv.byteLength = sizeof pos;
  tinygltf::BufferView iv;
  iv.buffer = 0;
  iv.byteOffset = sizeof pos;
  iv.byteLength = sizeof idx;
  model.bufferViews = {pv, iv};
  tinygltf::Accessor pa;
  pa.bufferView = 0;
  pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  pa.type = TINYGLTF_TYPE_VEC3;
  pa.count = 3;
  pa.minValues = {0, 0, 0};
  pa.maxValues = {1, 1, 0};
  tinygltf::Accessor ia;
  ia.bufferView = 1;
  ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  ia.type = TINYGLTF_TYPE_SCALAR;
  ia.count = 3;
  model.accessors = {pa, ia};
  tinygltf::Material glass;
  glass.name = "glass";
  glass.extensions["KHR_materials_transmission"] =
      tinygltf::Value(tinygltf::Value::Object{{"transmissionFactor", tinygltf::Value(1.0)}});
  glass.extensions["KHR_materials_ior"] =
      tinygltf::Value(tinygltf::Value::Object{{"ior", tinygltf::Value(1.7)}});
  tinygltf::Material metal;
  metal.name = "metal";
  metal.pbrMetallicRoughness.metallicFactor = 1.0;
  metal.pbrMetallicRoughness.baseColorFactor = {0.9, 0.7, 0.3, 1.0};
  model.materials = {glass, metal};
  for (int m = 0; m < 2; ++m) {
    tinygltf::Mesh mesh;
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = 0;
    prim.indices = 1;
    prim.material = m;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
  }
  tinygltf::Node root;
  root.mesh = 0;
  root.children = {1};
  tinygltf::Node child;
  child.mesh = 1;
  child.translation = {0, 0, 5};
  child.scale = {2, 2, 2};
  model.nodes = {root, child};
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  return model;
}

TEST(MeshFiles, GltfNodeTransformsAndMaterials) {
  for (bool binary : {false, true}) {
    fs::path p = temp_dir() / (binary ? "two.glb" : "two.gltf");
    tinygltf::TinyGLTF writer;
    tinygltf::Model model = two_triangle_model();
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, p.string(), true, true, true, binary));
    MeshFile f = load_mesh_file(p.string());
    ASSERT_EQ(f.parts.size(), 2u);
    ASSERT_EQ(f.materials.size(), 2u);
    EXPECT_EQ(f.materials[0].material.type, MATERIAL_GLASS);
    EXPECT_FLOAT_EQ(f.materials[0].material.ior, 1.7f);
    EXPECT_EQ(f.materials[1].material.type, MATERIAL_MIRROR);
    EXPECT_NEAR(f.materials[1].material.color.z, 0.3f, 1e-6f);
    const TriangleMesh& child = f.parts[1];
    EXPECT_EQ(child.material, 1);
    EXPECT_NEAR(child.positions[1].x, 2.0f, 1e-6f);  // scaled by 2 ...
    EXPECT_NEAR(child.positions[1].z, 5.0f, 1e-6f);  // ... and moved 5 along z
    EXPECT_EQ(child.normals.size(), child.positions.size());  // flat normals where none given
  }
  // A broken accessor is named by its field.
  tinygltf::TinyGLTF writer;
  tinygltf::Model model = two_triangle_model();
  model.accessors[1].count = 300;
  fs::path p = temp_dir() / "broken-indices.gltf";
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, p.string(), true, true, true, false));
  try {
    load_mesh_file(p.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("meshes[0].primitives[0].indices (accessor 1): runs past "
                                         "the end of its buffer"),
              std::string::npos)
        << e.what();
  }
}

// One file placed twice (instances), the second time spelt another way: two copies of its
// triangles where each transform puts them, and its own materials made scene materials once.
TEST(MeshFiles, InstancesOfOneFileShareItsMaterials) {
  fs::path dir = temp_dir() / "instances";
  fs::create_directories(dir / "meshes");
  tinygltf::TinyGLTF writer;
  tinygltf::Model model = two_triangle_model();
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, (dir / "meshes" / "two.glb").string(), true,
                                          true, true, true));
  write_file(dir / "scene.json", R"({"camera": {"position": [0, 2, 6], "target": [0, 0, 0]},
  "materials": {"floor": {"type": "diffuse"}},
  "lights": [{"type": "point", "position": [0, 5, 0], "power": 100, "photons": [8, 8]}],
  "shapes": [{"type": "plane", "normal": [0, 1, 0], "offset": 0, "material": "floor"},
    {"type": "mesh", "file": "meshes/two.glb"},
    {"type": "mesh", "file": "./meshes/../meshes/two.glb", "transform": {"translate": [10, 0, 0]}}]})");
  const Scene s = load_scene_file((dir / "scene.json").string());
  const MeshFile once = load_mesh_file((dir / "meshes" / "two.glb").string());
  ASSERT_EQ(s.shapes.size(), 1u + 2u * once.parts.size());
  EXPECT_EQ(s.materials.size(), 1u + once.materials.size());  // the floor, then the file's
  for (size_t k = 0; k < once.parts.size(); ++k) {
    const Shape& first = s.shapes[1 + k];
    const Shape& second = s.shapes[1 + once.parts.size() + k];
    EXPECT_EQ(first.material, second.material) << k;
    EXPECT_NEAR(second.p0.x - first.p0.x, 10.0f, 1e-5f) << k;
    EXPECT_EQ(second.count, first.count) << k;
  }
  EXPECT_EQ(s.material_names[1], "two.glb:" + once.materials[0].name);
}

TEST(MeshFiles, SceneFileMeshesRelativeToTheSceneWithErrorsOnTheFileField) {
  fs::path dir = temp_dir() / "scene";
  fs::create_directories(dir / "meshes");
  write_file(dir / "meshes" / "cube.obj", kCubeObj);
  const std::string head = R"({"camera": {"position": [0, 2, 6], "target": [0, 0, 0]},
  "materials": {"floor": {"type": "diffuse"}, "glass": {"type": "glass", "ior": 1.5},
                "water": {"type": "glass", "ior": 1.33, "outside": "glass"}},
  "lights": [{"type": "point", "position": [0, 5, 0], "power": 100, "photons": [8, 8]}],
  "shapes": [{"type": "plane", "normal": [0, 1, 0], "offset": 0, "material": "floor"},
)";
  write_file(dir / "ok.json", head + R"(
  {"type": "mesh", "file": "meshes/cube.obj", "material": "glass", "normals": "flat",
   "transform": {"scale": 2, "rotate": {"axis": [0, 1, 0], "degrees": 90}, "translate": [0, 1, 0]}}]})");
  Scene s = load_scene_file((dir / "ok.json").string());
  ASSERT_EQ(s.shapes.size(), 2u);
  EXPECT_EQ(s.shapes[1].type, SHAPE_MESH);
  EXPECT_EQ(s.triangles.size(), 12u);
  EXPECT_NEAR(s.shapes[1].p1.y, 3.0f, 1e-5f);  // the box of the scaled, moved cube
  EXPECT_NEAR(s.shapes[1].p0.z, -2.0f, 1e-5f);  // rotated a quarter turn about y: x -> -z
  EXPECT_FLOAT_EQ(s.materials[2].outside_ior, 1.5f);
  EXPECT_NEAR(relative_ior(s.materials[2], 0.0f), 1.33f / 1.5f, 1e-6f);

  write_file(dir / "missing.json", head + R"(
  {"type": "mesh", "file": "meshes/nope.obj", "material": "glass"}]})");
  try {
    load_scene_file((dir / "missing.json").string());
    FAIL();
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("missing.json:7"), std::string::npos) << what;
    EXPECT_NE(what.find("nope.obj"), std::string::npos) << what;
  }
  write_file(dir / "outside.json", head + R"(
  {"type": "lathe", "profile": [[0, 0], [1, 0], [1, 1], [0, 1]], "material": "water"}]})");
  EXPECT_NO_THROW(load_scene_file((dir / "outside.json").string()));
  std::string bad = head + R"({"type": "lathe", "profile": [[0, 0], [1, 0]], "segments": 2, "material": "glass"}]})";
  write_file(dir / "segments.json", bad);
  EXPECT_THROW(load_scene_file((dir / "segments.json").string()), InputError);
}

// ---- Optics through meshes -----------------------------------------------------------------------

// The stored photons' power in rings about the axis, per unit area.
std::vector<double> radial_irradiance(const std::vector<Photon>& map, float r_max, int rings) {
  std::vector<double> e(size_t(rings), 0.0);
  for (const Photon& p : map) {
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    float r = std::hypot(p.position.x, p.position.z);
    int k = int(r / r_max * float(rings));
    if (k < rings) e[size_t(k)] += p.power.x;
  }
  for (int k = 0; k < rings; ++k) {
    double r0 = r_max * k / rings, r1 = r_max * (k + 1) / rings;
    e[size_t(k)] /= PI * (r1 * r1 - r0 * r0);
  }
  return e;
}

// A finely tessellated sphere with smooth normals focuses like the analytic one: the
// irradiance in rings about the caustic's axis agrees within what the facets change.
TEST(MeshOptics, TessellatedSphereCausticMatchesTheAnalyticSphere) {
  Scene analytic = test_scenes::glass_over_floor(SHAPE_SPHERE, 2.0f, 7.0f, 1.0f, 256);
  Scene mesh = test_scenes::glass_mesh_over_floor(2.0f, 7.0f, 1.0f, 256, 96, 192);
  EXPECT_EQ(mesh.triangles.size(), 2u * 96u * 192u - 2u * 192u);
  auto trace = [](const Scene& s) {
    RenderSettings settings = default_settings(s);
    FrameParams frame = make_frame_params(s, settings, make_voxel_grid(s, 0.05f, 1u << 24));
    return cpu::trace_photons(cpu::scene_buffers(s, frame), 2);
  };
  std::vector<double> a = radial_irradiance(trace(analytic), 1.5f, 30);
  std::vector<double> m = radial_irradiance(trace(mesh), 1.5f, 30);
  double total_a = 0.0, total_m = 0.0, diff = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    total_a += a[k];
    total_m += m[k];
    diff += std::abs(a[k] - m[k]);
  }
  EXPECT_NEAR(total_m / total_a, 1.0, 0.01);
  EXPECT_LT(diff / total_a, 0.02) << "the rings' irradiance differs by " << diff / total_a;
  // The focus: the brightest ring is the same.
  EXPECT_EQ(std::max_element(a.begin(), a.end()) - a.begin(),
            std::max_element(m.begin(), m.end()) - m.begin());
}

// Water inside glass: a ray through a glass/water interface (the water's surface with glass
// outside) bends by Snell's law with 1.5 and 1.33, not with air.
TEST(MeshOptics, InterfaceRefractsByTheRelativeIndex) {
  Scene s;
  s.name = "interface";
  s.materials = {test_scenes::diffuse(vec3(0.8f)), test_scenes::glass(1.33f)};
  s.materials[1].outside_ior = 1.5f;
  s.material_names = {"floor", "water-in-glass"};
  s.shapes.push_back(Shape{SHAPE_PLANE, 0, 0, 0, vec4(0.0f, 1.0f, 0.0f, 0.0f), vec4(0.0f)});
  TriangleMesh sheet;  // the interface at y = 1, its normal up (out of the water, into the glass)
  sheet.positions = {vec3(-5, 1, -5), vec3(5, 1, -5), vec3(5, 1, 5), vec3(-5, 1, 5)};
  sheet.triangles = {uvec3(0, 2, 1), uvec3(0, 3, 2)};
  add_mesh(s, sheet, 1u);
  Light l{};
  l.type = LIGHT_POINT;
  l.grid_x = l.grid_y = 1;
  l.power = vec3(1.0f);
  l.position = vec3(0.0f, 3.0f, 0.0f);
  s.lights.push_back(l);
  finalize_scene(s);
  RenderSettings settings = default_settings(s);
  FrameParams frame = make_frame_params(s, settings, make_voxel_grid(s, 0.1f, 1u << 20));
  SceneBuffers b = cpu::scene_buffers(s, frame);
  const float theta = 0.5f;  // incidence in the glass
  Ray ray = make_ray(vec3(-2.0f * std::tan(theta), 3.0f, 0.0f),
                     normalize(vec3(std::sin(theta), -std::cos(theta), 0.0f)), 0.0f, T_INFINITY);
  Hit hit;
  ASSERT_TRUE(intersect_scene(b, ray, hit));
  Interface side = glass_interface(ray.dir, hit.normal, hit.shading, relative_ior(s.materials[1], 0.0f));
  EXPECT_TRUE(side.entering);
  vec3 refracted;
  ASSERT_TRUE(refract_dir(ray.dir, side.normal, side.eta, refracted));
  const float sin_t = 1.5f * std::sin(theta) / 1.33f;
  EXPECT_NEAR(refracted.x, sin_t, 1e-5f);
  EXPECT_NEAR(fresnel_dielectric(side.cos_i, side.eta),
              fresnel_dielectric(std::cos(theta), 1.5f / 1.33f), 1e-6f);
}

}  // namespace
}  // namespace caustics

namespace caustics {
namespace {

// A scene of a floor (y = 0, albedo 0.8) under a far aimed light straight above, with or
// without a flat water surface at y = 1 between them; the camera looks straight down.
Scene floor_under_light(bool water) {
  std::string shapes = R"({"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "floor"})";
  if (water)
    shapes += R"(, {"type": "water", "center": [0, 1, 0], "size": [6, 6], "cells": [4, 4], "material": "water"})";
  return load_scene_json(R"({
    "camera": {"position": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, -1], "fov": 10},
    "bounds": {"min": [-3, 0, -3], "max": [3, 1.5, 3]},
    "ambient": 0, "background": 0,
    "materials": {"floor": {"type": "diffuse", "albedo": 0.8}, "water": {"type": "glass", "ior": 1.333}},
    "shapes": [)" + shapes + R"(],
    "lights": [{"type": "point", "position": [0, 1000, 0], "power": 1.2e7, "photons": [256, 256],
                "aim": {"center": [0, 1, 0], "size": [3, 3], "normal": [0, 1, 0]}}]})",
                         water ? "flat-water" : "dry-floor");
}

// Flat water over a floor: the light crosses the surface once on its way down and the view
// once on its way up, so the floor seen through it is (1 - F)^2 as bright as without it, F the
// Fresnel reflectance at normal incidence, ((n - 1) / (n + 1))^2.
TEST(MeshOptics, FlatWaterTransmitsOneMinusFresnelSquared) {
  auto centre_radiance = [](const Scene& scene) {
    RenderSettings s = default_settings(scene);
    s.image_width = s.image_height = 16;
    s.eps = 0.1f;
    const Image image = cpu::render_frame(scene, s, 2).image;
    double sum = 0.0;
    for (const vec3& p : image.pixels) sum += p.x;
    return sum / double(image.pixels.size());
  };
  const double dry = centre_radiance(floor_under_light(false));
  const double wet = centre_radiance(floor_under_light(true));
  const double f = std::pow((1.333 - 1.0) / (1.333 + 1.0), 2.0);
  ASSERT_GT(dry, 0.0);
  EXPECT_NEAR(wet / dry, (1.0 - f) * (1.0 - f), 0.003) << "dry " << dry << ", wet " << wet;
}

// The ring: parallel light in (nearly) the plane of a circular mirror makes a nephroid whose
// cusp, the paraxial focus of the mirror, lies R/2 from the centre. A gold ring of radius 1 and
// height 0.5 on a table, a light 10^3 units away descending 1 in 4 (so the rays that meet the
// far wall land inside the ring), its photons aimed at a band 0.2 wide about the axis: the
// stored photons in a strip |x| < 0.004 along the axis peak within a voxel (0.02) of z = R/2.
// (In a strip of half-width w the peak lies where the caustic's two branches, z - R/2 ~ x^(2/3),
// leave it: 0.045 beyond the cusp for w = 0.02, 0.012 for w = 0.004.)
TEST(MeshOptics, RingCausticCuspLiesHalfARadiusFromTheCentre) {
  Scene scene = load_scene_json(R"({
    "camera": {"position": [0, 3, 2], "target": [0, 0, 0]},
    "bounds": {"min": [-1.2, 0, -1.2], "max": [1.2, 0.6, 1.2]},
    "materials": {"table": {"type": "diffuse"}, "gold": {"type": "mirror", "reflectance": 1}},
    "shapes": [{"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "table"},
               {"type": "lathe", "profile": [[1, 0], [1.05, 0], [1.05, 0.5], [1, 0.5], [1, 0]],
                "segments": 1024, "crease_angle": 30, "material": "gold"}],
    "lights": [{"type": "point", "position": [0, 250, -1000], "power": 1e6, "photons": [1024, 1024],
                "aim": {"center": [0, 0.5, 0], "size": [0.2, 2.2], "normal": [0, 0.24, -0.97]}}]})",
                                "ring");
  RenderSettings s = default_settings(scene);
  s.flags |= FRAME_JITTER;  // no aliasing between the photons' grid and the bins
  FrameParams frame = make_frame_params(scene, s, make_voxel_grid(scene, 0.02f, 1u << 24));
  const std::vector<Photon> map = cpu::trace_photons(cpu::scene_buffers(scene, frame), 2);
  const float bin = 0.005f;
  std::vector<double> along(200, 0.0);  // z in [0, 1), |x| < 0.004
  for (const Photon& p : map) {
    if ((p.flags & PHOTON_VALID) == 0u || std::abs(p.position.x) >= 0.004f) continue;
    if (p.position.z < 0.0f || p.position.z >= 1.0f) continue;
    along[size_t(p.position.z / bin)] += p.power.x;
  }
  const size_t peak = size_t(std::max_element(along.begin(), along.end()) - along.begin());
  const float z = (float(peak) + 0.5f) * bin;
  EXPECT_NEAR(z, 0.5f, 0.02f) << "the density along the axis peaks at z = " << z;
  EXPECT_GT(along[peak], 3.0 * along[size_t(0.25f / bin)]);  // a cusp, not a plateau
}

}  // namespace
}  // namespace caustics
