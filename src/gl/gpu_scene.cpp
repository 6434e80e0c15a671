#include "gl/gpu_scene.h"

#include "core/error.h"

namespace caustics::gl {

// Each array's buffer, filled from the scene (CAUSTICS_SCENE_ARRAYS: one initialiser each, in
// the order Arrays declares them).
#define CAUSTICS_ARRAY_FROM_SCENE(type, member, Block, array, BINDING_NAME, binding, access) \
  Buffer::from_vector(scene.member),

GpuScene::GpuScene(const Scene& scene)
    : frame_(sizeof(FrameParams)),
      arrays_{CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_FROM_SCENE)},
      uploaded_version_(scene.geometry_version) {}

#undef CAUSTICS_ARRAY_FROM_SCENE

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

bool GpuScene::update(const Scene& scene) {
#define CAUSTICS_ARRAY_UPLOAD(type, member, Block, array, BINDING_NAME, binding, access) \
  upload_array(arrays_.member, scene.member);
  CAUSTICS_SHAPE_ARRAYS(CAUSTICS_ARRAY_UPLOAD)
  // The geometry (a million triangles: tens of MiB) only where it is another: a new hierarchy,
  // moved vertices, refitted boxes (moved blobs), another scene (versions are process-wide).
  const bool geometry = scene.geometry_version != uploaded_version_;
  if (geometry) {
    CAUSTICS_GEOMETRY_ARRAYS(CAUSTICS_ARRAY_UPLOAD)
  }
#undef CAUSTICS_ARRAY_UPLOAD
  uploaded_version_ = scene.geometry_version;
  return geometry;
}

void GpuScene::bind() const {
  frame_.bind_uniform(BINDING_FRAME);
#define CAUSTICS_ARRAY_BIND(type, member, Block, array, BINDING_NAME, binding, access) \
  arrays_.member.bind_storage(BINDING_NAME);
  CAUSTICS_SCENE_ARRAYS(CAUSTICS_ARRAY_BIND)
#undef CAUSTICS_ARRAY_BIND
}

}  // namespace caustics::gl
