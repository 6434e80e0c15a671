#include "gl/gpu_scene.h"

namespace caustics::gl {

GpuScene::GpuScene(const Scene& scene)
    : frame_(sizeof(FrameParams)),
      shapes_(Buffer::from_vector(scene.shapes)),
      materials_(Buffer::from_vector(scene.materials)),
      blobs_(Buffer::from_vector(scene.blobs)),
      lights_(Buffer::from_vector(scene.lights)) {}

void GpuScene::set_frame(const FrameParams& frame) {
  frame_.upload(&frame, sizeof frame);
}

void GpuScene::bind() const {
  frame_.bind_uniform(BINDING_FRAME);
  shapes_.bind_storage(BINDING_SHAPES);
  materials_.bind_storage(BINDING_MATERIALS);
  blobs_.bind_storage(BINDING_BLOBS);
  lights_.bind_storage(BINDING_LIGHTS);
}

}  // namespace caustics::gl
