// The scene model's derived fields and checks (finalize_scene), the camera frame, and the
// dispatch from a scene name to a built-in or a file.
//
// finalize_scene is the one gate every scene passes, whether the JSON loader built it or C++ code
// did: the loader checks fields where it knows their lines, and this checks again (without lines)
// so that a scene assembled in code cannot upload something the shaders would misread.
#include "core/scene.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "core/bvh.h"
#include "core/error.h"
#include "core/mesh.h"
#include "shared/intersect.h"
#include "shared/spectrum.h"
#include "shared/water.h"

namespace caustics {

namespace {

constexpr uint kMaxTrianglePieceDepth = 8u;  // a triangle enters the BVH as at most 256 boxes

std::string scene_label(const Scene& scene) {
  return "scene '" + (scene.name.empty() ? std::string("(unnamed)") : scene.name) + "'";
}

[[noreturn]] void fail(const Scene& scene, const std::string& what) {
  throw InputError(scene_label(scene) + ": " + what);
}

bool finite(vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

const char* shape_type_name(uint type) {
  switch (type) {
    case SHAPE_PLANE:
      return "plane";
    case SHAPE_BOX:
      return "box";
    case SHAPE_SPHERE:
      return "sphere";
    case SHAPE_METABALLS:
      return "metaballs";
    case SHAPE_PRISM:
      return "prism";
    case SHAPE_MESH:
      return "mesh";
    default:
      return "unknown";
  }
}

std::string shape_label(const Scene& scene, size_t i) {
  return "shape " + std::to_string(i) + " (" + shape_type_name(scene.shapes[i].type) + ")";
}

void check_materials(const Scene& scene) {
  if (scene.materials.empty()) fail(scene, "no materials");
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    std::string label = "material " + std::to_string(i);
    if (i < scene.material_names.size()) label += " ('" + scene.material_names[i] + "')";
    if (m.type > MATERIAL_GLASS) fail(scene, label + ": unknown type " + std::to_string(m.type));
    if (!finite(m.color) || min(m.color.x, min(m.color.y, m.color.z)) < 0.0f ||
        max(m.color.x, max(m.color.y, m.color.z)) > 1.0f)
      fail(scene, label + ": colour components must lie in [0, 1]");
    if (m.type == MATERIAL_GLASS) {
      if (!(m.ior > 0.0f) || !std::isfinite(m.ior))
        fail(scene, label + ": ior must be > 0 (got " + std::to_string(m.ior) + ")");
      if (!finite(m.absorption) || min(m.absorption.x, min(m.absorption.y, m.absorption.z)) < 0.0f)
        fail(scene, label + ": absorption must be >= 0");
      if (!finite(m.dispersion))
        fail(scene, label + ": dispersion coefficients must be finite");
      for (float nm : {SPECTRUM_MIN_NM, SPECTRUM_MAX_NM}) {
        const float n = dispersive_ior(m, nm);
        if (!(n > 0.0f) || !std::isfinite(n))
          fail(scene, label + ": its dispersion gives no positive index at " +
                          std::to_string(int(nm)) + " nm");
      }
    }
  }
}

// Checks one shape and fills what is derived from it: unit plane normals (the plane's offset
// scaled along, so that the set of points stays the same) and the metaballs' bounding box.
void finalize_shape(Scene& scene, size_t i) {
  Shape& s = scene.shapes[i];
  if (s.material >= scene.materials.size())
    fail(scene, shape_label(scene, i) + ": material index " + std::to_string(s.material) +
                    " out of range (" + std::to_string(scene.materials.size()) + " materials)");
  switch (s.type) {
    case SHAPE_PLANE: {
      float len = length(vec3(s.p0));
      if (!(len > 1e-12f) || !std::isfinite(len) || !std::isfinite(s.p0.w))
        fail(scene, shape_label(scene, i) + ": the normal must be a finite non-zero vector");
      s.p0 /= len;
      break;
    }
    case SHAPE_BOX:
      if (!finite(vec3(s.p0)) || !finite(vec3(s.p1)) || !(s.p0.x < s.p1.x) || !(s.p0.y < s.p1.y) ||
          !(s.p0.z < s.p1.z))
        fail(scene, shape_label(scene, i) + ": max must exceed min on every axis");
      break;
    case SHAPE_PRISM:
      if (!finite(vec3(s.p0)) || !(s.p0.w > 0.0f) || !(s.p1.x > 0.0f) || !(s.p1.y > 0.0f) ||
          !std::isfinite(s.p0.w) || !std::isfinite(s.p1.x) || !std::isfinite(s.p1.y))
        fail(scene, shape_label(scene, i) + ": width, height and length must be > 0");
      break;
    case SHAPE_SPHERE:
      if (!finite(vec3(s.p0)) || !(s.p0.w > 0.0f) || !std::isfinite(s.p0.w))
        fail(scene,
             shape_label(scene, i) + ": radius must be > 0 (got " + std::to_string(s.p0.w) + ")");
      break;
    case SHAPE_METABALLS: {
      if (s.count == 0u) fail(scene, shape_label(scene, i) + ": no blobs");
      if (s.count > MAX_BLOBS_PER_SHAPE)
        fail(scene, shape_label(scene, i) + ": " + std::to_string(s.count) +
                        " blobs, at most " + std::to_string(MAX_BLOBS_PER_SHAPE));
      if (uint64_t(s.first) + s.count > scene.blobs.size())
        fail(scene, shape_label(scene, i) + ": blobs [" + std::to_string(s.first) + ", " +
                        std::to_string(s.first + s.count) + ") out of range (" +
                        std::to_string(scene.blobs.size()) + " blobs)");
      float threshold = s.p0.w;
      if (!(threshold > 0.0f) || !std::isfinite(threshold))
        fail(scene, shape_label(scene, i) + ": threshold must be > 0 (got " +
                        std::to_string(threshold) + ")");
      float total_weight = 0.0f;
      for (uint b = s.first; b < s.first + s.count; ++b) {
        Blob& blob = scene.blobs[b];
        std::string label = shape_label(scene, i) + ": blob " + std::to_string(b - s.first);
        if (!finite(blob.center)) fail(scene, label + ": centre is not finite");
        if (!(blob.radius > 0.0f) || !std::isfinite(blob.radius))
          fail(scene, label + ": radius must be > 0 (got " + std::to_string(blob.radius) + ")");
        if (!(blob.weight > 0.0f) || !std::isfinite(blob.weight))
          fail(scene, label + ": weight must be > 0 (got " + std::to_string(blob.weight) + ")");
        derive_blob(blob, threshold);
        total_weight += blob.weight;
      }
      vec3 lo;
      vec3 hi;
      metaball_box(scene.blobs.data() + s.first, s.count, threshold, lo, hi);
      // The field never exceeds the sum of the weights, so a threshold at or above it leaves no
      // surface at all: almost certainly a mistake, not an intent.
      if (threshold >= total_weight)
        fail(scene, shape_label(scene, i) + ": threshold " + std::to_string(threshold) +
                        " >= the blobs' total weight " + std::to_string(total_weight) +
                        ", the surface would be empty");
      s.p0 = vec4(lo, threshold);
      s.p1 = vec4(hi, 0.0f);
      break;
    }
    case SHAPE_MESH: {
      if (s.count == 0u) fail(scene, shape_label(scene, i) + ": no vertices");
      if (uint64_t(s.first) + s.count > scene.vertices.size())
        fail(scene, shape_label(scene, i) + ": vertices [" + std::to_string(s.first) + ", " +
                        std::to_string(uint64_t(s.first) + s.count) + ") out of range (" +
                        std::to_string(scene.vertices.size()) + " vertices)");
      Aabb box;
      for (uint v = s.first; v < s.first + s.count; ++v) {
        const Vertex& vertex = scene.vertices[v];
        if (!finite(vertex.position) || !finite(vertex.normal))
          fail(scene, shape_label(scene, i) + ": vertex " + std::to_string(v - s.first) +
                          " is not finite");
        box.grow(vertex.position);
      }
      s.p0 = vec4(box.lo, 0.0f);
      s.p1 = vec4(box.hi, 0.0f);
      break;
    }
    default:
      fail(scene, "shape " + std::to_string(i) + ": unknown type " + std::to_string(s.type));
  }
}

// Each triangle's vertices lie in its mesh's range, and each mesh has triangles.
void check_triangles(const Scene& scene) {
  std::vector<uint> per_shape(scene.shapes.size(), 0u);
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const Primitive& p = scene.triangles[t];
    if (p.shape >= scene.shapes.size() || scene.shapes[p.shape].type != SHAPE_MESH)
      fail(scene, "triangle " + std::to_string(t) + ": shape " + std::to_string(p.shape) +
                      " is not a mesh");
    const Shape& s = scene.shapes[p.shape];
    for (uint v : {p.v0, p.v1, p.v2})
      if (v < s.first || v - s.first >= s.count)
        fail(scene, "triangle " + std::to_string(t) + ": vertex " + std::to_string(v) +
                        " outside its mesh's vertices (" + shape_label(scene, p.shape) + ")");
    per_shape[p.shape]++;
  }
  for (size_t i = 0; i < scene.shapes.size(); ++i)
    if (scene.shapes[i].type == SHAPE_MESH && per_shape[i] == 0u)
      fail(scene, shape_label(scene, i) + ": no triangles");
}

void finalize_bounds(Scene& scene) {
  if (scene.has_bounds) {
    if (!finite(scene.bounds_min) || !finite(scene.bounds_max) ||
        !(scene.bounds_min.x < scene.bounds_max.x) || !(scene.bounds_min.y < scene.bounds_max.y) ||
        !(scene.bounds_min.z < scene.bounds_max.z))
      fail(scene, "bounds: max must exceed min on every axis");
    return;
  }
  // Recomputed on every call (has_bounds stays false), so that finalising again after editing
  // the shapes stays right.
  bool any = false;
  vec3 lo(0.0f);
  vec3 hi(0.0f);
  for (const Shape& s : scene.shapes) {
    vec3 a;
    vec3 b;
    if (!shape_bounds(s, a, b)) continue;
    lo = any ? min(lo, a) : a;
    hi = any ? max(hi, b) : b;
    any = true;
  }
  if (!any)
    fail(scene, "no bounds given and no finite shape to derive them from (planes are infinite)");
  scene.bounds_min = lo;
  scene.bounds_max = hi;
}

// One number for what the hierarchy's primitives are: the shape types in order and the
// triangles (FNV-1a). Equal keys mean the same primitive list, so a refit suffices.
uint64_t geometry_key(const Scene& scene) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  mix(scene.shapes.size());
  for (const Shape& s : scene.shapes) mix(s.type);
  mix(scene.triangles.size());
  for (const Primitive& p : scene.triangles) mix((uint64_t(p.v0) << 32) ^ p.v1 ^ (uint64_t(p.v2) << 16) ^ p.shape);
  return h;
}

