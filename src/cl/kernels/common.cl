// What every kernel of the program shares: the OpenCL C side of the C++/GLSL subset, so that the
// voxel key and the run boundaries are shared/voxel.h's own functions (not a copy), the photon
// layout, and a work-group prefix sum.
//
// The host builds one program from all kernel files (cl/program.cpp) and defines, from its C++
// constants: GROUP_SIZE (every kernel's work-group size), SCAN_ITEMS, RADIX_BITS, RADIX_ITEMS,
// and shared/types.h's PHOTON_VALID and VOXEL_KEY_INVALID.
#ifndef CAUSTICS_CL_COMMON_CL
#define CAUSTICS_CL_COMMON_CL

// The key must round like the CPU reference's: no fused multiply-adds (the host also asks for
// correctly rounded division where the device offers it).
#pragma OPENCL FP_CONTRACT OFF

// ---- The subset of shared/prelude.h, in OpenCL C ------------------------------------------------
// shared/prelude.h and shared/types.h are skipped (their guards are defined here): types.h's
// structs hold vec3 members, which OpenCL C cannot lay out as C++ and std430 do (its float3 takes
// 16 bytes), and the prelude has no OpenCL branch. The kernels read photons through PhotonData
// below instead; the two constants of types.h that voxel.h uses come from the host.
#define CAUSTICS_SHARED_PRELUDE_H
#define CAUSTICS_SHARED_TYPES_H

typedef float3 vec3;
typedef int3 ivec3;
typedef uint3 uvec3;
// GLSL's constructor-style conversions (a type name followed by '(' expands, the type does not).
#define ivec3(v) convert_int3(v)
#define uvec3(v) convert_uint3(v)
#define uint(v) ((uint)(v))

#define CONST __constant
#define INLINE
#define CAUSTICS_BEGIN
#define CAUSTICS_END

#include "shared/voxel.h"

// ---- Data layouts -------------------------------------------------------------------------------
// shared/types.h's Photon (32 bytes): position and flags, then power and wavelength.
typedef struct {
  float4 position_flags;  // xyz: position; w: the flags' bits
  float4 power_wavelength;
} PhotonData;

// shared/types.h's VoxelRange: the run [begin, end) of a voxel's photons in the sorted map. The
// fields are written one at a time, by different work items (fill_voxels).
typedef struct {
  uint begin;
  uint end;
} VoxelRangeData;

// The sort key of a photon: its voxel's index, or `cell_count` (one past every voxel) for an
// invalid photon, so that a radix sort needs only the bits of cell_count, as the CPU's does.
uint photon_sort_key(PhotonData p, float4 grid_origin, float cell, uint4 grid_dims,
                     uint cell_count) {
  uint key = photon_voxel_key(p.position_flags.xyz, as_uint(p.position_flags.w), grid_origin.xyz,
                              cell, grid_dims.xyz);
  return key == VOXEL_KEY_INVALID ? cell_count : key;
}

// ---- Work-group prefix sum ----------------------------------------------------------------------
// Sum of `value` over the work items before this one; `*total` gets the sum over all of them.
// Hillis-Steele in local memory, log2(GROUP_SIZE) steps. Every item of the group must call it.
uint group_exclusive_scan(uint value, local uint* scratch, uint* total) {
  uint t = get_local_id(0);
  scratch[t] = value;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint offset = 1u; offset < GROUP_SIZE; offset <<= 1u) {
    uint add = t >= offset ? scratch[t - offset] : 0u;
    barrier(CLK_LOCAL_MEM_FENCE);
    scratch[t] += add;
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  uint inclusive = scratch[t];
  *total = scratch[GROUP_SIZE - 1u];
  barrier(CLK_LOCAL_MEM_FENCE);  // the caller may reuse the scratch array
  return inclusive - value;
}

#define GROUP_KERNEL kernel __attribute__((reqd_work_group_size(GROUP_SIZE, 1, 1)))

#endif  // CAUSTICS_CL_COMMON_CL
