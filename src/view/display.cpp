#include "view/display.h"

#include "core/error.h"
#include "gl/context.h"

namespace caustics::view {
namespace {
constexpr uint32_t kTile = 16;  // tonemap.comp's work group, per side
}  // namespace

Display::Display() : tonemap_("gl/shaders/tonemap.comp") {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  source_ = gl::Framebuffer(id);
}

void Display::show(GLuint image, uvec2 size, float exposure, GLuint framebuffer) {
  if (size != size_) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    ldr_ = gl::Texture(id);
    glTextureStorage2D(id, 1, GL_RGBA8, GLsizei(size.x), GLsizei(size.y));
    glNamedFramebufferTexture(source_.id(), GL_COLOR_ATTACHMENT0, id, 0);
    if (glCheckNamedFramebufferStatus(source_.id(), GL_READ_FRAMEBUFFER) !=
        GL_FRAMEBUFFER_COMPLETE) {
      throw RuntimeError("the display's rgba8 texture cannot be read as a framebuffer here");
    }
    size_ = size;
  }
  glBindImageTexture(0, image, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
  glBindImageTexture(1, ldr_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
  DispatchParams params{};
  params.exposure = exposure;
  tonemap_.dispatch(params, gl::group_count(size.x, kTile), gl::group_count(size.y, kTile));
  glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  // Row 0 of the image is the top; a framebuffer's is the bottom: the blit flips.
  const GLint w = GLint(size.x), h = GLint(size.y);
  glBlitNamedFramebuffer(source_.id(), framebuffer, 0, 0, w, h, 0, h, w, 0, GL_COLOR_BUFFER_BIT,
                         GL_NEAREST);
}

OffscreenTarget::OffscreenTarget(uvec2 size) {
  GLuint id = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &id);
  color = gl::Texture(id);
  glTextureStorage2D(id, 1, GL_RGBA8, GLsizei(size.x), GLsizei(size.y));
  glCreateFramebuffers(1, &id);
  framebuffer = gl::Framebuffer(id);
  glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, color.id(), 0);
}

}  // namespace caustics::view