// The box of each primitive in `prims` from `first` on.
std::vector<Aabb> primitive_boxes(const Scene& scene, size_t first) {
  SceneBuffers b;
  b.shapes = scene.shapes.data();
  b.prims = scene.prims.data();
  b.vertices = scene.vertices.data();
  std::vector<Aabb> boxes(scene.prims.size() - first);
  for (size_t i = first; i < scene.prims.size(); ++i)
    primitive_bounds(b, uint(i), boxes[i - first].lo, boxes[i - first].hi);
  return boxes;
}

// The boxes the BVH is built over: the bounded analytic shapes' (`shapes`), then each
// triangle's, but a triangle whose box's longest side is over twice the median triangle's (a
// fan's sliver, a long thin strip) is entered as pieces no longer than that (split_triangle),
// within a budget of one piece more a triangle in all.
// `reference` gets the bounded primitive (shapes, then triangles) of each box; `pieces` the
// boxes that are pieces, with their regions.
// (The boxes are reserved with room for the pieces: capacity costs nothing until it is touched,
// while a million boxes copied into fresh memory cost their page faults; for the same reason
// the triangles are read where they are, not copied. docs/benchmarks.md, "Long thin triangles
// split".)
std::vector<Aabb> build_boxes(const Scene& scene, const std::vector<Primitive>& shapes,
                              std::vector<uint>& reference, std::vector<PieceRegion>& pieces) {
  const uint first_triangle = uint(shapes.size());
  const uint count = first_triangle + uint(scene.triangles.size());
  std::vector<Aabb> boxes;
  boxes.reserve(size_t(count) * 5 / 4);
  boxes.resize(count);
  for (uint i = 0; i < first_triangle; ++i)
    shape_bounds(scene.shapes[shapes[i].shape], boxes[i].lo, boxes[i].hi);
  auto corner = [&](uint i, int k) {
    const Primitive& p = scene.triangles[i - first_triangle];
    return scene.vertices[k == 0 ? p.v0 : (k == 1 ? p.v1 : p.v2)].position;
  };
  auto longest = [](const Aabb& b) {
    const vec3 d = b.hi - b.lo;
    return std::max(d.x, std::max(d.y, d.z));
  };
  std::vector<float> extents(count - first_triangle);
  for (uint i = first_triangle; i < count; ++i) {
    const vec3 a = corner(i, 0), b = corner(i, 1), c = corner(i, 2);
    boxes[i].lo = min(min(a, b), c);
    boxes[i].hi = max(max(a, b), c);
    extents[i - first_triangle] = longest(boxes[i]);
  }
  reference.reserve(boxes.capacity());
  reference.resize(count);
  for (uint i = 0; i < count; ++i) reference[i] = i;
  pieces.clear();
  if (extents.empty()) return boxes;
  std::nth_element(extents.begin(), extents.begin() + extents.size() / 2, extents.end());
  float max_extent = 2.0f * extents[extents.size() / 2];
  if (!(max_extent > 0.0f)) return boxes;
  // The pieces, a triangle's after another's (`cut` names each piece's triangle). At most one
  // piece more than there are triangles (the entries at most double): a mesh whose long
  // triangles would make more is cut at twice the length, and so on.
  const size_t budget = count - first_triangle;
  std::vector<uint> long_triangles;
  for (uint i = first_triangle; i < count; ++i)
    if (longest(boxes[i]) > max_extent) long_triangles.push_back(i);
  std::vector<TrianglePiece> split;
  std::vector<uint> cut;
  // Cuts the long triangles at max_extent into split; false once past the budget.
  auto cut_within_budget = [&] {
    split.clear();
    cut.clear();
    size_t split_triangles = 0;
    for (uint i : long_triangles) {
      if (!(longest(boxes[i]) > max_extent)) continue;
      split_triangle(corner(i, 0), corner(i, 1), corner(i, 2), max_extent, kMaxTrianglePieceDepth,
                     split);
      cut.resize(split.size(), i);
      if (split.size() - ++split_triangles > budget) return false;  // boxes beyond one each
    }
    return true;
  };
  while (!cut_within_budget()) max_extent *= 2.0f;
  for (size_t k = 0; k < split.size(); ++k) {
    const uint i = cut[k];
    const bool first_piece = k == 0 || cut[k - 1] != i;
    const uint box = first_piece ? i : uint(boxes.size());
    pieces.push_back(PieceRegion{box, split[k].region});
    if (first_piece) {
      boxes[i] = split[k].box;
    } else {
      boxes.push_back(split[k].box);
      reference.push_back(i);
    }
  }
  return boxes;
}

