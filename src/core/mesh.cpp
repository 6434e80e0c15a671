#include "core/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <unordered_map>

#include <fstream>
#include <iterator>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/error.h"

#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define TINYGLTF_IMPLEMENTATION
#include "core/tinygltf.h"

namespace caustics {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError("mesh '" + path + "': " + what);
}

// The first line of a parser's message, without its trailing newlines.
std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

bool finite(vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// ---- OBJ -------------------------------------------------------------------------------------

MeshFile load_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn;
  std::string err;
  // Materials are the scene's: no material reader, so a missing .mtl is no error.
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, true, false) ||
      !err.empty())
    fail(path, first_line(err.empty() ? "unreadable OBJ" : err));
  TriangleMesh mesh;
  // One vertex per distinct (position, normal) pair of the faces' corners: the first pair of
  // each position in an array (most files give a position one normal), the others in a map.
  const size_t positions = attrib.vertices.size() / 3;
  std::vector<uint> first_vertex(positions, ~0u);
  std::vector<int> first_normal(positions, -1);
  std::unordered_map<uint64_t, uint> corners;
  bool any_normal = false;
  bool all_normals = true;
  for (const tinyobj::shape_t& shape : shapes)
    for (const tinyobj::index_t& index : shape.mesh.indices) {
      any_normal |= index.normal_index >= 0;
      all_normals &= index.normal_index >= 0;
    }
  const bool use_normals = any_normal && all_normals;
  size_t faces_read = 0;
  for (const tinyobj::shape_t& shape : shapes) {
    const std::vector<tinyobj::index_t>& indices = shape.mesh.indices;
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const unsigned corners_in_face = shape.mesh.num_face_vertices[f];
      if (corners_in_face != 3) {  // lines and points: not surfaces
        offset += corners_in_face;
        continue;
      }
      uvec3 tri;
      for (unsigned c = 0; c < 3; ++c) {
        const tinyobj::index_t& index = indices[offset + c];
        // The face's name is made only when it fails, not for each corner read.
        const auto face = [&] {
          return "triangle " + std::to_string(faces_read + 1) +
                 (shape.name.empty() ? "" : " (group '" + shape.name + "')");
        };
        if (index.vertex_index < 0 || size_t(index.vertex_index) * 3 + 2 >= attrib.vertices.size())
          fail(path, face() + ": vertex index " + std::to_string(index.vertex_index + 1) +
                         " out of range (" + std::to_string(attrib.vertices.size() / 3) +
                         " vertices)");
        const int normal = use_normals ? index.normal_index : -1;
        const size_t v = size_t(index.vertex_index);
        uint made = uint(mesh.positions.size());
        bool inserted = false;
        if (first_vertex[v] == ~0u) {
          first_vertex[v] = made;
          first_normal[v] = normal;
          inserted = true;
        } else if (first_normal[v] == normal) {
          made = first_vertex[v];
        } else {
          const uint64_t key = (uint64_t(uint32_t(index.vertex_index)) << 32) | uint32_t(normal);
          auto [it, fresh] = corners.try_emplace(key, made);
          inserted = fresh;
          made = it->second;
        }
        if (inserted) {
          const float* p = &attrib.vertices[size_t(index.vertex_index) * 3];
          mesh.positions.push_back(vec3(p[0], p[1], p[2]));
          if (use_normals) {
            if (size_t(normal) * 3 + 2 >= attrib.normals.size())
              fail(path, face() + ": normal index out of range");
            const float* n = &attrib.normals[size_t(normal) * 3];
            const vec3 nv(n[0], n[1], n[2]);
            const float len = length(nv);
            mesh.normals.push_back(len > 0.0f && std::isfinite(len) ? nv / len : vec3(0.0f));
          }
        }
        tri[c] = made;
      }
      mesh.triangles.push_back(tri);
      offset += 3;
      ++faces_read;
    }
  }
  MeshFile file;
  file.parts.push_back(std::move(mesh));
  return file;
}

// ---- glTF ------------------------------------------------------------------------------------

// An accessor's elements in its buffer: where the first starts, the stride between them, and
// the accessor, after checking that every element of `element_size` bytes lies in the buffer
// and in its view. `check_type` refuses what the caller cannot read.
struct AccessorBytes {
  const tinygltf::Accessor* acc = nullptr;
  const unsigned char* first = nullptr;
  size_t stride = 0;
};

