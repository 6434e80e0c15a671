// The viewer's state and its frame, apart from any window: the scene as the command line or the
// panel chose it, the blobs' animation, the light's offset, the orbit camera, and the GL
// renderer (render/renderer.h: any backend that can present, GL today) that runs the four passes
// every frame, with the display pass that tone maps the image into a framebuffer. Nothing here
// waits for the GPU, except a screenshot.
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
#include "gl/accumulator.h"
#include "render/renderer.h"
#include "view/animation.h"
#include "view/display.h"
#include "view/orbit_camera.h"

namespace caustics::view {

// Everything the panel can change; the command line sets the first values.
struct ViewSettings {
  std::string scene = "metaballs";     // built-in name or .json file
  uvec2 photons{0u};                   // photon grid of every light; 0 = the scene's (the viewer
                                       // then shows its first light's)
  RenderSettings render;               // eps, kernel, depth, gather, flags, seed, exposure, voxel
                                       // limit; the image size is the framebuffer's
  PipelineOptions pipeline;            // sort, raster, the OpenCL engine and its handover
  bool paused = false;                 // the blobs' animation
  float speed = 1.0f;                  // animation seconds per second
  // While nothing changes from one frame to the next, each frame is a progressive pass
  // (render/progressive.h) and the window shows the passes' mean; any change starts again.
  bool accumulate = true;
  // While the view moves: each frame's photons jittered anew and the image a decaying average
  // of about this many frames (a steadier caustic, trailing the motion); 0 or 1: off.
  uint32_t temporal_frames = 0;
  bool operator==(const ViewSettings&) const = default;
};

// SettingError ("backend") where `device` cannot present: the viewer draws each frame's image
// where it was rendered, as a GL texture.
void check_presents(const Device& device);

class Viewer {
 public:
  // Loads the scene and makes the renderer on `device` (GL: in the current context), sized
  // `size`. Throws InputError as `caustics render` would for the same options, and where the
  // device cannot present (check_presents).
  Viewer(const ViewSettings& settings, uvec2 size, Device& device);

  // Changes to the settings (the panel's). What needs a new scene or renderer is made first,
  // so a change that fails (a grid over the limits, a bad file) leaves the viewer as it was;
  // then InputError says why.
  void apply(const ViewSettings& settings);
  const ViewSettings& settings() const { return settings_; }

  // One frame: advances the animation by `dt` seconds (times the speed, unless paused), moves
  // the scene, issues the four passes, and shows the image in `framebuffer` (0: the window's)
  // at `size`, a new size reallocating the image. Returns at once.
  void frame(float dt, uvec2 size, GLuint framebuffer);

  // Writes the image shown (the passes' mean, while accumulating) as `caustics render` writes it
  // (.png tone mapped with the exposure, .pfm or .exr linear). Waits for that frame. Throws
  // InputError for another extension.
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
  const std::optional<PassTimes>& pass_times() const { return pass_times_; }
  // Frames the GPU times have arrived for, since the start.
  uint64_t timed_frames() const { return timed_frames_; }
  // Progressive passes in the image shown: 0 while the view moves.
  uint32_t passes() const { return passes_; }
  // The image shown (the passes' mean, or the temporal average), read back.
  Image shown_image() const { return accumulator_.read(); }
  uint32_t photons_emitted() const { return emitted_photon_count(base_); }
  const Device& device() const { return device_; }
  // Who runs passes 2-3: "GL engine", or the OpenCL engine's description (device, path).
  std::string engine_description() const;

 private:
  // The scene of `settings` at rest, with its grid and frozen bounds.
  static Scene load(const ViewSettings& settings);
  // The photon grid the settings show: the first light's where they left it to the scene.
  static ViewSettings with_grid(ViewSettings settings, const Scene& scene);

  Device& device_;
  Scene base_;  // blobs at rest, lights unmoved
  Scene posed_;  // base_ as the last frame showed it (moved blobs, lights, camera)
  ViewSettings settings_;
  BlobAnimation animation_;
  OrbitCamera camera_;
  uvec2 size_;
  float time_ = 0.0f;
  std::unique_ptr<Renderer> renderer_;
  Display display_;
  gl::FrameAccumulator accumulator_;
  // What the last frame showed: the next frame is a further pass where it shows the same.
  struct View {
    ViewSettings settings;
    float time;
    vec3 light_offset;
    CameraDesc camera;
    uvec2 size;
    bool operator==(const View&) const = default;
  };
  std::optional<View> last_view_;
  uint32_t passes_ = 0;
  uint32_t moving_frames_ = 0;
  std::optional<PassTimes> pass_times_;
  uint64_t timed_frames_ = 0;
};

}  // namespace caustics::view