// A geometry version no scene has had: versions count over the whole process, so that two
// scenes made apart never share one (a GPU copy of one would pass for the other's).
void new_geometry_version(Scene& scene) {
  static std::atomic<uint64_t> last{0};
  scene.geometry_version = ++last;
}

// The BVH's boxes to where its primitives are now (the same primitives).
void refit_hierarchy(Scene& scene) {
  if (scene.nodes.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  std::vector<Aabb> boxes = primitive_boxes(scene, 0);
  for (const PieceRegion& piece : scene.pieces) {  // the pieces of split triangles
    const Primitive& p = scene.prims[piece.entry];
    boxes[piece.entry] =
        clipped_triangle_bounds(scene.vertices[p.v0].position, scene.vertices[p.v1].position,
                                scene.vertices[p.v2].position, piece.region);
  }
  refit_bvh(scene.nodes, boxes);
  new_geometry_version(scene);
  scene.bvh_refit_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The primitive list and the BVH over it (Scene::prims, nodes): built where the primitives
// changed, else refitted to where they are now.
void finalize_hierarchy(Scene& scene) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  const uint64_t key = geometry_key(scene);
  if (key == scene.bvh_key && !scene.prims.empty()) {
    refit_hierarchy(scene);
    return;
  }
  std::vector<Primitive> unbounded;
  std::vector<Primitive> shapes;  // the bounded analytic shapes; the triangles follow them
  for (uint i = 0; i < uint(scene.shapes.size()); ++i) {
    const Shape& s = scene.shapes[i];
    if (s.type == SHAPE_MESH) continue;  // its triangles are the primitives
    vec3 lo;
    vec3 hi;
    const bool has_box = shape_bounds(s, lo, hi);
    CAUSTICS_CHECK(has_box || s.type == SHAPE_PLANE);  // the traversal tests unbounded ones as planes
    (has_box ? shapes : unbounded).push_back(Primitive{PRIM_SHAPE, 0u, 0u, i});
  }
  scene.unbounded_count = uint(unbounded.size());
  scene.prims = unbounded;
  scene.pieces.clear();
  scene.nodes.clear();
  scene.bvh_depth = 0u;
  if (!shapes.empty() || !scene.triangles.empty()) {
    std::vector<uint> reference;  // the bounded primitive of each box
    Bvh bvh = build_bvh(build_boxes(scene, shapes, reference, scene.pieces));
    const uint first_triangle = uint(shapes.size());
    scene.prims.resize(scene.unbounded_count + bvh.order.size());
    for (size_t i = 0; i < bvh.order.size(); ++i) {
      const uint r = reference[bvh.order[i]];
      scene.prims[scene.unbounded_count + i] =
          r < first_triangle ? shapes[r] : scene.triangles[r - first_triangle];
    }
    if (!scene.pieces.empty()) {  // the pieces' boxes to their entries in leaf order
      std::vector<uint> entry(bvh.order.size());
      for (size_t i = 0; i < bvh.order.size(); ++i)
        entry[bvh.order[i]] = scene.unbounded_count + uint(i);
      for (PieceRegion& piece : scene.pieces) piece.entry = entry[piece.entry];
    }
    for (BvhNode& node : bvh.nodes)
      if (node.count > 0u) node.first += scene.unbounded_count;
    scene.nodes = std::move(bvh.nodes);
    scene.bvh_depth = bvh.depth;
  }
  scene.bvh_key = key;
  new_geometry_version(scene);
  scene.bvh_build_ms = elapsed_ms();
}

void finalize_lights(Scene& scene) {
  if (scene.lights.empty()) fail(scene, "no lights");
  uint64_t photons = 0;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    Light& l = scene.lights[i];
    std::string label = "light " + std::to_string(i);
    if (l.type > LIGHT_RECT) fail(scene, label + ": unknown type " + std::to_string(l.type));
    if (l.grid_x < 1u || l.grid_y < 1u)
      fail(scene, label + ": photon grid must be at least 1x1 (got " + std::to_string(l.grid_x) +
                      "x" + std::to_string(l.grid_y) + ")");
    if (!finite(l.power) || min(l.power.x, min(l.power.y, l.power.z)) < 0.0f)
      fail(scene, label + ": power must be >= 0 in every channel");
    if (!finite(l.position)) fail(scene, label + ": position is not finite");
    if (l.type == LIGHT_POINT_AIMED || l.type == LIGHT_RECT) {
      if (!finite(l.corner) || !finite(l.edge_u) || !finite(l.edge_v) ||
          !(length(cross(l.edge_u, l.edge_v)) > 0.0f))
        fail(scene, label + ": the rectangle's edges u and v must be non-zero and not parallel");
    }
    if (l.type == LIGHT_RECT && l.shadow_samples < 1u)
      fail(scene, label + ": shadow_samples must be >= 1");
    l.first_photon = uint(photons);
    photons += uint64_t(l.grid_x) * l.grid_y;
    // The photon map is indexed by (signed, in GLSL) 32-bit integers.
    if (photons >= (uint64_t(1) << 31))
      fail(scene, "too many photons: " + std::to_string(photons) + " after light " +
                      std::to_string(i) + ", the photon map holds fewer than 2^31");
  }
}

}  // namespace

