// What a scene file and the command line may ask for, checked once for both (docs/errors.md,
// "Limits"): the same value is refused with the same words whether it comes from a scene's
// "render" section or from an option. Each check returns the complaint, e.g. "must be > 0 (got
// nan)", or "" when the value is valid; the caller puts the place in front of it
// ("x.json:3: render.eps: ", "--eps: ").
#pragma once

#include <cstdint>
#include <string>

namespace caustics {

constexpr uint32_t MAX_IMAGE_SIDE = 16384u;     // pixels, either side of an image
constexpr uint32_t MAX_PHOTON_GRID_SIDE = 1u << 30;  // a light's photon grid, either side
constexpr float MAX_VOXEL_SIDE = 16.0f;  // RenderSettings::voxel_side, in units of eps

// A number stored as a float: within the float range (NaN is left to the checks below). `shown`
// is the value as the user wrote it.
std::string float_complaint(double value, const std::string& shown);
// float_complaint, then > 0, and not so small that it would be 0 as a float.
std::string positive_complaint(double value, const std::string& shown);
// float_complaint, then >= 0.
std::string non_negative_complaint(double value, const std::string& shown);
// A voxel side in units of eps: in [1, MAX_VOXEL_SIDE].
std::string voxel_side_complaint(double value, const std::string& shown);
// An integer in lo..hi.
std::string range_complaint(int64_t value, int64_t lo, int64_t hi, const std::string& shown);

// The text of a number option ("0.04", "1e-3"): the value, or a complaint (not a number, not
// all of the text).
bool parse_number(const std::string& text, double& value, std::string& complaint);

}  // namespace caustics
