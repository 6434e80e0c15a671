// Linear RGB float images and their output: PNG (exposure, clamp, sRGB), and PFM and OpenEXR
// (linear HDR).
#pragma once

#include <string>
#include <vector>

#include "core/output_file.h"
#include "shared/prelude.h"

namespace caustics {

struct Image {
  uint width = 0;
  uint height = 0;
  std::vector<vec3> pixels;  // row-major, top row first, linear radiance

  Image() = default;
  Image(uint w, uint h) : width(w), height(h), pixels(size_t(w) * h, vec3(0.0f)) {}
  vec3& at(uint x, uint y) { return pixels[size_t(y) * width + x]; }
  const vec3& at(uint x, uint y) const { return pixels[size_t(y) * width + x]; }
};

// Linear value to an 8-bit sRGB code after multiplying by exposure.
unsigned char tonemap_srgb8(float linear, float exposure);

// Encodes by extension into out (core/output_file.h: a temporary, checked, renamed by the
// caller's commit): .png tone mapped by exposure, .pfm linear float, .exr linear float (ZIP). RuntimeError on failure.
void write_image(const Image& image, OutputFile& out, float exposure);
// The same for one file: created, written and renamed into place, or not left at all.
void write_image(const Image& image, const std::string& path, float exposure);
bool is_supported_image_path(const std::string& path);  // .png, .pfm or .exr
bool is_pfm_path(const std::string& path);
bool is_exr_path(const std::string& path);
bool is_hdr_path(const std::string& path);  // .pfm or .exr: linear radiance
// InputError "<what> '<path>': unsupported image type" unless .png, .pfm or .exr.
void check_image_path(const std::string& path, const std::string& what);
// Reads a linear image written as above (.pfm, or .exr with R, G and B channels): references
// to compare renders with. InputError naming the file where it cannot be read or is not such
// an image.
Image read_hdr_image(const std::string& path);
// Root-mean-square difference of a and b over pixels and channels (same sizes).
double rms_difference(const Image& a, const Image& b);
// The mean over pixels and channels (0 for an empty image).
double mean_radiance(const Image& image);

}  // namespace caustics
