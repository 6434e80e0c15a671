#include "cl/program.h"

#include <sstream>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "core/include_splicer.h"
#include "shared/types.h"

namespace caustics::cl {
namespace detail {
// The table cmake/embed_files.cmake generates: path under src/ -> text.
extern const std::pair<std::string_view, std::string_view> embedded_kernels[];
extern const unsigned embedded_kernels_count;
}  // namespace detail

namespace {

constexpr std::string_view kKernelDir = "cl/kernels/";

const std::string_view* find_file(const std::string& path) {
  for (unsigned i = 0; i < detail::embedded_kernels_count; ++i)
    if (detail::embedded_kernels[i].first == path) return &detail::embedded_kernels[i].second;
  return nullptr;
}

bool kernel_file_exists(const std::string& path) { return find_file(path) != nullptr; }

std::string read_kernel_file(const std::string& path) {
  const std::string_view* text = find_file(path);
  if (text == nullptr) throw RuntimeError("cannot find kernel source \"" + path + "\"");
  return std::string(*text);
}

IncludeSplicer kernel_splicer() {
  return IncludeSplicer({kernel_file_exists, read_kernel_file},
                        IncludeSplicer::LineNames::quoted_path);
}

}  // namespace

std::string program_source(const std::string& path) {
  IncludeSplicer splicer = kernel_splicer();
  if (!path.empty()) {
    splicer.splice(path);
    return splicer.text();
  }
  for (unsigned i = 0; i < detail::embedded_kernels_count; ++i) {
    std::string file(detail::embedded_kernels[i].first);
    if (file.compare(0, kKernelDir.size(), kKernelDir) == 0) splicer.splice(file);
  }
  return splicer.text();
}

std::string build_options(const DeviceInfo& device) {
  std::ostringstream o;
  o << "-cl-std=CL1.2 -DGROUP_SIZE=" << kGroupSize << "u -DSCAN_ITEMS=" << kScanItems
    << "u -DRADIX_BITS=" << kRadixBits << "u -DRADIX_ITEMS=" << kRadixItems << "u";
  if (device.correctly_rounded_divide) o << " -cl-fp32-correctly-rounded-divide-sqrt";
  return o.str();
}

}  // namespace caustics::cl
