#include "view/viewer.h"

#include "core/error.h"
#include "core/image.h"
#ifdef CAUSTICS_HAVE_INTEROP
#include "interop/handover.h"
#endif

namespace caustics::view {

void check_sort(uint gather, std::optional<gl::SortMethod> sort) {
  if (gather == GATHER_LEXICOGRAPHIC && sort == gl::SortMethod::counting) {
    throw InputError(
        "the counting sort builds the voxel map only; the lexicographic map needs "
        "--sort radix or bitonic");
  }
}

void check_opencl(const ViewSettings& settings) {
  if (!settings.opencl) return;
#ifndef CAUSTICS_HAVE_INTEROP
  throw InputError("--sort-engine opencl: this build has no GL-OpenCL handover");
#endif
  gl::check_external_build(settings.render.gather, settings.raster);
}

std::unique_ptr<gl::ExternalBuilder> Viewer::make_builder(const gl::Renderer& for_renderer,
                                                          const ViewSettings& settings) {
  if (!settings.opencl) return nullptr;
#ifdef CAUSTICS_HAVE_INTEROP
  const OpenClChoice& c = *settings.opencl;
  interop::BuilderOptions options;
  options.device = {c.platform, c.device};
  options.sort = cl::parse_sort_kind(c.sort);
  options.path = interop::parse_path(c.handover);
  options.sync = interop::parse_sync(c.sync);
  return interop::make_opencl_builder(for_renderer, options);
#else
  (void)for_renderer;
  throw InputError("--sort-engine opencl: this build has no GL-OpenCL handover");
#endif
}

std::string Viewer::engine_description() const {
  return builder_ ? builder_->describe() : std::string("GL engine");
}

namespace {

// The scene at `time`, with the light moved and the camera placed.
Scene posed_scene(const Scene& base, const BlobAnimation& animation, float time, vec3 light_offset,
                  const OrbitCamera& camera) {
  Scene scene = base;
  animation.apply(time, scene);
  for (Light& light : scene.lights) {
    light.position += light_offset;
    if (light.type == LIGHT_RECT) light.corner += light_offset;
  }
  scene.camera = camera.desc();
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

Viewer::Viewer(const ViewSettings& settings, uvec2 size)
    : base_(load(settings)),
      settings_(with_grid(settings, base_)),
      animation_(base_),
      camera_(base_.camera),
      size_(size) {
  check_sort(settings_.render.gather, settings_.sort);
  check_opencl(settings_);
  renderer_ = std::make_unique<gl::Renderer>(
      posed_scene(base_, animation_, time_, light_offset, camera_), sized(settings_.render, size_));
  builder_ = make_builder(*renderer_, settings_);
}

vec3 Viewer::light_position() const {
  return base_.lights.empty() ? vec3(0.0f) : base_.lights[0].position + light_offset;
}

void Viewer::apply(const ViewSettings& next) {
  check_sort(next.render.gather, next.sort);
  check_opencl(next);
  const bool new_scene = next.scene != settings_.scene;
  // Everything the change needs is made before anything is replaced, so that a failure (a
  // bad file, a grid over the limits) leaves the viewer as it was.
  Scene base = new_scene || next.photons != settings_.photons ? load(next) : base_;
  BlobAnimation animation(base);
  const OrbitCamera camera = new_scene ? OrbitCamera(base.camera) : camera_;
  const vec3 offset = new_scene ? vec3(0.0f) : light_offset;
  const Scene scene = posed_scene(base, animation, time_, offset, camera);
  const RenderSettings s = sized(next.render, size_);
  std::unique_ptr<gl::Renderer> renderer;
  if (!renderer_->accepts(scene, s)) renderer = std::make_unique<gl::Renderer>(scene, s);
  // A builder is sized by its renderer: a new renderer needs a new one, as a new choice does.
  const bool new_builder = renderer || next.opencl != settings_.opencl;
  std::unique_ptr<gl::ExternalBuilder> builder =
      new_builder ? make_builder(renderer ? *renderer : *renderer_, next) : nullptr;

  settings_ = with_grid(next, base);
  base_ = std::move(base);
  animation_ = std::move(animation);
  camera_ = camera;
  light_offset = offset;
  if (new_builder) builder_.reset();  // before the renderer it was made for
  if (renderer) {
    renderer_ = std::move(renderer);
    pass_times_.reset();
  }
  if (new_builder) builder_ = std::move(builder);
}

void Viewer::frame(float dt, uvec2 size, GLuint framebuffer) {
  if (!settings_.paused) time_ += dt * settings_.speed;
  size_ = size;
  renderer_->update(posed_scene(base_, animation_, time_, light_offset, camera_),
                    sized(settings_.render, size));
  gl::FrameOptions options;
  options.sort = settings_.sort.value_or(gl::default_sort(settings_.render.gather));
  options.raster = settings_.raster;
  options.external = builder_.get();
  renderer_->submit_frame(options);
  if (std::optional<gl::PassTimes> times = renderer_->poll_times()) {
    pass_times_ = times;
    ++timed_frames_;
  }
  display_.show(renderer_->image_texture(), size, settings_.render.exposure, framebuffer);
}

void Viewer::screenshot(const std::string& path) const {
  if (!is_supported_image_path(path))
    throw InputError("screenshot '" + path + "': unsupported image type (use .png or .pfm)");
  write_image(renderer_->read_image(), path, settings_.render.exposure);
}

}  // namespace caustics::view
