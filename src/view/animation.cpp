#include "view/animation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace caustics::view {
namespace {

// Angular frequencies (rad/s) per axis and the phase step between blobs: ratios far from
// simple fractions, so that the blobs' paths do not repeat in step with each other.
constexpr vec3 kFrequency{0.61f, 0.47f, 0.53f};
constexpr vec3 kFrequencyStep{0.137f, 0.091f, 0.113f};
constexpr float kPhaseStep = 2.39996f;  // the golden angle

// How far a blob wanders, per axis, in units of its radius: enough to part it from its
// neighbours (the default scene's blobs are about one radius apart) and merge it again, less
// upwards and downwards so that the blobs stay off the floor.
constexpr vec3 kReach{0.55f, 0.2f, 0.55f};

}  // namespace

BlobAnimation::BlobAnimation(const Scene& scene) {
  for (const Blob& blob : scene.blobs) {
    rest_.push_back(blob.center);
    const vec3 a = kReach * blob.radius;
    amplitude_.push_back(a);
    reach_ = std::max(reach_, length(a));
  }
}

void BlobAnimation::apply(float time, Scene& scene) const {
  CAUSTICS_CHECK_EQ(scene.blobs.size(), rest_.size());
  if (rest_.empty()) return;  // nothing moves: no refit of the scene's hierarchy
  for (size_t i = 0; i < rest_.size(); ++i) {
    const float k = float(i);
    const vec3 w = kFrequency + k * kFrequencyStep;
    const vec3 phase = k * kPhaseStep * vec3(1.0f, 2.0f, 3.0f);
    const vec3 s(std::sin(w.x * time + phase.x) - std::sin(phase.x),
                 std::sin(w.y * time + phase.y) - std::sin(phase.y),
                 std::sin(w.z * time + phase.z) - std::sin(phase.z));
    // s / 2 lies in [-1, 1] and is 0 at time 0.
    scene.blobs[i].center = rest_[i] + 0.5f * amplitude_[i] * s;
  }
  blobs_moved(scene);
}

void freeze_bounds(Scene& scene, float margin) {
  if (scene.has_bounds) return;
  scene.bounds_min -= vec3(margin);
  scene.bounds_max += vec3(margin);
  scene.has_bounds = true;
}

}  // namespace caustics::view
