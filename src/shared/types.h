// Every data layout the passes exchange, defined once for C++ and GLSL (std430 / std140).
//
// Each vec3 is followed by a 4-byte scalar so that C++ (glm::vec3 is 12 bytes), GLSL (vec3
// aligned to 16) and OpenCL C (VEC3: three floats) agree; the C++ build checks sizes and
// offsets with static_assert at the end of this file, tests/cl_layout_test.cpp OpenCL's.
// Units: lengths in scene units (the default room is 10 units wide), power in
// watts per RGB channel, angles in radians.
#ifndef CAUSTICS_SHARED_TYPES_H
#define CAUSTICS_SHARED_TYPES_H

#include "prelude.h"

CAUSTICS_BEGIN

#ifdef __OPENCL_VERSION__
// C's struct tags are not type names: declared here, defined below.
typedef struct Material Material;
typedef struct Shape Shape;
typedef struct Blob Blob;
typedef struct Light Light;
typedef struct Camera Camera;
typedef struct FrameParams FrameParams;
typedef struct Photon Photon;
typedef struct VoxelRange VoxelRange;
typedef struct Ray Ray;
typedef struct Hit Hit;
typedef struct BvhNode BvhNode;
typedef struct Primitive Primitive;
typedef struct Vertex Vertex;
typedef struct Wave Wave;
typedef struct WaterSurface WaterSurface;
#endif

// ---- Materials -------------------------------------------------------------------------------
CONST uint MATERIAL_DIFFUSE = 0u;  // Lambertian; receives photons (the caustic is gathered here)
CONST uint MATERIAL_MIRROR = 1u;   // perfect specular reflection, scaled by `color`
CONST uint MATERIAL_GLASS = 2u;    // dielectric: Fresnel reflection + Snell refraction, TIR

struct Material {
  VEC3(color);       // diffuse: albedo; mirror: reflectance; glass: unused. Each in [0, 1]
  uint type;        // MATERIAL_*
  VEC3(absorption);  // glass: Beer-Lambert coefficient per scene unit (>= 0); 0 = clear glass
  float ior;        // glass: index of refraction of the inside (> 0), at the d line
                    // (587.56 nm) where the glass is dispersive
  VEC3(dispersion);  // glass: Cauchy coefficients (B, C, D) about the d line, lambda in um
                     // (shared/spectrum.h's dispersive_ior); 0 = the same index at every
                     // wavelength
  float outside_ior;  // glass: the index of the medium on the surface's outer side (0 or 1:
                      // air; 1.5 where water meets the glass it fills). The surface refracts
                      // by ior / outside_ior (docs/scene-format.md, "Interfaces")
  VEC3(outside_absorption);  // glass: that outer medium's absorption, applied to a segment
                             // that ends entering this surface
  float pad0;
};

// ---- Shapes ----------------------------------------------------------------------------------
CONST uint SHAPE_PLANE = 0u;      // p0 = (unit normal, offset d): points x with dot(n, x) = d
CONST uint SHAPE_BOX = 1u;        // axis-aligned: p0.xyz = min corner, p1.xyz = max corner
CONST uint SHAPE_SPHERE = 2u;     // p0 = (centre, radius)
CONST uint SHAPE_METABALLS = 3u;  // blobs [first, first + count); p0.w = threshold;
                                  // p0.xyz / p1.xyz = bounding box of the blobs' supports
CONST uint SHAPE_PRISM = 4u;      // a triangular prism along z, apex up: p0 = (centre of its base
                                  // edge's line at mid-length, half its length), p1 = (half the
                                  // base's width, the height, 0, 0)
CONST uint SHAPE_MESH = 5u;       // triangles (the Primitive entries whose shape it is), their
                                  // vertices [first, first + count) of the vertex array;
                                  // p0.xyz / p1.xyz = bounding box

struct Shape {
  uint type;      // SHAPE_*
  uint material;  // index into the material buffer
  uint first;     // metaballs: first blob; meshes: first vertex
  uint count;     // metaballs: blobs, at most MAX_BLOBS_PER_SHAPE; meshes: vertices
  vec4 p0;
  vec4 p1;
};

