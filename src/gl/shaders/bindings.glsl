// The scene's storage blocks at the BINDING_* points of shared/types.h, one per entry of its
// array lists, and the GLSL side of the access macros through which the shared code reaches them
// (shared/prelude.h): in GLSL the scene is global, so SCENE_IN and SCENE are empty. Include this
// before any shared header that uses the scene.
//
// Blocks are read-only unless a pass says otherwise before including this file: the photon
// tracing passes write the map (PHOTON_MAP_ACCESS empty, i.e. read-write, since the gather code
// they include reads it), the voxel build the voxel array (VOXEL_ARRAY_ACCESS writeonly).
// Read-only lets the compiler use the non-coherent load path.
#ifndef CAUSTICS_GL_BINDINGS_GLSL
#define CAUSTICS_GL_BINDINGS_GLSL

#include "shared/types.h"

#ifndef PHOTON_MAP_ACCESS
#define PHOTON_MAP_ACCESS readonly
#endif
#ifndef VOXEL_ARRAY_ACCESS
#define VOXEL_ARRAY_ACCESS readonly
#endif
#ifndef GEOMETRY_ACCESS  // the BVH nodes and vertices: animated geometry's passes write them
#define GEOMETRY_ACCESS readonly
#endif

// The per-frame block is uniform (std140, identical to std430 for FrameParams): every
// invocation reads the same values.
layout(std140, binding = BINDING_FRAME) uniform FrameBlock { FrameParams frame_; };
// One storage block per entry of shared/types.h's array lists. Passes that never intersect the
// scene leave its blocks out (WITHOUT_GEOMETRY): Mesa counts every declared block against its
// limit of 16 per shader.
#define CAUSTICS_STORAGE_BLOCK(type, member, Block, array, BINDING_NAME, number, access) \
  layout(std430, binding = BINDING_NAME) access buffer Block { type array[]; };
#ifndef WITHOUT_GEOMETRY
CAUSTICS_SCENE_ARRAYS(CAUSTICS_STORAGE_BLOCK)
#endif
CAUSTICS_FRAME_ARRAYS(CAUSTICS_STORAGE_BLOCK)
#undef CAUSTICS_STORAGE_BLOCK

#define SCENE_IN
#define SCENE
#define FRAME frame_
#define SCENE_AT(member, array, i) array[i]  // SHAPE(i) and the others: shared/types.h

#endif  // CAUSTICS_GL_BINDINGS_GLSL
