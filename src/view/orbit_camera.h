// The viewer's camera: it orbits a target point, pans it, and zooms towards it. The state is
// the target, the distance and two angles, so orbiting never rolls the camera and zooming never
// passes through the target; desc() turns it back into the scene's CameraDesc for the renderer.
#pragma once

#include "core/scene.h"

namespace caustics::view {

class OrbitCamera {
 public:
  // The same view as `desc` (whose up is taken to be +y, as in every scene here).
  explicit OrbitCamera(const CameraDesc& desc);
  CameraDesc desc() const;

  // Turns the camera around the target: yaw about +y, pitch up and down (radians); the pitch
  // stops short of the poles, where the view direction would be parallel to up.
  void orbit(float yaw, float pitch);
  // Moves the target (and the camera with it) across the view by (dx, dy) times the height of
  // the view at the target: a drag over the whole window height pans by what it shows.
  void pan(float dx, float dy);
  // Divides the distance to the target by `factor` (> 1 moves in).
  void zoom(float factor);

  vec3 target() const { return target_; }
  float distance() const { return distance_; }
  float fov_y_degrees() const { return fov_y_degrees_; }
  void set_fov_y_degrees(float fov) { fov_y_degrees_ = fov; }

 private:
  vec3 offset_direction() const;  // unit vector from the target to the camera

  vec3 target_;
  float distance_;
  float yaw_;    // of the offset direction about +y, from +z towards +x
  float pitch_;  // of the offset direction above the horizontal
  float fov_y_degrees_;
};

}  // namespace caustics::view