namespace {
// Where a blob's kernel w (1 - r^2 / R^2)^3 equals `ratio` w (ratio <= 1): r^2 = R^2 (1 -
// ratio^(1/3)), in double, for the one root.
double kernel_reach(float radius, double ratio) {
  return double(radius) * std::sqrt(1.0 - std::cbrt(ratio));
}
}  // namespace

void metaball_box(const Blob* blobs, uint count, float threshold, vec3& lo, vec3& hi) {
  lo = vec3(std::numeric_limits<float>::infinity());
  hi = vec3(-std::numeric_limits<float>::infinity());
  for (uint b = 0; b < count; ++b) {
    const Blob& blob = blobs[b];
    const double share = double(threshold) / (double(count) * double(blob.weight));
    if (share > 1.0) continue;
    const float reach = std::min(blob.radius, float(kernel_reach(blob.radius, share) * 1.0001));
    lo = min(lo, blob.center - vec3(reach));
    hi = max(hi, blob.center + vec3(reach));
  }
}

void derive_blob(Blob& blob, float threshold) {
  blob.inv_radius2 = 1.0f / (blob.radius * blob.radius);
  // Where the kernel alone equals T.
  double ratio = double(threshold) / double(blob.weight);
  blob.iso_radius = ratio < 1.0 ? float(kernel_reach(blob.radius, ratio)) : 0.0f;
}

