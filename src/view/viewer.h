// The viewer's state and its frame, apart from any window: the scene as the command line or the
// panel chose it, the blobs' animation, the light's offset, the orbit camera, and the GL
// renderer that runs the four passes every frame, with the display pass that tone maps the
// image into a framebuffer. Nothing here waits for the GPU, except a screenshot.
//
// main.cpp runs it in a GLFW window (or, with --headless, in an offscreen framebuffer), ui.cpp
// draws the panel that edits its ViewSettings, window.cpp turns the mouse and keys into camera
// and light moves.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/scene.h"
#include "core/settings.h"
#include "gl/backend.h"
#include "view/animation.h"
#include "view/display.h"
#include "view/orbit_camera.h"

namespace caustics::view {

// Passes 2-3 by the OpenCL engine between the GL passes (--sort-engine opencl): the names are
// the CLI's (src/interop/handover.h).
struct OpenClChoice {
  std::string platform, device;  // --cl-platform, --cl-device ("" = the first GPU, else first)
  std::string sort = "counting";  // counting | radix | bitonic
  std::string handover = "auto";  // auto | gl_sharing | external_memory | staged
  std::string sync = "auto";      // auto | semaphores | finish
  bool operator==(const OpenClChoice&) const = default;
};

// Everything the panel can change; the command line sets the first values.
struct ViewSettings {
  std::string scene = "metaballs";     // built-in name or .json file
  uvec2 photons{0u};                   // photon grid of every light; 0 = the scene's (the viewer
                                       // then shows its first light's)
  RenderSettings render;               // eps, kernel, depth, gather, flags, seed, exposure, voxel
                                       // limit; the image size is the framebuffer's
  std::optional<gl::SortMethod> sort;  // empty: the gather's default (gl::default_sort)
  bool raster = false;                 // passes 1 and 4 as fragment shaders (--raster)
  std::optional<OpenClChoice> opencl;  // passes 2-3 by OpenCL; empty: by the GL engine
  bool paused = false;                 // the blobs' animation
  float speed = 1.0f;                  // animation seconds per second
};

// Throws InputError for a sort the gather cannot use (counting builds only the voxel map).
void check_sort(uint gather, std::optional<gl::SortMethod> sort);
// Throws InputError where the OpenCL engine cannot take passes 2-3 (it builds the voxel map, and
// --raster is the paper's all-GLSL frame), or this build has no GL-OpenCL handover.
void check_opencl(const ViewSettings& settings);

class Viewer {
 public:
  // Loads the scene and makes the renderer in the current GL context, sized `size`. Throws
  // InputError as `caustics render` would for the same options.
  Viewer(const ViewSettings& settings, uvec2 size);

  // Changes to the settings (the panel's). What needs a new scene or renderer is made first,
  // so a change that fails (a grid over the limits, a bad file) leaves the viewer as it was;
  // then InputError says why.
  void apply(const ViewSettings& settings);
  const ViewSettings& settings() const { return settings_; }

  // One frame: advances the animation by `dt` seconds (times the speed, unless paused), moves
  // the scene, issues the four passes, and shows the image in `framebuffer` (0: the window's)
  // at `size`, a new size reallocating the image. Returns at once.
  void frame(float dt, uvec2 size, GLuint framebuffer);

  // Writes the last frame's image as `caustics render` writes it (.png tone mapped with the
  // exposure, .pfm linear). Waits for that frame. Throws InputError for another extension.
  void screenshot(const std::string& path) const;

  OrbitCamera& camera() { return camera_; }
  void reset_camera() { camera_ = OrbitCamera(base_.camera); }
  // Added to the lights' positions (for the aimed light, its aim stays: the photons still go
  // through the blobs).
  vec3 light_offset{0.0f};
  vec3 light_position() const;  // of the first light, moved

  float time() const { return time_; }
  void set_time(float t) { time_ = t; }
  // GPU times of the latest frame whose passes have completed (a frame or two behind).
  const std::optional<gl::PassTimes>& pass_times() const { return pass_times_; }
  // Frames the GPU times have arrived for, since the start.
  uint64_t timed_frames() const { return timed_frames_; }
  uint32_t photons_emitted() const { return emitted_photon_count(base_); }
  const gl::DeviceInfo& device() const { return renderer_->device(); }
  // Who runs passes 2-3: "GL engine", or the OpenCL builder's description (device, path).
  std::string engine_description() const;

 private:
  // The scene of `settings` at rest, with its grid and frozen bounds.
  static Scene load(const ViewSettings& settings);
  // The photon grid the settings show: the first light's where they left it to the scene.
  static ViewSettings with_grid(ViewSettings settings, const Scene& scene);

  Scene base_;  // blobs at rest, lights unmoved
  ViewSettings settings_;
  BlobAnimation animation_;
  OrbitCamera camera_;
  uvec2 size_;
  float time_ = 0.0f;
  // The OpenCL half of the frame, sized by the renderer (`for_renderer`); null without one.
  static std::unique_ptr<gl::ExternalBuilder> make_builder(const gl::Renderer& for_renderer,
                                                           const ViewSettings& settings);
  std::unique_ptr<gl::Renderer> renderer_;
  std::unique_ptr<gl::ExternalBuilder> builder_;  // passes 2-3 where settings_.opencl says so
  Display display_;
  std::optional<gl::PassTimes> pass_times_;
  uint64_t timed_frames_ = 0;
};

}  // namespace caustics::view