// One centre of a metaball field. Its contribution is weight * (1 - r^2/radius^2)^3 for r below
// radius and 0 beyond (a compact-support "soft object" kernel, C2 at the support's edge); the
// surface is where the sum over the shape's blobs equals the shape's threshold.
struct Blob {
  VEC3(center);
  float radius;       // support radius (> 0)
  float weight;       // field strength at the centre (> 0)
  float inv_radius2;  // 1 / radius^2, filled by the scene builder (derive_blob, core/scene.h)
  float iso_radius;   // where this blob's kernel alone equals its shape's threshold (0: nowhere,
                      // its weight <= the threshold), filled by the scene builder too
  float pad1;
};

CONST uint MAX_BLOBS_PER_SHAPE = 32u;

// ---- Triangles and the bounding volume hierarchy ---------------------------------------------
// Every ray meets the scene through one BVH (shared/intersect.h's traversal, the builder in
// core/bvh.cpp): its leaves hold Primitive entries, each a triangle of a mesh or a whole
// bounded analytic shape (sphere, box, prism, metaballs). Unbounded shapes (planes) are the
// first FrameParams.unbounded_count entries of the primitive array, which every ray tests
// before the hierarchy.
CONST uint PRIM_SHAPE = 0xffffffffu;  // Primitive.v0 of an analytic shape

struct Primitive {
  uint v0;     // a triangle's vertices (indices into the vertex array), counter-clockwise
  uint v1;     // seen from outside: the geometric normal cross(v1 - v0, v2 - v0) points out;
  uint v2;     // v0 = PRIM_SHAPE: the whole shape `shape`
  uint shape;  // the shape it belongs to (material, and the surface a hit is projected onto)
};

struct Vertex {
  VEC3(position);
  float pad0;
  VEC3(normal);  // unit shading normal, or zero: the triangle's own (flat shading)
  float pad1;
};

// A node of the hierarchy, in depth-first order: an interior node's first child follows it,
// its second is at `first`; a leaf (count > 0) holds primitives [first, first + count).
struct BvhNode {
  VEC3(lo);
  uint first;
  VEC3(hi);
  uint count;
};

CONST uint BVH_STACK_SIZE = 32u;  // the traversal's stack; the builder keeps depth below it
                                  // (32 on 2026-12-21: pass 4 of the room with the vase 20% faster
                                  // on the GPU than with 64; 1M triangles take a depth of 23)

// ---- Water: a heightfield mesh that moves (shared/water.h) -----------------------------------
// One train of waves: height amplitude sin(k (dir . (x, z)) - omega t + phase).
struct Wave {
  float dir_x;  // unit direction of travel in the xz plane
  float dir_z;
  float k;      // wave number, 2 pi / wavelength
  float omega;  // angular frequency (deep water: sqrt(g k))
  float amplitude;
  float phase;
  float pad0;
  float pad1;
};

// A water surface: a grid of cells_x x cells_z cells (two triangles each) over the rectangle
// from `corner` (its min x and z, at the rest height y) of size_x by size_z, its vertices
// [first_vertex, first_vertex + (cells_x + 1)(cells_z + 1)) of the vertex array, row by row
// along x; its height the sum of waves [first_wave, first_wave + wave_count).
struct WaterSurface {
  VEC3(corner);
  uint first_vertex;
  float size_x;
  float size_z;
  uint cells_x;
  uint cells_z;
  uint first_wave;
  uint wave_count;
  uint pad0;
  uint pad1;
};

// The shape and material types a scene holds, one bit each (1 << SHAPE_*, 1 << MATERIAL_*). A
// backend that compiles its passes for one scene (GL) defines them, and the code for the types
// the scene lacks folds away: a room of planes traces no metaballs, and a scene without mirrors
// or glass grows no ray tree. Every type where they are not defined.
#ifndef SCENE_SHAPE_TYPES
#define SCENE_SHAPE_TYPES 0xffffffffu
#endif
#ifndef SCENE_MATERIAL_TYPES
#define SCENE_MATERIAL_TYPES 0xffffffffu
#endif
#define HAS_SHAPE_TYPE(type) ((SCENE_SHAPE_TYPES & (1u << (type))) != 0u)
#define HAS_MATERIAL_TYPE(type) ((SCENE_MATERIAL_TYPES & (1u << (type))) != 0u)

// ---- Lights ----------------------------------------------------------------------------------
CONST uint LIGHT_POINT_AIMED = 0u;  // the paper's light: a point whose photons pass through the
                                    // nodes of a grid_x x grid_y grid on the aim rectangle
                                    // (corner, edge_u, edge_v); it lights the scene in all
                                    // directions, only its photons are aimed
