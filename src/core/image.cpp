#include "core/image.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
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
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#define TINYEXR_IMPLEMENTATION
#define TINYEXR_USE_MINIZ 0
#define TINYEXR_USE_OPENMP 0
#include <zlib.h>
#include <tinyexr.h>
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

void write_png(const Image& image, OutputFile& out, float exposure) {
  std::vector<unsigned char> bytes(size_t(image.width) * image.height * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) bytes[i * 3 + c] = tonemap_srgb8(image.pixels[i][c], exposure);
  // stb encodes in memory and hands the bytes over; out checks every write.
  auto sink = [](void* context, void* data, int size) {
    static_cast<OutputFile*>(context)->write(data, size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &out, int(image.width), int(image.height), 3, bytes.data(),
                              int(image.width) * 3))
    throw RuntimeError("cannot encode '" + out.path() + "' as PNG");
}

// Portable float map: "PF", size, scale (negative = little-endian), rows bottom to top.
void write_pfm(const Image& image, OutputFile& out) {
  out.write("PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n");
  for (uint y = image.height; y-- > 0;) out.write(&image.at(0, y), sizeof(vec3) * image.width);
}

// OpenEXR: linear 32-bit float RGB, as rendered (the PFM's numbers, which tests and references
// compare), ZIP-compressed scanlines, by tinyexr.
void write_exr(const Image& image, OutputFile& out) {
  const size_t n = image.pixels.size();
  std::vector<float> planes[3];
  for (int c = 0; c < 3; ++c) {
    planes[c].resize(n);
    for (size_t i = 0; i < n; ++i) planes[c][i] = image.pixels[i][c];
  }
  EXRHeader header;
  InitEXRHeader(&header);
  EXRImage exr;
  InitEXRImage(&exr);
  // Channels in the alphabetical order readers expect: B, G, R.
  float* channels[3] = {planes[2].data(), planes[1].data(), planes[0].data()};
  exr.images = reinterpret_cast<unsigned char**>(channels);
  exr.num_channels = 3;
  exr.width = int(image.width);
  exr.height = int(image.height);
  EXRChannelInfo info[3] = {};
  const char* names[3] = {"B", "G", "R"};
  int pixel_types[3], requested[3];
  for (int c = 0; c < 3; ++c) {
    std::strncpy(info[c].name, names[c], sizeof(info[c].name) - 1);
    pixel_types[c] = TINYEXR_PIXELTYPE_FLOAT;
    requested[c] = TINYEXR_PIXELTYPE_FLOAT;
  }
  header.num_channels = 3;
  header.channels = info;
  header.pixel_types = pixel_types;
  header.requested_pixel_types = requested;
  header.compression_type = TINYEXR_COMPRESSIONTYPE_ZIP;
  unsigned char* memory = nullptr;
  const char* err = nullptr;
  const size_t size = SaveEXRImageToMemory(&exr, &header, &memory, &err);
  if (size == 0 || !memory) {
    std::string why = err ? err : "unknown error";
    if (err) FreeEXRErrorMessage(err);
    throw RuntimeError("cannot encode '" + out.path() + "' as OpenEXR: " + one_line(why));
  }
  try {
    out.write(memory, size);
  } catch (...) {
    std::free(memory);
    throw;
  }
  std::free(memory);
}

}  // namespace

unsigned char tonemap_srgb8(float linear, float exposure) {
  return static_cast<unsigned char>(std::lround(srgb_encode(linear, exposure) * 255.0f));
}

bool is_supported_image_path(const std::string& path) {
  return ends_with(path, ".png") || is_hdr_path(path);
}

bool is_pfm_path(const std::string& path) { return ends_with(path, ".pfm"); }
bool is_exr_path(const std::string& path) { return ends_with(path, ".exr"); }
bool is_hdr_path(const std::string& path) { return is_pfm_path(path) || is_exr_path(path); }

void check_image_path(const std::string& path, const std::string& what) {
  if (!is_supported_image_path(path))
    throw InputError(what + " '" + path + "': unsupported image type (use .png, .pfm or .exr)");
}

namespace {
Image read_pfm(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError("'" + path + "': " + std::strerror(errno));
  char magic[3] = {};
  unsigned w = 0, h = 0;
  float scale = 0.0f;
  const bool header = std::fscanf(f, "%2s %u %u %f", magic, &w, &h, &scale) == 4 &&
                      std::fgetc(f) != EOF && std::string(magic) == "PF" && scale < 0.0f &&
                      w > 0 && h > 0 && uint64_t(w) * h < (uint64_t(1) << 28);
  if (!header) {
    std::fclose(f);
    throw InputError("'" + path + "': not a little-endian RGB PFM");
  }
  Image image(w, h);
  for (uint y = h; y-- > 0;) {
    if (std::fread(&image.at(0, y), sizeof(vec3), w, f) != w) {
      std::fclose(f);
      throw InputError("'" + path + "': the PFM ends before its " + std::to_string(h) + " rows");
    }
  }
  std::fclose(f);
  return image;
}

Image read_exr(const std::string& path) {
  float* rgba = nullptr;
  int w = 0, h = 0;
  const char* err = nullptr;
  if (LoadEXR(&rgba, &w, &h, path.c_str(), &err) != TINYEXR_SUCCESS) {
    std::string why = err ? err : "unknown error";
    if (err) FreeEXRErrorMessage(err);
    throw InputError("'" + path + "': " + one_line(why));
  }
  Image image(static_cast<uint>(w), static_cast<uint>(h));
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = vec3(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]);
  std::free(rgba);
  return image;
}
}  // namespace

Image read_hdr_image(const std::string& path) {
  if (is_pfm_path(path)) return read_pfm(path);
  if (is_exr_path(path)) return read_exr(path);
  throw InputError("'" + path + "': a reference image is linear radiance: use .pfm or .exr");
}

double rms_difference(const Image& a, const Image& b) {
  CAUSTICS_CHECK(a.width == b.width && a.height == b.height);
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
      sum += d * d;
    }
  }
  return a.pixels.empty() ? 0.0 : std::sqrt(sum / (3.0 * double(a.pixels.size())));
}

double mean_radiance(const Image& image) {
  double sum = 0.0;
  for (const vec3& p : image.pixels) sum += double(p.x) + double(p.y) + double(p.z);
  return image.pixels.empty() ? 0.0 : sum / (3.0 * double(image.pixels.size()));
}

void write_image(const Image& image, OutputFile& out, float exposure) {
  check_image_path(out.path(), "output");
  if (is_pfm_path(out.path())) {
    write_pfm(image, out);
  } else if (is_exr_path(out.path())) {
    write_exr(image, out);
  } else {
    write_png(image, out, exposure);
  }
}

void write_image(const Image& image, const std::string& path, float exposure) {
  check_image_path(path, "output");
  OutputFile out(path);
  write_image(image, out, exposure);
  out.commit();
}

}  // namespace caustics
