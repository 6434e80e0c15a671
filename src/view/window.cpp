#include "view/window.h"

#define GLFW_INCLUDE_NONE  // the GL declarations are glad's
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include <cmath>

#include "core/error.h"
#include "gl/context.h"
#include "view/ui.h"
#include "view/viewer.h"

namespace caustics::view {
namespace {

// Rates of the keyboard's moves, per second, and of the mouse's, per pixel.
constexpr float kOrbitPerSecond = 1.2f;     // radians
constexpr float kZoomPerSecond = 2.0f;      // factor
constexpr float kPanPerSecond = 0.5f;       // view heights
constexpr float kLightPerSecond = 2.0f;     // scene units
constexpr float kOrbitPerPixel = 0.006f;    // radians
constexpr float kZoomPerWheelStep = 1.15f;  // factor
constexpr float kSpeedStep = 1.25f;         // animation speed factor for + and -

std::string glfw_error() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

}  // namespace

const char* controls_help() {
  return "mouse: left drag orbits, right (or shift+left, or middle) drag pans, wheel zooms\n"
         "arrows: orbit    W/S: zoom in/out    A/D, Q/E: pan sideways, down/up\n"
         "J/L, U/O, I/K: move the light in x, y, z\n"
         "space: pause the animation (blobs, water)    +/-: its speed    0: restart the animation\n"
         "P or F12: screenshot (caustics-NNN.png)    R: reset the camera\n"
         "H: hide the panel    Esc: quit";
}

// ---- Window --------------------------------------------------------------------------------

Window::Window(const Options& options) {
  if (!glfwInit()) throw RuntimeError("cannot start GLFW: " + glfw_error());
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, options.debug ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 0);  // the image is blitted, nothing is depth tested
  window_ = glfwCreateWindow(int(options.size.x), int(options.size.y), options.title.c_str(),
                             nullptr, nullptr);
  if (!window_) {
    const std::string why = glfw_error();
    glfwTerminate();
    throw RuntimeError("cannot open a window with an OpenGL 4.5 core context: " + why);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(options.vsync ? 1 : 0);
  try {
    gl::load_gl(reinterpret_cast<GLADloadfunc>(glfwGetProcAddress));
  } catch (...) {
    glfwDestroyWindow(window_);
    glfwTerminate();
    throw;
  }
}

Window::~Window() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

bool Window::poll_events() {
  glfwPollEvents();
  return !glfwWindowShouldClose(window_);
}

uvec2 Window::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return uvec2(uint(std::max(w, 1)), uint(std::max(h, 1)));  // minimised: keep a 1x1 image
}

void Window::swap() {
  glfwSwapBuffers(window_);
}

// ---- Controls ------------------------------------------------------------------------------

Controls::Controls(Window& window, Viewer& viewer, Ui& ui)
    : window_(window.handle()), viewer_(viewer), ui_(ui) {
  glfwSetWindowUserPointer(window_, this);
  glfwSetKeyCallback(window_, on_key);
  glfwSetCharCallback(window_, on_char);
  glfwSetMouseButtonCallback(window_, on_mouse_button);
  glfwSetCursorPosCallback(window_, on_cursor);
  glfwSetScrollCallback(window_, on_scroll);
  glfwGetCursorPos(window_, &cursor_x_, &cursor_y_);
}

Controls::~Controls() {
  glfwSetKeyCallback(window_, nullptr);
  glfwSetCharCallback(window_, nullptr);
  glfwSetMouseButtonCallback(window_, nullptr);
  glfwSetCursorPosCallback(window_, nullptr);
  glfwSetScrollCallback(window_, nullptr);
  glfwSetWindowUserPointer(window_, nullptr);
}

Controls& Controls::of(GLFWwindow* window) {
  return *static_cast<Controls*>(glfwGetWindowUserPointer(window));
}