CONST uint LIGHT_POINT = 1u;        // a point emitting uniformly in all directions
CONST uint LIGHT_RECT = 2u;         // a one-sided Lambertian rectangle (corner, edge_u, edge_v),
                                    // emitting towards cross(edge_u, edge_v)

struct Light {
  uint type;          // LIGHT_*
  uint grid_x;        // photons per row of the photon grid
  uint grid_y;        // rows of the photon grid
  uint first_photon;  // index of this light's first photon in the photon map
  VEC3(position);      // point lights: position
  uint shadow_samples;  // rect light: shadow rays per shaded point, per axis (n x n)
  VEC3(power);         // total emitted power, W per channel (for the aimed light: over all
                      // directions, of which the aim rectangle receives its solid-angle share)
  float pad0;
  VEC3(corner);        // aim rectangle (aimed light) or emitting rectangle (rect light)
  float pad1;
  VEC3(edge_u);
  float pad2;
  VEC3(edge_v);
  float pad3;
};

// ---- Camera and per-frame parameters -----------------------------------------------------------
struct Camera {
  VEC3(position);
  float tan_half_fov;  // tan of half the vertical field of view
  VEC3(forward);        // unit vectors of the camera frame
  float aspect;        // width / height
  VEC3(right);
  float pad0;
  VEC3(up);
  float pad1;
};

CONST uint KERNEL_LINEAR = 0u;      // formula (1): max(0, 1 - r/eps)
CONST uint KERNEL_SMOOTHSTEP = 1u;  // formula (2): 1 - smoothstep(0, eps, r)

CONST uint GATHER_BRUTE = 0u;          // every photon of the map
CONST uint GATHER_LEXICOGRAPHIC = 1u;  // map sorted by (x, y, z); binary search of the x-slab
CONST uint GATHER_VOXEL = 2u;          // map sorted by voxel; the voxels around the point
CONST uint GATHER_NONE = 3u;           // no caustic term (direct light only)

CONST uint FRAME_STORE_DIRECT = 1u;     // store photons at direct diffuse hits too
CONST uint FRAME_PHOTON_ROULETTE = 2u;  // at glass, choose reflection or refraction at random
                                        // with the Fresnel probability (else: always refract,
                                        // carrying the transmitted fraction)
CONST uint FRAME_JITTER = 4u;           // jitter photons inside their grid cells (by seed)
CONST uint FRAME_HASHED_GRID = 8u;      // the voxel grid is hashed (shared/voxel.h): voxel keys
                                        // are slots of a table of grid_dims.x entries
CONST uint FRAME_SPECTRAL = 16u;        // the scene has dispersive glass: photons carry a
                                        // wavelength each, and camera paths through that glass
                                        // one (shared/spectrum.h)

CONST uint MAX_TRACE_DEPTH = 16u;  // upper bound of FrameParams.max_depth (the ray stack's size)

struct FrameParams {
  Camera camera;
  uvec2 image_size;      // pixels
  uint max_depth;        // ray segments per path, 1..MAX_TRACE_DEPTH (paper: 5)
  uint gather_kernel;    // KERNEL_*: the gather's kernel
  uint gather;           // GATHER_*
  uint shape_count;
  uint light_count;
  uint photon_count;     // photons in the map: all of them (brute force) or the valid ones,
                         // sorted first (lexicographic, voxel)
  VEC3(grid_origin);     // min corner of the voxel grid (shared/grid.h: over the stored
                         // photons or the scene bounds, slightly padded)
  float eps;             // gather radius
  UVEC3(grid_dims);      // voxels per axis; a hashed grid: (table entries, 1, 1)
  uint flags;            // FRAME_*
  VEC3(ambient);          // constant irradiance-like term, times albedo, for unlit regions
  uint seed;
  VEC3(background);       // radiance of rays that leave the scene
  uint emitted_photons;  // photons emitted per frame (sum of the lights' grids)
  float cell;            // voxel side: min_cell, or more where the grid grew to fit the voxel
                         // limit (the gather walks the voxels its box of side 2 eps overlaps)
  float scene_scale;     // longest side of the scene's bounds: the scale of ray offsets
  float pixel_offset_x;  // where in its pixel the camera ray passes, from the pixel's centre in
  float pixel_offset_y;  // pixels, each in [-0.5, 0.5): 0 = the centre (progressive passes
                         // move it for anti-aliasing)
  uint unbounded_count;  // primitives tested by every ray before the BVH (planes)
  uint node_count;       // BVH nodes (0: no bounded primitive)
  float time;            // seconds: where animated geometry (water's waves) stands
  float min_cell;        // the voxel side asked for: eps x RenderSettings::voxel_side (>= eps)
};

