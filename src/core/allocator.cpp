#include "core/allocator.h"

#include <cstdlib>  // defines __GLIBC__ on glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace caustics {

void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // the largest glibc accepts; beyond it, mappings
  mallopt(M_TRIM_THRESHOLD, 1 << 30);   // the heap's free top stays until it passes 1 GB
  mallopt(M_TOP_PAD, 64 << 20);         // and grows 64 MB at a time
#endif
}

}  // namespace caustics
