#include "view/viewer.h"

#include "core/error.h"
#include "core/image.h"
#include "render/progressive.h"

namespace caustics::view {

void check_presents(const Device& device) {
  if (!device.can_present())
    throw SettingError("backend", std::string(name_of(device.backend())) +
                                      " cannot present: the viewer draws each frame's image as "
                                      "a GL texture where it was rendered, and this backend "
                                      "renders into host memory; use the GL backend (or auto)");
}

std::string Viewer::engine_description() const {
  return settings_.pipeline.sort_engine == SortEngine::native ? std::string("GL engine")
                                                              : renderer_->sort_description();
}

namespace {

// The scene at `time`, with the light moved and the camera placed.
// `posed` (a copy of `base`) with the blobs where the animation has them at `time`, the lights
// moved by `light_offset` and the camera's view. In place, copying only the small arrays: a
// scene of a million triangles is not copied each frame.
void pose(Scene& posed, const Scene& base, const BlobAnimation& animation, float time,
          vec3 light_offset, const OrbitCamera& camera) {
  posed.blobs = base.blobs;
  posed.lights = base.lights;
  animation.apply(time, posed);
  for (Light& light : posed.lights) {
    light.position += light_offset;
    if (light.type == LIGHT_RECT) light.corner += light_offset;
  }
  posed.camera = camera.desc();
}

Scene posed_scene(const Scene& base, const BlobAnimation& animation, float time, vec3 light_offset,
                  const OrbitCamera& camera) {
  Scene scene = base;
  pose(scene, base, animation, time, light_offset, camera);
  return scene;
}

RenderSettings sized(RenderSettings s, uvec2 size) {
  s.image_width = size.x;
  s.image_height = size.y;
  return s;
}

}  // namespace

Scene Viewer::load(const ViewSettings& settings) {
  Scene scene = load_scene(settings.scene);
  if (settings.photons.x > 0) set_photon_grid(scene, settings.photons.x, settings.photons.y);
  freeze_bounds(scene, BlobAnimation(scene).reach());
  return scene;
}

ViewSettings Viewer::with_grid(ViewSettings settings, const Scene& scene) {
  if (settings.photons.x == 0 && !scene.lights.empty())
    settings.photons = uvec2(scene.lights[0].grid_x, scene.lights[0].grid_y);
  return settings;
}

Viewer::Viewer(const ViewSettings& settings, uvec2 size, Device& device)
    : device_(device),
      base_(load(settings)),
      settings_(with_grid(settings, base_)),
      animation_(base_),
      camera_(base_.camera),
      size_(size) {
  check_presents(device_);
  time_ = settings_.render.time;  // --time: where the animation starts
  posed_ = posed_scene(base_, animation_, time_, light_offset, camera_);
  renderer_ = device_.make_renderer(posed_, sized(settings_.render, size_), settings_.pipeline);
}

vec3 Viewer::light_position() const {
  return base_.lights.empty() ? vec3(0.0f) : base_.lights[0].position + light_offset;
}

void Viewer::apply(const ViewSettings& next) {
  device_.check(next.render, next.pipeline);
  const bool new_scene = next.scene != settings_.scene;
  // Everything the change needs is made before anything is replaced, so that a failure (a
  // bad file, a grid over the limits) leaves the viewer as it was.
  Scene base = new_scene || next.photons != settings_.photons ? load(next) : base_;
  BlobAnimation animation(base);
  const OrbitCamera camera = new_scene ? OrbitCamera(base.camera) : camera_;
  const vec3 offset = new_scene ? vec3(0.0f) : light_offset;
  const Scene scene = posed_scene(base, animation, time_, offset, camera);
  const RenderSettings s = sized(next.render, size_);
  std::unique_ptr<Renderer> renderer;
  if (!renderer_->accepts(scene, s, next.pipeline)) {
    renderer = device_.make_renderer(scene, s, next.pipeline);
  } else {
    renderer_->update(scene, s, next.pipeline);  // a new OpenCL engine, where asked for
  }

  settings_ = with_grid(next, base);
  posed_ = scene;
  base_ = std::move(base);
  animation_ = std::move(animation);
  camera_ = camera;
  light_offset = offset;
  if (renderer) {
    renderer_ = std::move(renderer);
    pass_times_.reset();
  }
}

void Viewer::frame(float dt, uvec2 size, GLuint framebuffer) {
  if (!settings_.paused) time_ += dt * settings_.speed;
  size_ = size;
  const RenderSettings s = sized(settings_.render, size);
  const View view{settings_, time_, light_offset, camera_.desc(), size};
  const bool still = last_view_ && *last_view_ == view;
  last_view_ = view;
  // A still view: pass k of the progressive schedule (the first after a move starts the sum
  // again). The bounds grid cannot follow a shrinking radius: its passes keep theirs.
  const float alpha = s.gather == GATHER_VOXEL && s.grid == GRID_BOUNDS ? 1.0f : DEFAULT_PPM_ALPHA;
  RenderSettings pass = s;
  float keep = 0.0f;
  if (still && settings_.accumulate) {
    pass = pass_settings(s, passes_, alpha);
    keep = passes_ > 0 ? 1.0f : 0.0f;
    ++passes_;
    moving_frames_ = 0;
  } else {
    passes_ = 0;
    if (settings_.temporal_frames > 1) {
      // A new photon set each frame (the radius and the pixel's centre kept), averaged.
      // The average starts with the first moving frame: what stood still is not carried on.
      pass = pass_settings(s, ++moving_frames_, 1.0f);
      pass.pixel_offset = vec2(0.0f);
      if (moving_frames_ > 1) keep = 1.0f - 1.0f / float(settings_.temporal_frames);
    }
  }
  pass.time = time_;  // water moves with the viewer's clock
  pose(posed_, base_, animation_, time_, light_offset, camera_);
  renderer_->update(posed_, pass, settings_.pipeline);
  renderer_->submit_frame();
  if (std::optional<PassTimes> times = renderer_->poll_times()) {
    pass_times_ = times;
    ++timed_frames_;
  }
  accumulator_.add(renderer_->gl_image_texture(), size, keep);
  display_.show(accumulator_.texture(), size,
                float(double(settings_.render.exposure) / accumulator_.weight()), framebuffer);
}

void Viewer::screenshot(const std::string& path) const {
  check_image_path(path, "screenshot");
  write_image(accumulator_.read(), path, settings_.render.exposure);
}

}  // namespace caustics::view