template <class CheckType>
AccessorBytes accessor_bytes(const std::string& path, const tinygltf::Model& model, int index,
                             const std::string& field, CheckType check_type) {
  if (index < 0 || size_t(index) >= model.accessors.size())
    fail(path, field + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& acc = model.accessors[size_t(index)];
  const std::string where = field + " (accessor " + std::to_string(index) + ")";
  if (acc.sparse.isSparse) fail(path, where + ": sparse accessors are not supported");
  const size_t element = check_type(acc, where);
  if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
    fail(path, where + ": no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    fail(path, where + ": its buffer view names no buffer");
  const tinygltf::Buffer& buffer = model.buffers[size_t(view.buffer)];
  const size_t stride = view.byteStride ? view.byteStride : element;
  const size_t start = view.byteOffset + acc.byteOffset;
  const size_t last = acc.count > 0 ? start + stride * (acc.count - 1) + element : 0;
  if (last > buffer.data.size() || last > view.byteOffset + view.byteLength)
    fail(path, where + ": runs past the end of its buffer");
  return {&acc, buffer.data.data() + start, stride};
}

// Reads accessor `index` as `components` floats per element.
std::vector<float> read_floats(const std::string& path, const tinygltf::Model& model, int index,
                               int components, const std::string& field) {
  const size_t element = sizeof(float) * size_t(components);
  AccessorBytes a = accessor_bytes(path, model, index, field,
                                   [&](const tinygltf::Accessor& acc, const std::string& where) {
    if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(path, where + ": expected float components");
    if (tinygltf::GetNumComponentsInType(uint32_t(acc.type)) != components)
      fail(path, where + ": expected " + std::to_string(components) + " components per element");
    return element;
  });
  std::vector<float> out(a.acc->count * size_t(components));
  for (size_t i = 0; i < a.acc->count; ++i)
    std::memcpy(&out[i * size_t(components)], a.first + i * a.stride, element);
  return out;
}

std::vector<uint> read_indices(const std::string& path, const tinygltf::Model& model, int index,
                               const std::string& field) {
  size_t size = 0;
  AccessorBytes a = accessor_bytes(path, model, index, field,
                                   [&](const tinygltf::Accessor& acc, const std::string& where) {
    switch (acc.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
      default: fail(path, where + ": indices must be unsigned byte, short or int");
    }
    return size;
  });
  std::vector<uint> out(a.acc->count);
  for (size_t i = 0; i < a.acc->count; ++i) {
    const unsigned char* p = a.first + i * a.stride;
    if (size == 1) out[i] = p[0];
    if (size == 2) out[i] = uint(p[0]) | (uint(p[1]) << 8);
    if (size == 4) std::memcpy(&out[i], p, 4);
  }
  return out;
}

glm::mat4 node_matrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    glm::mat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(node.matrix[size_t(i)]);
    return m;  // glTF's matrices are column-major, as glm's
  }
  glm::mat4 m(1.0f);
  if (node.translation.size() == 3)
    m = glm::translate(m, vec3(float(node.translation[0]), float(node.translation[1]),
                               float(node.translation[2])));
  if (node.rotation.size() == 4) {
    glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                float(node.rotation[2]));
    m *= glm::mat4_cast(q);
  }
  if (node.scale.size() == 3)
    m = glm::scale(m, vec3(float(node.scale[0]), float(node.scale[1]), float(node.scale[2])));
  return m;
}