void finalize_scene(Scene& scene) {
  check_materials(scene);
  if (scene.material_names.size() != scene.materials.size())
    fail(scene, std::to_string(scene.material_names.size()) + " material names for " +
                    std::to_string(scene.materials.size()) + " materials");
  if (scene.shapes.empty()) fail(scene, "no shapes");
  for (size_t i = 0; i < scene.shapes.size(); ++i) finalize_shape(scene, i);
  check_triangles(scene);
  finalize_hierarchy(scene);
  finalize_bounds(scene);
  finalize_lights(scene);

  const RenderDefaults& d = scene.defaults;
  if (!(d.eps > 0.0f) || !std::isfinite(d.eps))
    fail(scene, "eps must be > 0 (got " + std::to_string(d.eps) + ")");
  if (d.max_depth < 1u || d.max_depth > MAX_TRACE_DEPTH)
    fail(scene, "depth must be in 1.." + std::to_string(MAX_TRACE_DEPTH) + " (got " +
                    std::to_string(d.max_depth) + ")");
  if (d.kernel > KERNEL_SMOOTHSTEP) fail(scene, "unknown kernel " + std::to_string(d.kernel));
  if (d.image_width < 1u || d.image_height < 1u) fail(scene, "image size must be at least 1x1");
  if (!(d.exposure > 0.0f) || !std::isfinite(d.exposure))
    fail(scene, "exposure must be > 0 (got " + std::to_string(d.exposure) + ")");
  if (!finite(scene.ambient) || !finite(scene.background))
    fail(scene, "ambient and background must be finite");
  try {
    make_camera(scene.camera, d.image_width, d.image_height);
  } catch (const InputError& e) {
    fail(scene, e.what());
  }
}

