// A scene's arrays in GPU storage buffers, bound at the BINDING_* points of shared/types.h.
#pragma once

#include "core/scene.h"
#include "gl/objects.h"

namespace caustics::gl {

// The scene's shapes, materials, blobs and lights (each array as is: the layouts are shared), and
// the per-frame uniform block.
class GpuScene {
 public:
  explicit GpuScene(const Scene& scene);

  void set_frame(const FrameParams& frame);  // glNamedBufferSubData: no synchronisation
  // Re-uploads the four arrays of a scene with the same array lengths (moved blobs and lights).
  void update(const Scene& scene);
  // Binds the frame block and the four scene arrays (not the photon map or voxel array).
  void bind() const;
  const Buffer& frame_buffer() const { return frame_; }

 private:
  Buffer frame_;
  Buffer shapes_;
  Buffer materials_;
  Buffer blobs_;
  Buffer lights_;
};

}  // namespace caustics::gl
