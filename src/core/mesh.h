// Triangle meshes: loading OBJ (tinyobjloader) and glTF 2.0 (tinygltf, .gltf and .glb),
// vertex normals where a file lacks them (a crease angle keeps sharp edges sharp), and the
// meshes the project generates itself (a lathe: rings, glasses; a heightfield: water).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "shared/types.h"

namespace caustics {

// One triangle list with per-vertex positions and (optional) unit normals.
struct TriangleMesh {
  std::vector<vec3> positions;
  std::vector<vec3> normals;  // one per position, or empty: computed (smooth_normals)
  std::vector<uvec3> triangles;
  int material = -1;  // index into MeshFile::materials, or -1: none given by the file
};

// What a file's material says, mapped to ours (docs/scene-format.md, "Meshes"): glTF's
// transmission (KHR_materials_transmission) makes glass with KHR_materials_ior's index,
// metallic >= 0.5 a mirror of the base colour, anything else diffuse of the base colour.
// OBJ's materials are not read (the scene names the material).
struct MeshMaterial {
  std::string name;
  Material material{};
};

struct MeshFile {
  std::vector<TriangleMesh> parts;  // one per material (OBJ: one in all)
  std::vector<MeshMaterial> materials;
};

// Reads `path` (.obj, .gltf or .glb). glTF: every node of the default scene (or of all roots)
// with its transform, every triangle primitive. Throws InputError naming the file and, where
// the parser says, the line or the glTF field.
MeshFile load_mesh_file(const std::string& path);

// Vertex normals for a mesh without them: each corner takes the angle-weighted mean of the face
// normals around its vertex that lie within `crease_degrees` of its own face's, and a vertex
// whose corners disagree is split. 0 degrees: flat faces.
void smooth_normals(TriangleMesh& mesh, float crease_degrees);

// Turns each triangle whose winding disagrees with its vertex normals (their sum points into
// the face's back) so that cross(v1 - v0, v2 - v0) points the way the normals do.
void orient_by_normals(TriangleMesh& mesh);

// A 4x4 affine transform applied to positions (and, by the inverse transpose, normals); a
// mirroring one also turns the windings, so that they stay counter-clockwise from outside.
void transform_mesh(TriangleMesh& mesh, const glm::mat4& transform);

// A solid of revolution about the y axis: the profile's points (radius >= 0, height) joined
// in order and swept through `segments` steps. The profile runs counter-clockwise seen with the
// radius to the right and height up (outward normals), e.g. up the outside of a glass and down
// its inside. A point at radius 0 closes the surface there. Normals come from the profile's
// tangents, smooth within `crease_degrees` along the profile.
TriangleMesh lathe_mesh(const std::vector<vec2>& profile, uint segments, float crease_degrees);

}  // namespace caustics
