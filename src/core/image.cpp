#include "core/image.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "shared/color.h"

// stb is a third-party header: compile its implementation without our warnings.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wshadow"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace caustics {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
      return false;
  return true;
}

void write_png(const Image& image, const std::string& path, float exposure) {
  std::vector<unsigned char> bytes(size_t(image.width) * image.height * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) bytes[i * 3 + c] = tonemap_srgb8(image.pixels[i][c], exposure);
  if (!stbi_write_png(path.c_str(), int(image.width), int(image.height), 3, bytes.data(),
                      int(image.width) * 3))
    throw RuntimeError("cannot write '" + path + "': " + std::strerror(errno));
}

// Portable float map: "PF", size, scale (negative = little-endian), rows bottom to top.
void write_pfm(const Image& image, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw RuntimeError("cannot write '" + path + "': " + std::strerror(errno));
  std::fprintf(f, "PF\n%u %u\n-1.0\n", image.width, image.height);
  bool ok = true;
  for (uint y = image.height; y-- > 0;)
    ok = ok && std::fwrite(&image.at(0, y), sizeof(vec3), image.width, f) == image.width;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw RuntimeError("cannot write '" + path + "': " + std::strerror(errno));
}

}  // namespace

unsigned char tonemap_srgb8(float linear, float exposure) {
  return static_cast<unsigned char>(std::lround(srgb_encode(linear, exposure) * 255.0f));
}

bool is_supported_image_path(const std::string& path) {
  return ends_with(path, ".png") || ends_with(path, ".pfm");
}

void write_image(const Image& image, const std::string& path, float exposure) {
  if (!is_supported_image_path(path))
    throw InputError("output '" + path + "': unsupported image type (use .png or .pfm)");
  // Write beside the target and rename, so that a failure never leaves a partial file.
  std::string tmp = path + ".partial";
  try {
    if (ends_with(path, ".png")) {
      write_png(image, tmp, exposure);
    } else {
      write_pfm(image, tmp);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RuntimeError("cannot write '" + path + "': " + ec.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

}  // namespace caustics
