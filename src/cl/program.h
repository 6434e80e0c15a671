// The kernel program: one OpenCL C text assembled from the kernel files embedded in the binary
// (src/cl/kernels, and the shared headers they include), and the sizes and options it is compiled
// with. (No OpenCL types here: the engine builds it, and tests read the text without a device.)
#pragma once

#include <string>

#include "cl/device.h"

namespace caustics::cl {

// Work-group and tile sizes. The kernels get them as -D options, so these are their only
// definition; the dispatch code sizes its launches and buffers by the same constants.
constexpr unsigned kGroupSize = 256;  // every kernel's work-group size (reqd_work_group_size)
constexpr unsigned kScanItems = 4;    // scan.cl: elements per work item
constexpr unsigned kScanBlock = kGroupSize * kScanItems;  // elements per scanned block
constexpr unsigned kRadixBits = 4;                        // radix.cl: key bits per pass
constexpr unsigned kRadixDigits = 1u << kRadixBits;
constexpr unsigned kRadixItems = 4;                        // radix.cl: keys per work item
constexpr unsigned kRadixTile = kGroupSize * kRadixItems;  // keys per work group
constexpr unsigned kBitonicTile = 2 * kGroupSize;  // bitonic.cl: pairs sorted in local memory

// Every kernel file, its `#include "..."` lines replaced by the included file (resolved relative
// to the including file, then to src/; each file once), `#include <...>` lines (C++ headers in
// the shared headers' C++ branches) blanked, and `#line` directives that keep the compiler's
// messages pointing at the real file and line. `path` names one file instead of all of them.
std::string program_source(const std::string& path = "");

// The compile options: the sizes above, and exact rounding of
// division where the device offers it (the voxel key divides by eps, as the CPU does).
std::string build_options(const DeviceInfo& device);

}  // namespace caustics::cl
