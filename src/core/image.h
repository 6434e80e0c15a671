// Linear RGB float images and their output: PNG (exposure, clamp, sRGB) and PFM (linear HDR).
#pragma once

#include <string>
#include <vector>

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

// Writes by extension: .png (tone mapped), .pfm (linear float). The file is written to a
// temporary name and renamed, so a failure leaves no partial output. Throws RuntimeError.
void write_image(const Image& image, const std::string& path, float exposure);
bool is_supported_image_path(const std::string& path);

}  // namespace caustics