uint add_mesh(Scene& scene, const TriangleMesh& mesh, uint material) {
  CAUSTICS_CHECK(mesh.normals.empty() || mesh.normals.size() == mesh.positions.size());
  if (scene.vertices.size() + mesh.positions.size() >= (size_t(1) << 31) ||
      scene.triangles.size() + mesh.triangles.size() >= (size_t(1) << 31))
    throw InputError(scene_label(scene) + ": more than 2^31 vertices or triangles");
  Shape s{};
  s.type = SHAPE_MESH;
  s.material = material;
  s.first = uint(scene.vertices.size());
  s.count = uint(mesh.positions.size());
  const uint index = uint(scene.shapes.size());
  scene.shapes.push_back(s);
  scene.vertices.reserve(scene.vertices.size() + mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    Vertex v{};
    v.position = mesh.positions[i];
    v.normal = mesh.normals.empty() ? vec3(0.0f) : mesh.normals[i];
    scene.vertices.push_back(v);
  }
  new_geometry_version(scene);
  scene.triangles.reserve(scene.triangles.size() + mesh.triangles.size());
  for (uvec3 t : mesh.triangles)
    scene.triangles.push_back(Primitive{s.first + t.x, s.first + t.y, s.first + t.z, index});
  return index;
}

namespace {
// The surface's vertices at `time`, written into the scene's vertex array.
void place_water(Scene& scene, const WaterSurface& w, float time) {
  const uint n = (w.cells_x + 1u) * (w.cells_z + 1u);
  for (uint i = 0; i < n; ++i) {
    const vec2 xz = water_rest_xz(w, i);
    vec3 h(0.0f);
    for (uint k = w.first_wave; k < w.first_wave + w.wave_count; ++k)
      h += wave_height_slope(scene.waves[k], xz, time);
    scene.vertices[w.first_vertex + i] = water_vertex(w, xz, h);
  }
}
}  // namespace

