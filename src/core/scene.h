// The scene model: what a scene file or a built-in scene describes, held in the shared GPU
// layouts (src/shared/types.h) so that every backend uploads the same arrays unchanged.
#pragma once

#include <string>
#include <vector>

#include "core/bvh.h"
#include "shared/types.h"

namespace caustics {

// Camera as the user writes it; make_camera() turns it into the shared Camera frame.
struct CameraDesc {
  vec3 position{0.0f, 5.0f, 9.0f};
  vec3 target{0.0f, 2.0f, 0.0f};
  vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_degrees = 50.0f;  // vertical field of view
  bool operator==(const CameraDesc&) const = default;
};

// Per-scene defaults of the render settings; the CLI overrides each.
struct RenderDefaults {
  float eps = 0.04f;  // gather radius = voxel side, scene units
  uint max_depth = 5u;
  uint kernel = KERNEL_LINEAR;
  uint image_width = 1920u;
  uint image_height = 1080u;
  float exposure = 1.0f;  // linear scale before tone mapping
};

// An entry of Scene::prims that is a piece of a split triangle, and the piece's region.
struct PieceRegion {
  uint entry;
  Aabb region;
};

struct Scene {
  std::string name;    // built-in name or file path
  std::string source;  // file the scene came from ("" for built-ins), for messages

  // The arrays the GPU and the CPU reference read as they are: one vector per entry of
  // shared/types.h's CAUSTICS_SCENE_ARRAYS, by the entry's member name.
  std::vector<Material> materials;
  std::vector<std::string> material_names;  // same order as materials
  std::vector<Shape> shapes;
  std::vector<Blob> blobs;    // referenced by metaball shapes (first, count)
  std::vector<Light> lights;  // first_photon is filled by finalize_scene()

  // Triangle meshes, in world space: a SHAPE_MESH shape owns vertices [first, first + count)
  // and the entries of `triangles` whose shape it is (Primitive, vertex indices into
  // `vertices`, counter-clockwise seen from outside).
  std::vector<Vertex> vertices;
  std::vector<Primitive> triangles;  // not uploaded: the BVH's leaves hold them, in `prims`
  // Which state of `vertices` and the BVH this is: a number new to the process at each change
  // (add_mesh, animate_scene, blobs_moved, a build or refit by finalize_scene), so that a GPU
  // copy of the geometry is uploaded again only when it is another's or stale. Copies of a
  // scene share it, and their geometry. Code that moves vertices itself calls finalize_scene.
  uint64_t geometry_version = 0u;

  // Water surfaces (shared/water.h): meshes whose vertices move with their waves. Not in the
  // scene's uploaded arrays: the GL backend moves the vertices in a pass of its own.
  std::vector<WaterSurface> waters;
  std::vector<Wave> waves;

  // The hierarchy rays meet the scene through, made by finalize_scene (core/bvh.h): `prims`
  // holds the unbounded shapes first (unbounded_count of them), then the bounded shapes and
  // the triangles in leaf order; `nodes` the BVH over the latter. Rebuilt when the primitives
  // change, refitted when only their places do (moved blobs). A long thin triangle may appear
  // several times, as pieces (core/bvh.h's split_triangle): `pieces` names those entries of
  // `prims` and the regions a refit clips their triangles to.
  std::vector<Primitive> prims;
  std::vector<PieceRegion> pieces;
  std::vector<BvhNode> nodes;
  uint unbounded_count = 0u;
  uint bvh_depth = 0u;
  double bvh_build_ms = 0.0;  // the last build's time (with the primitives' boxes)
  double bvh_refit_ms = 0.0;  // the last refit's
  double mesh_load_ms = 0.0;  // reading and parsing the scene's mesh files
  uint64_t bvh_key = 0u;  // what `prims` was built from: shape types and triangle count

  CameraDesc camera;
  RenderDefaults defaults;
  vec3 ambient{0.02f};     // constant term (times albedo) so that shadows are not black
  vec3 background{0.0f};   // radiance of rays that leave the scene

  // Scene bounding box: the voxel grid covers it. Given by the file, or the union of the finite
  // shapes' boxes (planes are infinite and add nothing).
  bool has_bounds = false;
  vec3 bounds_min{0.0f};
  vec3 bounds_max{0.0f};
};

struct TriangleMesh;  // core/mesh.h

// Appends a mesh shape of `material` holding the mesh's triangles (its normals, or flat ones
// where it has none); returns the shape's index. finalize_scene then builds the hierarchy.
uint add_mesh(Scene& scene, const TriangleMesh& mesh, uint material);

// A water surface of `material` (its mesh at time 0, added with add_mesh) with the given
// waves; returns the mesh shape's index.
uint add_water(Scene& scene, WaterSurface surface, const std::vector<Wave>& waves, uint material);

// Moves the water surfaces' vertices to where their waves are at `time` (seconds) and refits
// the BVH: the CPU renderer's frames; the GL backend does the same on the GPU.
void animate_scene(Scene& scene, float time);

// After code has moved the blobs of metaball shapes (the viewer's animation): their shapes'
// boxes, the scene's bounds where derived and the BVH's boxes, without finalize_scene's checks
// of every shape and hash of every triangle.
void blobs_moved(Scene& scene);

// A blob's fields that follow from its radius and weight and its shape's threshold: inv_radius2
// and iso_radius.
void derive_blob(Blob& blob, float threshold);

// The box of a metaball shape's surface, the `count` blobs from `blobs` on at `threshold` T:
// where the field meets T, one of the n = count kernels reaches T / n at least, which a blob
// does only inside the sphere of radius R sqrt(1 - (T / (n w))^(1/3)) (none where n w < T), so
// the union of those spheres' boxes holds the surface. It is tighter than the supports' (0.81
// of their radii in the paper's scene), and the intersector clips rays to it before its walk.
// Each radius is widened by 1e-4 of itself against the rounding of the walk's floats.
void metaball_box(const Blob* blobs, uint count, float threshold, vec3& lo, vec3& hi);

// Fills derived fields (derive_blob's, metaball bounding boxes, lights' first_photon, the
// bounds when not given) and checks what the loader cannot check field by field. Throws
// InputError. Idempotent: call again after changing the lights' grids.
void finalize_scene(Scene& scene);

// Photons emitted per frame: the sum of the lights' grids.
uint emitted_photon_count(const Scene& scene);

// Sets every light's photon grid (the CLI's --photons), then re-finalises.
void set_photon_grid(Scene& scene, uint grid_x, uint grid_y);

Camera make_camera(const CameraDesc& desc, uint image_width, uint image_height);

// A built-in scene by name ("metaballs", the paper's test and the default, ...), a scene file
// (a path ending in .json), or InputError naming the unknown name and the known ones.
Scene load_scene(const std::string& name_or_path);
Scene load_scene_file(const std::string& path);  // throws SceneError (file, line, field)
Scene load_scene_json(const std::string& text, const std::string& file_name);
Scene builtin_scene(const std::string& name);
std::vector<std::string> builtin_scene_names();

}  // namespace caustics
