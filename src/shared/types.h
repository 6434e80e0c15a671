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
#endif

// ---- Materials -------------------------------------------------------------------------------
CONST uint MATERIAL_DIFFUSE = 0u;  // Lambertian; receives photons (the caustic is gathered here)
CONST uint MATERIAL_MIRROR = 1u;   // perfect specular reflection, scaled by `color`
CONST uint MATERIAL_GLASS = 2u;    // dielectric: Fresnel reflection + Snell refraction, TIR

struct Material {
  VEC3(color);       // diffuse: albedo; mirror: reflectance; glass: unused. Each in [0, 1]
  uint type;        // MATERIAL_*
  VEC3(absorption);  // glass: Beer-Lambert coefficient per scene unit (>= 0); 0 = clear glass
  float ior;        // glass: index of refraction of the inside relative to the outside (> 0)
};

// ---- Shapes ----------------------------------------------------------------------------------
CONST uint SHAPE_PLANE = 0u;      // p0 = (unit normal, offset d): points x with dot(n, x) = d
CONST uint SHAPE_BOX = 1u;        // axis-aligned: p0.xyz = min corner, p1.xyz = max corner
CONST uint SHAPE_SPHERE = 2u;     // p0 = (centre, radius)
CONST uint SHAPE_METABALLS = 3u;  // blobs [first_blob, first_blob + blob_count); p0.w = threshold;
                                  // p0.xyz / p1.xyz = bounding box of the blobs' supports

struct Shape {
  uint type;        // SHAPE_*
  uint material;    // index into the material buffer
  uint first_blob;  // metaballs only
  uint blob_count;  // metaballs only, at most MAX_BLOBS_PER_SHAPE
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
  float inv_radius2;  // 1 / radius^2, filled by the scene builder
  float pad0;
  float pad1;
};

CONST uint MAX_BLOBS_PER_SHAPE = 32u;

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
CONST uint GATHER_VOXEL = 2u;          // map sorted by voxel; the 27 voxels around the point
CONST uint GATHER_NONE = 3u;           // no caustic term (direct light only)

CONST uint FRAME_STORE_DIRECT = 1u;     // store photons at direct diffuse hits too
CONST uint FRAME_PHOTON_ROULETTE = 2u;  // at glass, choose reflection or refraction at random
                                        // with the Fresnel probability (else: always refract,
                                        // carrying the transmitted fraction)
CONST uint FRAME_JITTER = 4u;           // jitter photons inside their grid cells (by seed)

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
  UVEC3(grid_dims);      // voxels per axis
  uint flags;            // FRAME_*
  VEC3(ambient);          // constant irradiance-like term, times albedo, for unlit regions
  uint seed;
  VEC3(background);       // radiance of rays that leave the scene
  uint emitted_photons;  // photons emitted per frame (sum of the lights' grids)
  float cell;            // voxel side: eps, or more where the grid grew to fit the voxel limit
                         // (the 27 voxels around a point still hold every photon within eps)
  float scene_scale;     // longest side of the scene's bounds: the scale of ray offsets
  uint pad0;
  uint pad1;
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
  uint shape;
  uint pad0;
  uint pad1;
  uint pad2;
};

// Binding points of the shader storage blocks, used by the GL host code and the shaders alike.
CONST uint BINDING_FRAME = 0u;  // uniform block
CONST uint BINDING_SHAPES = 1u;
CONST uint BINDING_MATERIALS = 2u;
CONST uint BINDING_BLOBS = 3u;
CONST uint BINDING_LIGHTS = 4u;
CONST uint BINDING_PHOTONS = 5u;
CONST uint BINDING_VOXELS = 6u;
CONST uint BINDING_IMAGE = 7u;

CAUSTICS_END


#ifdef CAUSTICS_CPP
#include <cstddef>
namespace caustics {
// C++ and GLSL must agree byte for byte (std430; FrameParams also as std140).
static_assert(sizeof(Material) == 32);
static_assert(sizeof(Shape) == 48 && offsetof(Shape, p0) == 16);
static_assert(sizeof(Blob) == 32);
static_assert(sizeof(Light) == 96 && offsetof(Light, power) == 32 && offsetof(Light, edge_v) == 80);
static_assert(sizeof(Camera) == 64);
static_assert(offsetof(FrameParams, image_size) == 64 && offsetof(FrameParams, grid_origin) == 96);
static_assert(offsetof(FrameParams, grid_dims) == 112 && offsetof(FrameParams, ambient) == 128);
static_assert(sizeof(FrameParams) == 176 && offsetof(FrameParams, cell) == 160);
static_assert(sizeof(Photon) == 32 && offsetof(Photon, power) == 16);
static_assert(sizeof(VoxelRange) == 8);

// What a shader sees as its storage blocks, for the C++ build of the shared functions.
struct SceneBuffers {
  FrameParams frame{};
  const Shape* shapes = nullptr;
  const Material* materials = nullptr;
  const Blob* blobs = nullptr;
  const Light* lights = nullptr;
  const Photon* photons = nullptr;    // the map, ordered as frame.gather needs
  const VoxelRange* voxels = nullptr;  // voxel gather only
};
}  // namespace caustics

#define SCENE_IN const ::caustics::SceneBuffers &scene_,
#define SCENE scene_,
#define FRAME (scene_.frame)
#define SHAPE(i) (scene_.shapes[i])
#define MATERIAL(i) (scene_.materials[i])
#define BLOB(i) (scene_.blobs[i])
#define LIGHT(i) (scene_.lights[i])
#define PHOTON(i) (scene_.photons[i])
#define VOXEL(i) (scene_.voxels[i])
#endif

#endif  // CAUSTICS_SHARED_TYPES_H
