// The scene's storage blocks at the BINDING_* points of shared/types.h, and the accessor macros
// through which the shared code reaches them (shared/prelude.h): in GLSL the scene is global, so
// SCENE_IN and SCENE are empty. Include this before any shared header that uses the scene.
//
// Blocks are read-only unless a pass says otherwise before including this file: the photon
// tracing pass writes the map (PHOTON_MAP_ACCESS writeonly), the voxel build the voxel array
// (VOXEL_ARRAY_ACCESS empty, i.e. read-write). Read-only lets the compiler use the
// non-coherent load path.
#ifndef CAUSTICS_GL_BINDINGS_GLSL
#define CAUSTICS_GL_BINDINGS_GLSL

#include "shared/types.h"

#ifndef PHOTON_MAP_ACCESS
#define PHOTON_MAP_ACCESS readonly
#endif
#ifndef VOXEL_ARRAY_ACCESS
#define VOXEL_ARRAY_ACCESS readonly
#endif

// The per-frame block is uniform (std140, identical to std430 for FrameParams): every
// invocation reads the same values.
layout(std140, binding = BINDING_FRAME) uniform FrameBlock { FrameParams frame_; };
// Passes that never intersect the scene leave its blocks out (WITHOUT_GEOMETRY): Mesa counts
// every declared block against its limit of 16 per shader.
#ifndef WITHOUT_GEOMETRY
layout(std430, binding = BINDING_SHAPES) readonly buffer ShapeBlock { Shape shapes_[]; };
layout(std430, binding = BINDING_MATERIALS) readonly buffer MaterialBlock { Material materials_[]; };
layout(std430, binding = BINDING_BLOBS) readonly buffer BlobBlock { Blob blobs_[]; };
layout(std430, binding = BINDING_LIGHTS) readonly buffer LightBlock { Light lights_[]; };
#endif
layout(std430, binding = BINDING_PHOTONS) PHOTON_MAP_ACCESS buffer PhotonBlock { Photon photons_[]; };
layout(std430, binding = BINDING_VOXELS) VOXEL_ARRAY_ACCESS buffer VoxelBlock { VoxelRange voxels_[]; };

#define SCENE_IN
#define SCENE
#define FRAME frame_
#define SHAPE(i) shapes_[i]
#define MATERIAL(i) materials_[i]
#define BLOB(i) blobs_[i]
#define LIGHT(i) lights_[i]
#define PHOTON(i) photons_[i]
#define VOXEL(i) voxels_[i]

#endif  // CAUSTICS_GL_BINDINGS_GLSL
