// A running sum of images on the GPU, for progressive passes (see FrameAccumulator).
#pragma once

#include "core/image.h"
#include "gl/kernel.h"
#include "gl/objects.h"
#include "shared/prelude.h"

namespace caustics::gl {

// A running sum of frames on the GPU (gl/shaders/accumulate.comp): the GL renderer's
// progressive passes without a readback (render/progressive.h), and the viewer's still view and
// temporal average. sum = keep * sum + image, with the weight the sum carries, so that a display
// shows sum / weight (its exposure divided by the weight).
class FrameAccumulator {
 public:
  FrameAccumulator();  // compiles the shader; needs a current context

  // Adds `image` (rgba32f, `size` pixels) after multiplying the sum by `keep` (0: starts
  // again, 1: a progressive pass, between: a decaying average). A new size starts again.
  void add(GLuint image, uvec2 size, float keep);
  GLuint texture() const { return sum_.id(); }
  double weight() const { return weight_; }
  // The mean, sum / weight (waits for the GPU).
  Image read() const;

 private:
  ComputeKernel accumulate_;
  Texture sum_;
  uvec2 size_{0u};
  double weight_ = 0.0;
};

}  // namespace caustics::gl