double extension_number(const tinygltf::Material& m, const char* extension, const char* key,
                        double fallback) {
  auto it = m.extensions.find(extension);
  if (it == m.extensions.end() || !it->second.IsObject() || !it->second.Has(key)) return fallback;
  const tinygltf::Value& v = it->second.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

MeshMaterial map_material(const tinygltf::Material& m) {
  MeshMaterial out;
  out.name = m.name;
  Material& mat = out.material;
  const std::vector<double>& c = m.pbrMetallicRoughness.baseColorFactor;
  vec3 base = c.size() >= 3 ? vec3(float(c[0]), float(c[1]), float(c[2])) : vec3(1.0f);
  base = clamp(base, vec3(0.0f), vec3(1.0f));
  mat.color = base;
  mat.ior = 1.5f;
  const double transmission =
      extension_number(m, "KHR_materials_transmission", "transmissionFactor", 0.0);
  if (transmission > 0.0) {
    mat.type = MATERIAL_GLASS;
    mat.color = vec3(1.0f);
    mat.ior = float(extension_number(m, "KHR_materials_ior", "ior", 1.5));
    // KHR_materials_volume: light keeps attenuationColor after attenuationDistance.
    const double distance =
        extension_number(m, "KHR_materials_volume", "attenuationDistance", 0.0);
    auto it = m.extensions.find("KHR_materials_volume");
    if (distance > 0.0 && it != m.extensions.end() && it->second.Has("attenuationColor")) {
      const tinygltf::Value& col = it->second.Get("attenuationColor");
      for (int i = 0; i < 3 && i < int(col.ArrayLen()); ++i) {
        const double v = std::clamp(col.Get(i).GetNumberAsDouble(), 1e-6, 1.0);
        mat.absorption[i] = float(-std::log(v) / distance);
      }
    }
  } else if (m.pbrMetallicRoughness.metallicFactor >= 0.5) {
    mat.type = MATERIAL_MIRROR;
  } else {
    mat.type = MATERIAL_DIFFUSE;
  }
  return out;
}

bool no_image_loader(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                     const unsigned char*, int, void*) {
  return true;  // textures are not used: their images are skipped
}

MeshFile load_gltf(const std::string& path, bool binary) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(no_image_loader, nullptr);
  tinygltf::Model model;
  std::string err;
  std::string warn;
  bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                   : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok || !err.empty()) fail(path, first_line(err.empty() ? "unreadable glTF" : err));
  MeshFile file;
  for (const tinygltf::Material& m : model.materials) file.materials.push_back(map_material(m));
  // One part per material (and one for primitives without a material).
  std::unordered_map<int, size_t> part_of;
  auto part = [&](int material) -> TriangleMesh& {
    auto [it, inserted] = part_of.try_emplace(material, file.parts.size());
    if (inserted) {
      file.parts.emplace_back();
      file.parts.back().material = material;
    }
    return file.parts[it->second];
  };
  std::vector<int> visiting;
  std::function<void(int, const glm::mat4&)> visit = [&](int n, const glm::mat4& parent) {
    if (n < 0 || size_t(n) >= model.nodes.size())
      fail(path, "nodes[" + std::to_string(n) + "] does not exist");
    if (std::find(visiting.begin(), visiting.end(), n) != visiting.end())
      fail(path, "nodes[" + std::to_string(n) + "] is its own ancestor");
    visiting.push_back(n);
    const tinygltf::Node& node = model.nodes[size_t(n)];
    const glm::mat4 world = parent * node_matrix(node);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size())
        fail(path, "nodes[" + std::to_string(n) + "].mesh: mesh " + std::to_string(node.mesh) +
                       " does not exist");
      const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
      for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const tinygltf::Primitive& prim = mesh.primitives[pi];
        const std::string field =
            "meshes[" + std::to_string(node.mesh) + "].primitives[" + std::to_string(pi) + "]";
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
          continue;  // points and lines: not surfaces
        auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end()) fail(path, field + ": no POSITION attribute");
        std::vector<float> p = read_floats(path, model, pos->second, 3, field + ".POSITION");
        std::vector<float> nrm;
        auto nit = prim.attributes.find("NORMAL");
        if (nit != prim.attributes.end()) {
          nrm = read_floats(path, model, nit->second, 3, field + ".NORMAL");
          if (nrm.size() != p.size()) fail(path, field + ".NORMAL: not one per position");
        }
        const size_t count = p.size() / 3;
        std::vector<uint> idx;
        if (prim.indices >= 0) {
          idx = read_indices(path, model, prim.indices, field + ".indices");
        } else {
          idx.resize(count);
          for (size_t i = 0; i < count; ++i) idx[i] = uint(i);
        }
        for (uint i : idx)
          if (i >= count) fail(path, field + ".indices: index " + std::to_string(i) +
                                         " beyond its " + std::to_string(count) + " vertices");
        TriangleMesh local;
        for (size_t i = 0; i < count; ++i) {
          local.positions.push_back(vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
          if (!nrm.empty()) local.normals.push_back(vec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]));
        }
        auto add = [&](uint a, uint b, uint c) { local.triangles.push_back(uvec3(a, b, c)); };
        if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
          for (size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
        } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
          for (size_t i = 0; i + 2 < idx.size(); ++i)
            i % 2 ? add(idx[i + 1], idx[i], idx[i + 2]) : add(idx[i], idx[i + 1], idx[i + 2]);
        } else {
          for (size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
        }
        if (local.normals.empty()) smooth_normals(local, 0.0f);  // glTF: no normals means flat
        transform_mesh(local, world);
        TriangleMesh& target = part(prim.material);
        const uint base = uint(target.positions.size());
        if (!target.positions.empty() && target.normals.size() != target.positions.size())
          fail(path, field + ": mixes meshes with and without normals");
        target.positions.insert(target.positions.end(), local.positions.begin(), local.positions.end());
        target.normals.insert(target.normals.end(), local.normals.begin(), local.normals.end());
        for (uvec3 t : local.triangles) target.triangles.push_back(t + uvec3(base));
      }
    }
    for (int child : node.children) visit(child, world);
    visiting.pop_back();
  };
  std::vector<int> roots;
  if (model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size()) {
    roots = model.scenes[size_t(model.defaultScene)].nodes;
  } else if (!model.scenes.empty()) {
    roots = model.scenes[0].nodes;
  } else {  // no scene: every node that is nobody's child
    std::vector<bool> child(model.nodes.size(), false);
    for (const tinygltf::Node& node : model.nodes)
      for (int c : node.children)
        if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }
  for (int r : roots) visit(r, glm::mat4(1.0f));
  return file;
}

}  // namespace

