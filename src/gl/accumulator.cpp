#include "gl/accumulator.h"

#include <vector>

#include "gl/context.h"

namespace caustics::gl {
namespace {
constexpr uint32_t kTile = 16;  // accumulate.comp's work group, per side
}  // namespace

FrameAccumulator::FrameAccumulator() : accumulate_("gl/shaders/accumulate.comp") {}

void FrameAccumulator::add(GLuint image, uvec2 size, float keep) {
  if (size != size_) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    sum_ = Texture(id);
    glTextureStorage2D(id, 1, GL_RGBA32F, GLsizei(size.x), GLsizei(size.y));
    size_ = size;
    keep = 0.0f;
  }
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  glBindImageTexture(0, image, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
  glBindImageTexture(1, sum_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
  DispatchParams params{};
  params.keep = keep;
  accumulate_.dispatch(params, group_count(size.x, kTile), group_count(size.y, kTile));
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                  GL_TEXTURE_UPDATE_BARRIER_BIT);
  weight_ = double(keep) * weight_ + 1.0;
}

Image FrameAccumulator::read() const {
  Image image(size_.x, size_.y);
  if (size_.x == 0) return image;
  std::vector<vec4> rgba(size_t(size_.x) * size_.y);
  glGetTextureImage(sum_.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(rgba.size() * sizeof(vec4)),
                    rgba.data());
  const float scale = float(1.0 / weight_);
  for (size_t i = 0; i < rgba.size(); ++i) image.pixels[i] = vec3(rgba[i]) * scale;
  return image;
}

}  // namespace caustics::gl
