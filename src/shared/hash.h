// Deterministic integer hashing, identical on CPU and GPU (32-bit unsigned wrap-around): the
// photons' jitter, the seeds of progressive passes, the hashed voxel grid's slots.
#ifndef CAUSTICS_SHARED_HASH_H
#define CAUSTICS_SHARED_HASH_H

#include "prelude.h"

CAUSTICS_BEGIN

// PCG-style integer hash (Jarzynski and Olano, "Hash Functions for GPU Rendering", 2020).
INLINE uint hash_u32(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

INLINE uint hash2_u32(uint a, uint b) { return hash_u32(a ^ hash_u32(b)); }

CAUSTICS_END

#endif  // CAUSTICS_SHARED_HASH_H
