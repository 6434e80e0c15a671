// The Dear ImGui layer: a panel with every option of the command line (applied live through
// Viewer::apply) and the animation, light and camera, and an overlay with the frame rate and
// each pass's GPU time. Rendered by ImGui's OpenGL 3 backend over the displayed image; with a
// GLFW window its GLFW backend feeds it the mouse and keys, without one (--headless) the frame
// only gets a display size and a time step.
#pragma once

#include <string>

#include "view/viewer.h"

struct GLFWwindow;

namespace caustics::view {

// What the main loop measures, for the overlay.
struct FrameStats {
  double frame_ms = 0.0;  // wall time between frames, smoothed
};

class Ui {
 public:
  explicit Ui(GLFWwindow* window);  // null: no window (--headless)
  ~Ui();
  Ui(const Ui&) = delete;
  Ui& operator=(const Ui&) = delete;

  // Builds and draws this frame's panel and overlay into the bound framebuffer of `size`.
  void frame(Viewer& viewer, const FrameStats& stats, float dt, uvec2 size);

  // Whether ImGui uses the mouse or the keyboard now (the camera controls then keep still).
  bool wants_mouse() const;
  bool wants_keyboard() const;

  bool panel_visible = true;
  // A line shown in the overlay for a few seconds (a screenshot saved, an error).
  void notify(const std::string& message);
  // Saves the last frame to the first free caustics-NNN.png in the working folder, and says so.
  void save_screenshot(const Viewer& viewer);

 private:
  void panel(Viewer& viewer);
  void overlay(const Viewer& viewer, const FrameStats& stats) const;

  bool has_window_;
  ViewSettings edit_;  // the panel's copy, kept while a widget is being dragged
  std::string scene_file_;
  std::string message_;
  float message_age_ = 0.0f;
};

}  // namespace caustics::view
