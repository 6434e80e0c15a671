#include "cl/program.h"

#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/error.h"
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

// "shared/../cl/x.cl" -> "cl/x.cl".
std::string normalize(const std::string& path) {
  std::vector<std::string> parts;
  std::istringstream in(path);
  for (std::string part; std::getline(in, part, '/');) {
    if (part == ".." && !parts.empty()) {
      parts.pop_back();
    } else if (!part.empty() && part != ".") {
      parts.push_back(part);
    }
  }
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "/") + p;
  return out;
}

class Splicer {
 public:
  void splice(const std::string& path, const std::string& included_from) {
    if (!included_.insert(path).second) return;
    const std::string_view* text = find_file(path);
    if (text == nullptr)
      throw RuntimeError(included_from + "cannot find kernel source \"" + path + "\"");
    out_ << "#line 1 \"" << path << "\"\n";
    std::istringstream in{std::string(*text)};
    int number = 0;
    for (std::string line; std::getline(in, line);) {
      ++number;
      std::string target;
      switch (include_of(line, &target)) {
        case Include::none:
          out_ << line << '\n';
          break;
        case Include::system:
          out_ << '\n';
          break;
        case Include::quoted: {
          std::string where = path + ":" + std::to_string(number) + ": ";
          std::string relative = normalize(path.substr(0, path.rfind('/') + 1) + target);
          splice(find_file(relative) != nullptr ? relative : normalize(target), where);
          out_ << "#line " << number + 1 << " \"" << path << "\"\n";
          break;
        }
      }
    }
  }
  std::string text() const { return out_.str(); }

 private:
  enum class Include { none, system, quoted };
  static Include include_of(const std::string& line, std::string* target) {
    size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != '#') return Include::none;
    i = line.find_first_not_of(" \t", i + 1);
    if (i == std::string::npos || line.compare(i, 7, "include") != 0) return Include::none;
    size_t open = line.find_first_of("\"<", i + 7);
    if (open == std::string::npos) return Include::none;
    if (line[open] == '<') return Include::system;
    size_t close = line.find('"', open + 1);
    *target = line.substr(open + 1, close - open - 1);
    return Include::quoted;
  }

  std::ostringstream out_;
  std::set<std::string> included_;
};

}  // namespace

std::string program_source(const std::string& path) {
  Splicer splicer;
  if (!path.empty()) {
    splicer.splice(path, "");
    return splicer.text();
  }
  for (unsigned i = 0; i < detail::embedded_kernels_count; ++i) {
    std::string file(detail::embedded_kernels[i].first);
    if (file.compare(0, kKernelDir.size(), kKernelDir) == 0) splicer.splice(file, "");
  }
  return splicer.text();
}

std::string build_options(const DeviceInfo& device) {
  std::ostringstream o;
  o << "-cl-std=CL1.2 -DGROUP_SIZE=" << kGroupSize << "u -DSCAN_ITEMS=" << kScanItems
    << "u -DRADIX_BITS=" << kRadixBits << "u -DRADIX_ITEMS=" << kRadixItems
    << "u -DPHOTON_VALID=" << PHOTON_VALID << "u -DVOXEL_KEY_INVALID=" << VOXEL_KEY_INVALID << "u";
  if (device.correctly_rounded_divide) o << " -cl-fp32-correctly-rounded-divide-sqrt";
  return o.str();
}

}  // namespace caustics::cl
