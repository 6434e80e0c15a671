// The display pass: the renderer's linear rgba32f image, tone mapped by a compute shader
// (gl/shaders/tonemap.comp) into an 8-bit sRGB texture, then copied into a framebuffer by a
// blit. No fragment shading is involved: on the data-centre GPUs we measure on, fragment
// shaders run far slower than compute (docs: shared/gpu/README.md), and the window must not
// add to the frame time.
#pragma once

#include "gl/kernel.h"
#include "gl/objects.h"
#include "shared/prelude.h"

namespace caustics::view {

class Display {
 public:
  Display();  // compiles the tone map; needs a current context

  // Tone maps `image` (size pixels, row 0 the top) with `exposure` and copies it into the
  // lower-left `size` pixels of `framebuffer` (0: the window's), flipped so that it stands
  // upright. Waits for nothing.
  void show(GLuint image, uvec2 size, float exposure, GLuint framebuffer);

  // The tone-mapped texture of the last show() (rgba8, row 0 the top), for tests.
  GLuint texture() const { return ldr_.id(); }

 private:
  gl::ComputeKernel tonemap_;
  gl::Texture ldr_;
  gl::Framebuffer source_;  // reads ldr_ for the blit
  uvec2 size_{0u};
};

// An rgba8 framebuffer standing in for a window's: where --headless runs and the tests draw.
struct OffscreenTarget {
  explicit OffscreenTarget(uvec2 size);
  gl::Texture color;
  gl::Framebuffer framebuffer;
};

}  // namespace caustics::view