MeshFile load_mesh_file(const std::string& path) {
  MeshFile file;
  if (ends_with(path, ".obj")) {
    file = load_obj(path);
  } else if (ends_with(path, ".gltf")) {
    file = load_gltf(path, false);
  } else if (ends_with(path, ".glb")) {
    file = load_gltf(path, true);
  } else {
    fail(path, "unknown mesh format (.obj, .gltf or .glb)");
  }
  size_t triangles = 0;
  for (TriangleMesh& part : file.parts) {
    for (size_t i = 0; i < part.positions.size(); ++i)
      if (!finite(part.positions[i]))
        fail(path, "vertex " + std::to_string(i) + " is not finite");
    // Degenerate triangles (two corners in one place) hold no surface.
    std::erase_if(part.triangles, [&](uvec3 t) {
      return t.x == t.y || t.y == t.z || t.x == t.z ||
             !(length(cross(part.positions[t.y] - part.positions[t.x],
                            part.positions[t.z] - part.positions[t.x])) > 0.0f);
    });
    triangles += part.triangles.size();
  }
  std::erase_if(file.parts, [](const TriangleMesh& p) { return p.triangles.empty(); });
  if (triangles == 0) fail(path, "the file holds no triangles");
  return file;
}

void smooth_normals(TriangleMesh& mesh, float crease_degrees) {
  const size_t nv = mesh.positions.size();
  std::vector<vec3> face_normal(mesh.triangles.size());  // length: twice the area
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    uvec3 t = mesh.triangles[f];
    face_normal[f] = cross(mesh.positions[t.y] - mesh.positions[t.x],
                           mesh.positions[t.z] - mesh.positions[t.x]);
  }
  // Faces around each vertex (compressed rows).
  std::vector<uint> start(nv + 1, 0u);
  for (uvec3 t : mesh.triangles)
    for (int c = 0; c < 3; ++c) start[t[c] + 1]++;
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint> faces(start[nv]);
  std::vector<uint> fill(start.begin(), start.end() - 1);
  for (uint f = 0; f < uint(mesh.triangles.size()); ++f)
    for (int c = 0; c < 3; ++c) faces[fill[mesh.triangles[f][c]]++] = f;

  const float cos_crease = std::cos(crease_degrees * 3.14159265358979f / 180.0f);
  // Faces weigh by their angle at the vertex (Thürmer and Wüthrich 1998): the normal does not
  // depend on how a face was cut into triangles.
  auto corner_angle = [&](uint f, uint v) {
    const uvec3 t = mesh.triangles[f];
    const int c = t.x == v ? 0 : t.y == v ? 1 : 2;
    const vec3 p = mesh.positions[t[c]];
    const vec3 a = normalize(mesh.positions[t[(c + 1) % 3]] - p);
    const vec3 b = normalize(mesh.positions[t[(c + 2) % 3]] - p);
    return std::acos(std::clamp(dot(a, b), -1.0f, 1.0f));
  };
  TriangleMesh out;
  out.material = mesh.material;
  out.triangles.resize(mesh.triangles.size());
  // Per vertex, one output vertex per distinct corner normal.
  std::vector<std::pair<vec3, uint>> made;
  for (uint v = 0; v < uint(nv); ++v) {
    made.clear();
    for (uint k = start[v]; k < start[v + 1]; ++k) {
      const uint f = faces[k];
      const vec3 nf = normalize(face_normal[f]);
      vec3 sum(0.0f);
      if (crease_degrees > 0.0f) {
        for (uint j = start[v]; j < start[v + 1]; ++j) {
          const vec3 g = normalize(face_normal[faces[j]]);
          if (dot(nf, g) >= cos_crease) sum += corner_angle(faces[j], v) * g;
        }
      }
      const vec3 n = length(sum) > 0.0f ? normalize(sum) : nf;
      uint index = ~0u;
      for (const auto& [normal, i] : made)
        if (dot(normal, n) > 0.99999f) index = i;
      if (index == ~0u) {
        index = uint(out.positions.size());
        out.positions.push_back(mesh.positions[v]);
        out.normals.push_back(n);
        made.push_back({n, index});
      }
      uvec3& t = out.triangles[f];
      for (int c = 0; c < 3; ++c)
        if (mesh.triangles[f][c] == v) t[c] = index;
    }
  }
  mesh = std::move(out);
}

