// The GLFW side of the viewer: the library's lifetime, a window with a GL 4.5 core context, and
// the mouse and keyboard controls (controls_help() lists them; README.md's "Viewer" too).
#pragma once

#include <string>

#include "shared/prelude.h"

struct GLFWwindow;

namespace caustics::view {

class Viewer;
class Ui;

class Window {
 public:
  struct Options {
    uvec2 size{1280u, 720u};
    std::string title = "caustics";
    bool debug = false;  // a debug context (synchronous debug output)
    bool vsync = false;  // off: frames as fast as the GPU makes them
  };
  // Initialises GLFW, opens the window and makes its context current, with the GL entry points
  // loaded. Throws RuntimeError with GLFW's reason.
  explicit Window(const Options& options);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  // Handles the events that came (the callbacks run here); false once the window should close.
  bool poll_events();
  uvec2 framebuffer_size() const;
  void swap();

 private:
  GLFWwindow* window_ = nullptr;
};

// The viewer's mouse and keys: installs the window's input callbacks, which hand each event to
// ImGui first and act on it only where ImGui does not want it.
class Controls {
 public:
  Controls(Window& window, Viewer& viewer, Ui& ui);
  ~Controls();
  Controls(const Controls&) = delete;
  Controls& operator=(const Controls&) = delete;

  // Moves for the keys held down, over `dt` seconds.
  void update(float dt);

 private:
  static Controls& of(GLFWwindow* window);
  static void on_key(GLFWwindow* window, int key, int scancode, int action, int mods);
  static void on_char(GLFWwindow* window, unsigned codepoint);
  static void on_mouse_button(GLFWwindow* window, int button, int action, int mods);
  static void on_cursor(GLFWwindow* window, double x, double y);
  static void on_scroll(GLFWwindow* window, double dx, double dy);

  GLFWwindow* window_;
  Viewer& viewer_;
  Ui& ui_;
  double cursor_x_ = 0.0, cursor_y_ = 0.0;
};

const char* controls_help();

}  // namespace caustics::view
