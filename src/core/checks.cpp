#include "core/checks.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace caustics {

std::string float_complaint(double value, const std::string& shown) {
  // NaN is not out of range but not > 0 either: positive_complaint says that.
  if (std::isnan(value)) return "";
  if (!(std::abs(value) <= double(std::numeric_limits<float>::max())))
    return "number out of range (got " + shown + ")";
  return "";
}

std::string positive_complaint(double value, const std::string& shown) {
  std::string c = float_complaint(value, shown);
  if (!c.empty()) return c;
  if (!(value > 0.0)) return "must be > 0 (got " + shown + ")";
  if (float(value) == 0.0f) return "number out of range (got " + shown + ", 0 as a float)";
  return "";
}

std::string non_negative_complaint(double value, const std::string& shown) {
  std::string c = float_complaint(value, shown);
  if (!c.empty()) return c;
  if (!(value >= 0.0)) return "must be >= 0 (got " + shown + ")";
  return "";
}

std::string voxel_side_complaint(double value, const std::string& shown) {
  if (!(value >= 1.0 && value <= double(MAX_VOXEL_SIDE)))
    return "must be in [1, " + std::to_string(int(MAX_VOXEL_SIDE)) + "] (got " + shown + ")";
  return "";
}

std::string range_complaint(int64_t value, int64_t lo, int64_t hi, const std::string& shown) {
  if (value < lo || value > hi)
    return "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got " + shown + ")";
  return "";
}

bool parse_number(const std::string& text, double& value, std::string& complaint) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size()) {
    complaint = "expected a number (got '" + text + "')";
    return false;
  }
  complaint.clear();
  return true;
}

}  // namespace caustics
