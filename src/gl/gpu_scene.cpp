#include "gl/gpu_scene.h"

#include "core/error.h"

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

namespace {
template <class T>
void upload_array(Buffer& buffer, const std::vector<T>& values) {
  if (values.empty()) return;
  CAUSTICS_CHECK_EQ(values.size() * sizeof(T), buffer.size());
  buffer.upload(values.data(), values.size() * sizeof(T));
}
}  // namespace

void GpuScene::update(const Scene& scene) {
  upload_array(shapes_, scene.shapes);
  upload_array(materials_, scene.materials);
  upload_array(blobs_, scene.blobs);
  upload_array(lights_, scene.lights);
}

void GpuScene::bind() const {
  frame_.bind_uniform(BINDING_FRAME);
  shapes_.bind_storage(BINDING_SHAPES);
  materials_.bind_storage(BINDING_MATERIALS);
  blobs_.bind_storage(BINDING_BLOBS);
  lights_.bind_storage(BINDING_LIGHTS);
}

}  // namespace caustics::gl