// ---- Photon map and voxel array ------------------------------------------------------------------
CONST uint PHOTON_VALID = 1u;  // flag: the photon was stored on a diffuse surface

struct Photon {
  VEC3(position);     // hit point on the diffuse surface
  uint flags;        // PHOTON_VALID; bits 8..15: specular bounces before storage
  VEC3(power);        // W per channel
  float wavelength;  // nm, for spectral photons; 0 for RGB photons
};

CONST uint VOXEL_KEY_INVALID = 0xffffffffu;  // key of an invalid photon: sorts after all others

// A voxel's run in the voxel-sorted map: photons [begin, end). The paper stores the first and
// last index; end = last + 1 holds the same, and makes an all-zero array all-empty
// (begin == end), so a fresh zeroed buffer needs no fill pass and a counting sort's prefix sums
// are the ranges themselves.
struct VoxelRange {
  uint begin;
  uint end;
};

// ---- Rays and hits -------------------------------------------------------------------------------
struct Ray {
  VEC3(origin);
  float tmin;
  VEC3(dir);  // unit length
  float tmax;
};

struct Hit {
  VEC3(position);
  float t;
  VEC3(normal);  // unit geometric normal, pointing out of the shape (for planes: as given)
  uint material;
  VEC3(shading);  // unit shading normal on the same side as `normal`: a smooth mesh's
                  // interpolated vertex normals, else `normal` itself
  uint shape;
};

// ---- The scene's arrays ----------------------------------------------------------------------
// Every array the shared code reaches through SCENE_IN, listed once. From these lists come the
// BINDING_* constants below, SceneBuffers (C++), the storage blocks of gl/shaders/bindings.glsl,
// gl/gpu_scene.cpp's buffers, uploads and binds, and cpu/pipeline.cpp's scene_buffers(). Each
// entry is
//   X(type, member, Block, array, BINDING_NAME, binding, access)
// type: the element struct; member: the field of SceneBuffers, and of Scene (core/scene.h) for
// the arrays a scene uploads; Block and array: the GLSL storage block and its array (names are
// spelled out, not pasted, since ## is not portable across GLSL compilers); binding: the
// binding point BINDING_NAME is defined as; access: the block's GLSL memory qualifier.
//
// The arrays a scene uploads (Scene's vectors of the same names). They are the scene's
// geometry: a pass that never intersects it leaves them out (bindings.glsl's WITHOUT_GEOMETRY).
// The small arrays, uploaded whenever the scene changes (moved blobs and lights, materials),
// and the geometry, large, uploaded only where it changed (Scene::geometry_version).
#define CAUSTICS_SCENE_ARRAYS(X) CAUSTICS_SHAPE_ARRAYS(X) CAUSTICS_GEOMETRY_ARRAYS(X)
#define CAUSTICS_SHAPE_ARRAYS(X)                                                     \
  X(Shape, shapes, ShapeBlock, shapes_, BINDING_SHAPES, 1u, readonly)                \
  X(Material, materials, MaterialBlock, materials_, BINDING_MATERIALS, 2u, readonly) \
  X(Blob, blobs, BlobBlock, blobs_, BINDING_BLOBS, 3u, readonly)                     \
  X(Light, lights, LightBlock, lights_, BINDING_LIGHTS, 4u, readonly)
#define CAUSTICS_GEOMETRY_ARRAYS(X)                                                  \
  X(BvhNode, nodes, NodeBlock, nodes_, BINDING_NODES, 5u, GEOMETRY_ACCESS)           \
  X(Primitive, prims, PrimBlock, prims_, BINDING_PRIMS, 6u, readonly)                \
  X(Vertex, vertices, VertexBlock, vertices_, BINDING_VERTICES, 7u, GEOMETRY_ACCESS)
