// The process's heap policy, set once at the start of each program (caustics, caustics-view).
#pragma once

namespace caustics {

// Keeps freed memory in the heap for the next allocation instead of handing it back to the
// system, and serves blocks of up to 32 MB (glibc's ceiling) from the heap rather than from
// fresh mappings. Memory new to the process costs a page fault at its first touch, on the
// development machine (a VM) about as much as filling it: a million-triangle OBJ, whose arrays
// grow by doubling, loads in 819-860 ms this way against 979-999 ms (docs/benchmarks.md, "Long
// thin triangles split"). A no-op outside glibc.
void keep_freed_memory();

}  // namespace caustics