uint add_water(Scene& scene, WaterSurface surface, const std::vector<Wave>& waves, uint material) {
  CAUSTICS_CHECK(surface.cells_x >= 1u && surface.cells_z >= 1u);
  const uint64_t vertices = uint64_t(surface.cells_x + 1u) * (surface.cells_z + 1u);
  if (vertices >= (uint64_t(1) << 30))
    throw InputError(scene_label(scene) + ": a water surface of " + std::to_string(vertices) +
                     " vertices is too big");
  TriangleMesh mesh;
  mesh.positions.resize(size_t(vertices), vec3(0.0f));
  mesh.normals.resize(size_t(vertices), vec3(0.0f, 1.0f, 0.0f));
  const uint row = surface.cells_x + 1u;
  for (uint z = 0; z < surface.cells_z; ++z)
    for (uint x = 0; x < surface.cells_x; ++x) {  // counter-clockwise seen from above
      const uint a = z * row + x;
      mesh.triangles.push_back(uvec3(a, a + row, a + 1u));
      mesh.triangles.push_back(uvec3(a + 1u, a + row, a + row + 1u));
    }
  const uint shape = add_mesh(scene, mesh, material);
  surface.first_vertex = scene.shapes[shape].first;
  surface.first_wave = uint(scene.waves.size());
  surface.wave_count = uint(waves.size());
  scene.waves.insert(scene.waves.end(), waves.begin(), waves.end());
  scene.waters.push_back(surface);
  place_water(scene, surface, 0.0f);
  return shape;
}