void Controls::update(float dt) {
  if (ui_.wants_keyboard()) return;
  auto held = [&](int key) { return glfwGetKey(window_, key) == GLFW_PRESS ? 1.0f : 0.0f; };
  auto axis = [&](int minus, int plus) { return held(plus) - held(minus); };
  OrbitCamera& camera = viewer_.camera();
  camera.orbit(kOrbitPerSecond * dt * axis(GLFW_KEY_RIGHT, GLFW_KEY_LEFT),
               kOrbitPerSecond * dt * axis(GLFW_KEY_DOWN, GLFW_KEY_UP));
  camera.zoom(std::pow(kZoomPerSecond, dt * axis(GLFW_KEY_S, GLFW_KEY_W)));
  camera.pan(kPanPerSecond * dt * axis(GLFW_KEY_A, GLFW_KEY_D),
             kPanPerSecond * dt * axis(GLFW_KEY_Q, GLFW_KEY_E));
  viewer_.light_offset += kLightPerSecond * dt *
                          vec3(axis(GLFW_KEY_J, GLFW_KEY_L), axis(GLFW_KEY_U, GLFW_KEY_O),
                               axis(GLFW_KEY_I, GLFW_KEY_K));
}

void Controls::on_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
  ImGui_ImplGlfw_KeyCallback(window, key, scancode, action, mods);
  Controls& c = of(window);
  if (action != GLFW_PRESS || c.ui_.wants_keyboard()) return;
  ViewSettings s = c.viewer_.settings();
  switch (key) {
    case GLFW_KEY_ESCAPE:
      glfwSetWindowShouldClose(window, GLFW_TRUE);
      return;
    case GLFW_KEY_SPACE:
      s.paused = !s.paused;
      break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      s.speed *= kSpeedStep;
      break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      s.speed /= kSpeedStep;
      break;
    case GLFW_KEY_0:
      c.viewer_.set_time(0.0f);
      return;
    case GLFW_KEY_P:
    case GLFW_KEY_F12:
      c.ui_.save_screenshot(c.viewer_);
      return;
    case GLFW_KEY_R:
      c.viewer_.reset_camera();
      return;
    case GLFW_KEY_H:
      c.ui_.panel_visible = !c.ui_.panel_visible;
      return;
    default:
      return;
  }
  c.viewer_.apply(s);  // pause and speed: never re-creates anything, never fails
}

void Controls::on_char(GLFWwindow* window, unsigned codepoint) {
  ImGui_ImplGlfw_CharCallback(window, codepoint);
}

void Controls::on_mouse_button(GLFWwindow* window, int button, int action, int mods) {
  ImGui_ImplGlfw_MouseButtonCallback(window, button, action, mods);
}

void Controls::on_cursor(GLFWwindow* window, double x, double y) {
  Controls& c = of(window);
  const float dx = float(x - c.cursor_x_), dy = float(y - c.cursor_y_);
  c.cursor_x_ = x;
  c.cursor_y_ = y;
  if (c.ui_.wants_mouse()) return;
  auto down = [&](int button) { return glfwGetMouseButton(window, button) == GLFW_PRESS; };
  const bool shift = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                     glfwGetKey(window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  int height = 1;
  glfwGetWindowSize(window, nullptr, &height);
  if (down(GLFW_MOUSE_BUTTON_RIGHT) || down(GLFW_MOUSE_BUTTON_MIDDLE) ||
      (down(GLFW_MOUSE_BUTTON_LEFT) && shift)) {
    // The point under the cursor stays under it: pan by the drag, in view heights.
    c.viewer_.camera().pan(-dx / float(std::max(height, 1)), dy / float(std::max(height, 1)));
  } else if (down(GLFW_MOUSE_BUTTON_LEFT)) {
    c.viewer_.camera().orbit(-kOrbitPerPixel * dx, kOrbitPerPixel * dy);
  }
}

void Controls::on_scroll(GLFWwindow* window, double dx, double dy) {
  ImGui_ImplGlfw_ScrollCallback(window, dx, dy);
  Controls& c = of(window);
  if (c.ui_.wants_mouse()) return;
  c.viewer_.camera().zoom(std::pow(kZoomPerWheelStep, float(dy)));
}

}  // namespace caustics::view
