// A scene's arrays in GPU storage buffers, bound at the BINDING_* points of shared/types.h.
#pragma once

#include "core/scene.h"
#include "gl/objects.h"

namespace caustics::gl {

// The arrays of shared/types.h's CAUSTICS_SCENE_ARRAYS (each as is: the layouts are shared), and
// the per-frame uniform block.
class GpuScene {
 public:
  explicit GpuScene(const Scene& scene);

  void set_frame(const FrameParams& frame);  // glNamedBufferSubData: no synchronisation
  // Re-uploads the arrays of a scene with the same array lengths (moved blobs and lights); the
  // geometry's only where it changed. True where the vertices were uploaded again.
  bool update(const Scene& scene);
  // Binds the frame block and the scene's arrays (not the photon map or voxel array).
  void bind() const;
  const Buffer& frame_buffer() const { return frame_; }

 private:
  // A buffer per array, named as Scene's vector.
  struct Arrays {
#define CAUSTICS_ARRAY_BUFFER(type, member, Block, array, BINDING_NAME, binding, access) \
  Buffer member;
    CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_BUFFER)
#undef CAUSTICS_ARRAY_BUFFER
  };

  Buffer frame_;
  Arrays arrays_;
  uint64_t uploaded_version_ = 0;  // Scene::geometry_version of the geometry in the buffers
};

}  // namespace caustics::gl