void animate_scene(Scene& scene, float time) {
  if (scene.waters.empty()) return;
  for (const WaterSurface& w : scene.waters) place_water(scene, w, time);
  new_geometry_version(scene);
  // Only what the moved vertices change: their meshes' boxes (and checks), the scene's bounds
  // where derived, the BVH's boxes. The primitives are the same, so no finalize_scene (its
  // hash of every triangle and its checks of every shape) each frame.
  for (size_t i = 0; i < scene.shapes.size(); ++i)
    for (const WaterSurface& w : scene.waters)
      if (scene.shapes[i].type == SHAPE_MESH && scene.shapes[i].first == w.first_vertex)
        finalize_shape(scene, i);
  finalize_bounds(scene);
  refit_hierarchy(scene);
}

void blobs_moved(Scene& scene) {
  for (size_t i = 0; i < scene.shapes.size(); ++i)
    if (scene.shapes[i].type == SHAPE_METABALLS) finalize_shape(scene, i);
  finalize_bounds(scene);
  refit_hierarchy(scene);
}

uint emitted_photon_count(const Scene& scene) {
  uint64_t n = 0;
  for (const Light& l : scene.lights) n += uint64_t(l.grid_x) * l.grid_y;
  CAUSTICS_CHECK(n < (uint64_t(1) << 32));
  return uint(n);
}

void set_photon_grid(Scene& scene, uint grid_x, uint grid_y) {
  if (grid_x < 1u || grid_y < 1u)
    throw InputError("photon grid must be at least 1x1 (got " + std::to_string(grid_x) + "x" +
                     std::to_string(grid_y) + ")");
  for (Light& l : scene.lights) {
    l.grid_x = grid_x;
    l.grid_y = grid_y;
  }
  finalize_scene(scene);
}

Camera make_camera(const CameraDesc& desc, uint image_width, uint image_height) {
  if (image_width < 1u || image_height < 1u)
    throw InputError("camera: image size must be at least 1x1 (got " + std::to_string(image_width) +
                     "x" + std::to_string(image_height) + ")");
  if (!(desc.fov_y_degrees > 0.0f && desc.fov_y_degrees < 180.0f))
    throw InputError("camera: fov must be in (0, 180) degrees (got " +
                     std::to_string(desc.fov_y_degrees) + ")");
  vec3 view = desc.target - desc.position;
  if (!finite(view) || !(length(view) > 0.0f))
    throw InputError("camera: target must differ from position");
  vec3 forward = normalize(view);
  if (!finite(desc.up) || !(length(desc.up) > 0.0f))
    throw InputError("camera: up must be a non-zero vector");
  vec3 side = cross(forward, normalize(desc.up));
  // sin of the angle between up and the view direction; below ~0.06 degrees the frame would be
  // dominated by rounding.
  if (!(length(side) > 1e-3f)) throw InputError("camera: up is parallel to the view direction");

  Camera cam{};
  cam.position = desc.position;
  cam.forward = forward;
  cam.right = normalize(side);
  cam.up = cross(cam.right, forward);
  constexpr float kDegrees = 3.14159265358979f / 180.0f;
  cam.tan_half_fov = std::tan(0.5f * desc.fov_y_degrees * kDegrees);
  cam.aspect = float(image_width) / float(image_height);
  return cam;
}

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

Scene load_scene(const std::string& name_or_path) {
  for (const std::string& name : builtin_scene_names())
    if (name == name_or_path) return builtin_scene(name);
  if (ends_with(name_or_path, ".json")) return load_scene_file(name_or_path);
  std::string known;
  for (const std::string& name : builtin_scene_names()) known += (known.empty() ? "" : ", ") + name;
  throw InputError("unknown scene '" + name_or_path + "' (built-in scenes: " + known +
                   "; or a .json file)");
}

}  // namespace caustics
