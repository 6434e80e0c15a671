// What every kernel of the program shares: shared/types.h's layouts and shared/voxel.h's voxel
// key and run boundaries, compiled as OpenCL C (the prelude's OpenCL branch: one definition of
// each, no copy), and a work-group prefix sum.
//
// The host builds one program from all kernel files (cl/program.cpp) and defines, from its C++
// constants: GROUP_SIZE (every kernel's work-group size), SCAN_ITEMS, RADIX_BITS and RADIX_ITEMS.
#ifndef CAUSTICS_CL_COMMON_CL
#define CAUSTICS_CL_COMMON_CL

// The key must round like the CPU reference's: no fused multiply-adds (the host also asks for
// correctly rounded division where the device offers it).
#pragma OPENCL FP_CONTRACT OFF

#include "shared/prelude.h"
#include "shared/types.h"
#include "shared/voxel.h"

// The sort key of a photon: its voxel's index, or `cell_count` (one past every voxel) for an
// invalid photon, so that a radix sort needs only the bits of cell_count, as the CPU's does.
// grid_dims.w: 1 for a hashed grid (its slots are the keys).
uint photon_sort_key(global const Photon* p, float4 grid_origin, float cell, uint4 grid_dims,
                     uint cell_count) {
  uint key = photon_voxel_key(vload3(0, p->position), p->flags, grid_origin.xyz, cell,
                              grid_dims.xyz, grid_dims.w != 0u);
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
