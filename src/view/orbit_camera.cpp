#include "view/orbit_camera.h"

#include <algorithm>
#include <cmath>

namespace caustics::view {
namespace {
constexpr float kMaxPitch = 1.55f;  // about 89 degrees
constexpr float kMinDistance = 1e-3f;
}  // namespace

OrbitCamera::OrbitCamera(const CameraDesc& desc)
    : target_(desc.target), fov_y_degrees_(desc.fov_y_degrees) {
  const vec3 offset = desc.position - desc.target;
  distance_ = std::max(length(offset), kMinDistance);
  pitch_ =
      std::clamp(std::asin(std::clamp(offset.y / distance_, -1.0f, 1.0f)), -kMaxPitch, kMaxPitch);
  yaw_ = std::atan2(offset.x, offset.z);
}

vec3 OrbitCamera::offset_direction() const {
  return vec3(std::cos(pitch_) * std::sin(yaw_), std::sin(pitch_),
              std::cos(pitch_) * std::cos(yaw_));
}

CameraDesc OrbitCamera::desc() const {
  CameraDesc d;
  d.position = target_ + distance_ * offset_direction();
  d.target = target_;
  d.up = vec3(0.0f, 1.0f, 0.0f);
  d.fov_y_degrees = fov_y_degrees_;
  return d;
}

void OrbitCamera::orbit(float yaw, float pitch) {
  yaw_ = std::remainder(yaw_ + yaw, 2.0f * 3.14159265f);
  pitch_ = std::clamp(pitch_ + pitch, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dx, float dy) {
  const vec3 back = offset_direction();
  const vec3 right = normalize(cross(vec3(0.0f, 1.0f, 0.0f), back));
  const vec3 up = cross(back, right);
  const float view_height =
      2.0f * distance_ * std::tan(0.5f * fov_y_degrees_ * 3.14159265f / 180.0f);
  target_ += view_height * (dx * right + dy * up);
}

void OrbitCamera::zoom(float factor) {
  if (factor > 0.0f) distance_ = std::max(distance_ / factor, kMinDistance);
}

}  // namespace caustics::view