void orient_by_normals(TriangleMesh& mesh) {
  if (mesh.normals.size() != mesh.positions.size()) return;
  for (uvec3& t : mesh.triangles) {
    const vec3 g = cross(mesh.positions[t.y] - mesh.positions[t.x],
                         mesh.positions[t.z] - mesh.positions[t.x]);
    const vec3 n = mesh.normals[t.x] + mesh.normals[t.y] + mesh.normals[t.z];
    if (dot(g, n) < 0.0f) std::swap(t.y, t.z);
  }
}

void transform_mesh(TriangleMesh& mesh, const glm::mat4& transform) {
  const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(transform)));
  if (glm::determinant(glm::mat3(transform)) < 0.0f)  // a mirror turns the windings
    for (uvec3& t : mesh.triangles) std::swap(t.y, t.z);
  for (vec3& p : mesh.positions) p = vec3(transform * vec4(p, 1.0f));
  for (vec3& n : mesh.normals) {
    vec3 m = normal_matrix * n;
    float len = length(m);
    n = len > 0.0f ? m / len : vec3(0.0f);
  }
}

TriangleMesh lathe_mesh(const std::vector<vec2>& profile, uint segments, float crease_degrees) {
  CAUSTICS_CHECK(profile.size() >= 2 && segments >= 3);
  const size_t k = profile.size();
  // The outward normal of each profile edge, (radius, height): the tangent turned clockwise.
  std::vector<vec2> edge_normal(k - 1);
  for (size_t e = 0; e + 1 < k; ++e) {
    vec2 t = profile[e + 1] - profile[e];
    float len = length(t);
    edge_normal[e] = len > 0.0f ? vec2(t.y, -t.x) / len : vec2(0.0f);
  }
  const float cos_crease = std::cos(crease_degrees * 3.14159265358979f / 180.0f);
  auto blended = [&](size_t a, size_t b) {  // the normal at the point edges a and b share
    vec2 na = edge_normal[a];
    vec2 nb = edge_normal[b];
    return dot(na, nb) >= cos_crease && length(na + nb) > 0.0f ? normalize(na + nb) : na;
  };
  TriangleMesh mesh;
  const float two_pi = 6.28318530717959f;
  auto ring = [&](vec2 p, vec2 n) {  // the point swept round, with its normal
    const uint first = uint(mesh.positions.size());
    for (uint s = 0; s < segments; ++s) {
      const float a = two_pi * float(s) / float(segments);
      const float c = std::cos(a);
      const float sn = std::sin(a);
      mesh.positions.push_back(vec3(p.x * c, p.y, p.x * sn));
      mesh.normals.push_back(normalize(vec3(n.x * c, n.y, n.x * sn)));
    }
    return first;
  };
  for (size_t e = 0; e + 1 < k; ++e) {
    if (edge_normal[e] == vec2(0.0f)) continue;
    vec2 n0 = e > 0 ? blended(e, e - 1) : edge_normal[e];
    vec2 n1 = e + 2 < k ? blended(e, e + 1) : edge_normal[e];
    // On the axis a smooth surface's normal is the axis itself.
    auto pole = [&](vec2 p, vec2 n) {
      return p.x <= 0.0f && std::abs(n.y) >= cos_crease ? vec2(0.0f, n.y > 0.0f ? 1.0f : -1.0f) : n;
    };
    n0 = pole(profile[e], n0);
    n1 = pole(profile[e + 1], n1);
    const uint a = ring(profile[e], n0);
    const uint b = ring(profile[e + 1], n1);
    const bool a_pole = profile[e].x <= 0.0f;
    const bool b_pole = profile[e + 1].x <= 0.0f;
    for (uint s = 0; s < segments; ++s) {
      const uint s1 = (s + 1) % segments;
      if (!a_pole) mesh.triangles.push_back(uvec3(a + s, a + s1, b + s));
      if (!b_pole) mesh.triangles.push_back(uvec3(a + s1, b + s1, b + s));
    }
  }
  orient_by_normals(mesh);
  return mesh;
}

}  // namespace caustics
