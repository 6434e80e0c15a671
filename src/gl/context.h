// The GL context the passes run in, and what it can do.
//
// The passes only need *a* current GL 4.5 core context: a headless EGL one (the CLI, the tests,
// the benchmark; made here) or a window's (the viewer, made by GLFW). So context creation is kept
// apart from everything else: load_gl() and DeviceInfo work for any current context.
#pragma once

#include <glad/gl.h>

#include <cstdint>
#include <memory>
#include <string>

namespace caustics::gl {

// The current context's identity, optional features and the limits the passes are sized by.
struct DeviceInfo {
  std::string vendor;
  std::string renderer;
  std::string version;
  std::string glsl_version;
  bool software = false;  // a software rasteriser (llvmpipe, softpipe, swrast): correct, slow

  // Optional extensions the shaders may use (each has a path that works without it).
  bool has_shader_ballot = false;  // GL_ARB_shader_ballot
  bool has_int64 = false;          // GL_ARB_gpu_shader_int64
  bool has_subgroup = false;       // GL_KHR_shader_subgroup
  bool has_atomic_float = false;   // GL_NV_shader_atomic_float

  // Limits (GL_MAX_*).
  int64_t max_storage_block_size = 0;  // bytes of one shader storage block
  int64_t max_texture_size = 0;        // texels per side of a 2D texture
  int max_shared_memory = 0;           // bytes of shared memory per work group
  int max_invocations = 0;             // invocations per work group
  int max_group_count[3] = {0, 0, 0};  // work groups per dispatch, per axis
  int max_storage_bindings = 0;        // shader storage binding points
  int max_compute_storage_blocks = 0;  // storage blocks one compute shader may use
  int max_framebuffer_size = 0;        // of a framebuffer (and viewport), per side
  int64_t dedicated_memory_kb = 0;     // GPU memory (NVX_gpu_memory_info), 0 if unknown

  bool is_software() const { return software; }
  std::string summary() const;  // "renderer (vendor), OpenGL version"
};

// Loads the GL entry points of the current context through `get_proc` (eglGetProcAddress,
// glfwGetProcAddress). Throws RuntimeError if the context is not GL 4.5 or newer.
void load_gl(GLADloadfunc get_proc);

// Identity, features and limits of the current context (load_gl() first).
DeviceInfo query_device_info();

// Routes GL_KHR_debug messages of the current context to a callback that records errors.
// Synchronous output (debug builds, tests) makes the recorded message belong to the call that
// caused it. The callback never throws itself (an exception must not unwind through the
// driver's frames); throw_gl_errors() turns what it recorded into a RuntimeError.
void enable_debug_output(bool synchronous);

// Throws RuntimeError("<where>: <GL message>") if the debug callback recorded an error, or
// glGetError() reports one, since the last call.
void throw_gl_errors(const char* where);

// Forgets what the debug callback recorded: for failures already reported otherwise (a compile
// error is thrown with its log, which the driver also sends as debug output).
void discard_gl_errors();

// A headless GL 4.5 core context through EGL, without any surface (EGL_KHR_surfaceless_context).
// Platforms tried in turn: EGL_EXT_platform_device (NVIDIA, and Mesa's software device), preferring
// a hardware device; EGL_MESA_platform_surfaceless; the default display.
class HeadlessContext {
 public:
  struct Options {
    bool debug = false;  // a debug context with synchronous debug output
  };

  // Creates the context and makes it current on this thread. Throws RuntimeError with the
  // reason of every platform that failed.
  static std::unique_ptr<HeadlessContext> create(const Options& options);
  // The same, returning null and the reason instead of throwing.
  static std::unique_ptr<HeadlessContext> try_create(const Options& options, std::string* reason);

  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void make_current();
  const DeviceInfo& info() const { return info_; }
  bool is_software() const { return info_.software; }
  const std::string& platform() const { return platform_; }  // "device", "surfaceless", "default"

 private:
  struct Egl;
  HeadlessContext() = default;
  // A current GL 4.5 core context on an EGL display, or null with the reason in `why`.
  static std::unique_ptr<Egl> make_context(void* display, bool debug, std::string* why);
  std::unique_ptr<Egl> egl_;
  DeviceInfo info_;
  std::string platform_;
};

}  // namespace caustics::gl