// The arrays each frame makes, bound by the GL renderer and map builder, not uploaded from the
// scene: the photon map, ordered as FrameParams.gather needs, and the voxel array (voxel gather
// only). The passes that write them set their access before including bindings.glsl.
#define CAUSTICS_FRAME_ARRAYS(X)                                                    \
  X(Photon, photons, PhotonBlock, photons_, BINDING_PHOTONS, 8u, PHOTON_MAP_ACCESS) \
  X(VoxelRange, voxels, VoxelBlock, voxels_, BINDING_VOXELS, 9u, VOXEL_ARRAY_ACCESS)

// How the shared code reaches the arrays: SCENE_AT(member, array, i) is each backend's element
// access (C++: below; GLSL: bindings.glsl). A new array adds its accessor here.
#define SHAPE(i) SCENE_AT(shapes, shapes_, i)
#define MATERIAL(i) SCENE_AT(materials, materials_, i)
#define BLOB(i) SCENE_AT(blobs, blobs_, i)
#define LIGHT(i) SCENE_AT(lights, lights_, i)
#define NODE(i) SCENE_AT(nodes, nodes_, i)
#define PRIM(i) SCENE_AT(prims, prims_, i)
#define VERTEX(i) SCENE_AT(vertices, vertices_, i)
#define PHOTON(i) SCENE_AT(photons, photons_, i)
#define VOXEL(i) SCENE_AT(voxels, voxels_, i)

// Binding points, used by the GL host code and the shaders alike: the frame's uniform block,
// the arrays', and pass 4's image. gl/shaders/layout.h numbers the GL backend's own after these.
CONST uint BINDING_FRAME = 0u;  // uniform block
#define CAUSTICS_ARRAY_BINDING(type, member, Block, array, BINDING_NAME, binding, access) \
  CONST uint BINDING_NAME = binding;
CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_BINDING)
CAUSTICS_FRAME_ARRAYS(CAUSTICS_ARRAY_BINDING)
#undef CAUSTICS_ARRAY_BINDING
CONST uint BINDING_IMAGE = 7u;

CAUSTICS_END


#ifdef CAUSTICS_CPP
#include <cstddef>
#include <cstdint>
namespace caustics {
// C++ and GLSL must agree byte for byte (std430; FrameParams also as std140).
static_assert(sizeof(Material) == 64 && offsetof(Material, dispersion) == 32);
static_assert(offsetof(Material, outside_absorption) == 48);
static_assert(sizeof(Shape) == 48 && offsetof(Shape, p0) == 16);
static_assert(sizeof(Blob) == 32);
static_assert(sizeof(Light) == 96 && offsetof(Light, power) == 32 && offsetof(Light, edge_v) == 80);
static_assert(sizeof(Camera) == 64);
static_assert(offsetof(FrameParams, image_size) == 64 && offsetof(FrameParams, grid_origin) == 96);
static_assert(offsetof(FrameParams, grid_dims) == 112 && offsetof(FrameParams, ambient) == 128);
static_assert(sizeof(FrameParams) == 192 && offsetof(FrameParams, cell) == 160);
static_assert(offsetof(FrameParams, unbounded_count) == 176);
static_assert(sizeof(Primitive) == 16 && sizeof(Vertex) == 32 && sizeof(BvhNode) == 32);
static_assert(offsetof(BvhNode, hi) == 16 && offsetof(Vertex, normal) == 16);
static_assert(sizeof(Wave) == 32 && sizeof(WaterSurface) == 48);
static_assert(sizeof(Photon) == 32 && offsetof(Photon, power) == 16);
static_assert(sizeof(VoxelRange) == 8);

// What a shader sees as its storage blocks, for the C++ build of the shared functions: a
// pointer per array of the lists above.
struct SceneBuffers {
  FrameParams frame{};
#define CAUSTICS_ARRAY_POINTER(type, member, Block, array, BINDING_NAME, binding, access) \
  const type* member = nullptr;
  CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_POINTER)
  CAUSTICS_FRAME_ARRAYS(CAUSTICS_ARRAY_POINTER)
#undef CAUSTICS_ARRAY_POINTER
  // The CPU reference's own: the dense grid's block mask (voxel.h), or null (no mask: every
  // gather reads the voxel array).
  const uint32_t* voxel_blocks = nullptr;
};
}  // namespace caustics

#define SCENE_IN const ::caustics::SceneBuffers &scene_,
#define SCENE scene_,
#define FRAME (scene_.frame)
#define SCENE_AT(member, array, i) (scene_.member[i])
#endif

#endif  // CAUSTICS_SHARED_TYPES_H
