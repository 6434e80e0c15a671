// The metaballs' drift, as in the paper's demo: every blob circles its rest position on its own
// slow Lissajous curve, so the blobs part and merge again while the photon map is rebuilt every
// frame. Time is in seconds of animation (the viewer scales it by its speed and stops it when
// paused), so one time gives one scene: a screenshot after N fixed steps is reproducible.
#pragma once

#include <vector>

#include "core/scene.h"

namespace caustics::view {

class BlobAnimation {
 public:
  // The scene's blobs are the rest positions.
  explicit BlobAnimation(const Scene& scene);

  // Moves the blobs of `scene` (the same scene, or a copy) to their places at `time` and
  // re-finalises it (the metaballs' bounding boxes follow). Time 0 is the rest position.
  void apply(float time, Scene& scene) const;

  // How far any blob moves from its rest position, at most.
  float reach() const { return reach_; }

 private:
  std::vector<vec3> rest_;
  std::vector<vec3> amplitude_;  // per blob and axis
  float reach_ = 0.0f;
};

// Fixes the scene's bounds (and so the voxel grid) where the file gave none, grown by `margin`,
// so that moving blobs keep one grid and the renderer need not be re-created each frame.
void freeze_bounds(Scene& scene, float margin);

}  // namespace caustics::view
