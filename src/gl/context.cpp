#include "gl/context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace caustics::gl {
namespace {

bool has_token(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

bool has_gl_extension(const char* name) {
  GLint count = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const auto* ext = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
    if (ext != nullptr && std::strcmp(ext, name) == 0) return true;
  }
  return false;
}

std::string egl_error_string() {
  const EGLint e = eglGetError();
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04x", unsigned(e));
      return buf;
    }
  }
}

// EGL displays are per-process singletons per (platform, device): two contexts on one display
// must not eglTerminate it under each other.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_refs;

void retain_display(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  ++g_display_refs[d];
}

void release_display(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  if (--g_display_refs[d] == 0) {
    g_display_refs.erase(d);
    eglTerminate(d);
  }
}

// ---- Debug output
// ---------------------------------------------------------------------------------

std::mutex g_error_mutex;
std::string g_pending_error;  // first error since the last throw_gl_errors()
int g_suppressed_errors = 0;

void GLAPIENTRY on_debug_message(GLenum /*source*/, GLenum type, GLuint /*id*/, GLenum severity,
                                 GLsizei /*length*/, const GLchar* message, const void* /*user*/) {
  if (type == GL_DEBUG_TYPE_ERROR) {
    std::lock_guard<std::mutex> lock(g_error_mutex);
    if (g_pending_error.empty()) {
      g_pending_error = message;
    } else {
      ++g_suppressed_errors;
    }
    return;
  }
  // Warnings (deprecated or undefined behaviour, slow paths) on request; notifications never.
  static const bool verbose = std::getenv("CAUSTICS_GL_DEBUG") != nullptr;
  if (verbose && severity != GL_DEBUG_SEVERITY_NOTIFICATION) {
    std::fprintf(stderr, "GL debug: %s\n", message);
  }
}

}  // namespace

// ---- Loader and device info
// -------------------------------------------------------------------------

void load_gl(GLADloadfunc get_proc) {
  const int version = gladLoadGL(get_proc);
  if (version == 0) throw RuntimeError("cannot load OpenGL entry points (no current context?)");
  const int major = GLAD_VERSION_MAJOR(version);
  const int minor = GLAD_VERSION_MINOR(version);
  if (major * 10 + minor < 45) {
    throw RuntimeError("OpenGL 4.5 core is needed, the context gives " + std::to_string(major) +
                       "." + std::to_string(minor));
  }
}

std::string DeviceInfo::summary() const {
  return renderer + " (" + vendor + "), OpenGL " + version;
}

DeviceInfo query_device_info() {
  DeviceInfo info;
  auto str = [](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return std::string(s != nullptr ? s : "");
  };
  info.vendor = str(GL_VENDOR);
  info.renderer = str(GL_RENDERER);
  info.version = str(GL_VERSION);
  info.glsl_version = str(GL_SHADING_LANGUAGE_VERSION);
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "SwiftShader"}) {
    if (info.renderer.find(name) != std::string::npos) info.software = true;
  }
  info.has_shader_ballot = GLAD_GL_ARB_shader_ballot != 0;
  info.has_int64 = GLAD_GL_ARB_gpu_shader_int64 != 0;
  info.has_subgroup = GLAD_GL_KHR_shader_subgroup != 0;
  info.has_atomic_float = GLAD_GL_NV_shader_atomic_float != 0;

  GLint64 v64 = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &v64);
  info.max_storage_block_size = v64;
  GLint v = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &v);
  info.max_texture_size = v;
  glGetIntegerv(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE, &info.max_shared_memory);
  glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &info.max_invocations);
  for (GLuint axis = 0; axis < 3; ++axis) {
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, axis, &info.max_group_count[axis]);
  }
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &info.max_storage_bindings);
  glGetIntegerv(GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS, &info.max_compute_storage_blocks);
  GLint fb[2] = {0, 0};
  GLint viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_FRAMEBUFFER_WIDTH, &fb[0]);
  glGetIntegerv(GL_MAX_FRAMEBUFFER_HEIGHT, &fb[1]);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  info.max_framebuffer_size = std::min({fb[0], fb[1], viewport[0], viewport[1]});
  if (has_gl_extension("GL_NVX_gpu_memory_info")) {
    constexpr GLenum kDedicatedVidmemNvx = 0x9047;  // GL_GPU_MEMORY_INFO_DEDICATED_VIDMEM_NVX
    GLint kb = 0;
    glGetIntegerv(kDedicatedVidmemNvx, &kb);
    info.dedicated_memory_kb = kb;
  }
  glGetError();  // an unknown enum above must not surface as the next pass's error
  return info;
}

// ---- Debug output
// -------------------------------------------------------------------------------------

void enable_debug_output(bool synchronous) {
  glEnable(GL_DEBUG_OUTPUT);
  if (synchronous) {
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  } else {
    glDisable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  }
  glDebugMessageCallback(on_debug_message, nullptr);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

void throw_gl_errors(const char* where) {
  std::string message;
  {
    std::lock_guard<std::mutex> lock(g_error_mutex);
    message.swap(g_pending_error);
    if (g_suppressed_errors > 0 && !message.empty()) {
      message += " (and " + std::to_string(g_suppressed_errors) + " more)";
    }
    g_suppressed_errors = 0;
  }
  const GLenum code = glGetError();
  while (glGetError() != GL_NO_ERROR) {
  }
  if (message.empty() && code != GL_NO_ERROR) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "glGetError() = 0x%04x", unsigned(code));
    message = buf;
  }
  if (!message.empty()) throw RuntimeError(std::string(where) + ": " + message);
}

void discard_gl_errors() {
  {
    std::lock_guard<std::mutex> lock(g_error_mutex);
    g_pending_error.clear();
    g_suppressed_errors = 0;
  }
  while (glGetError() != GL_NO_ERROR) {
  }
}

// ---- Headless EGL context
// -----------------------------------------------------------------------------

struct HeadlessContext::Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  Egl() = default;
  Egl(const Egl&) = delete;
  Egl& operator=(const Egl&) = delete;
  ~Egl() {
    if (context != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context) {
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      }
      eglDestroyContext(display, context);
    }
    if (display != EGL_NO_DISPLAY) release_display(display);
  }
};

std::unique_ptr<HeadlessContext> HeadlessContext::try_create(const Options& options,
                                                             std::string* reason) {
  struct Candidate {
    std::string platform;
    EGLDisplay display;
  };
  std::vector<Candidate> candidates;
  std::string failures;
  auto fail = [&](const std::string& platform, const std::string& why) {
    failures += (failures.empty() ? "" : "; ") + platform + ": " + why;
  };

  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));

  // Device platform: every device, hardware ones first.
  if (has_token(client_ext, "EGL_EXT_platform_device") && get_platform_display != nullptr) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLint count = 0;
    if (query_devices != nullptr && query_devices(0, nullptr, &count) && count > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
      query_devices(count, devices.data(), &count);
      devices.resize(size_t(count));
      auto is_software_device = [&](EGLDeviceEXT d) {
        const char* ext = query_device_string ? query_device_string(d, EGL_EXTENSIONS) : nullptr;
        return has_token(ext, "EGL_MESA_device_software");
      };
      std::stable_partition(devices.begin(), devices.end(),
                            [&](EGLDeviceEXT d) { return !is_software_device(d); });
      for (EGLDeviceEXT d : devices) {
        EGLDisplay dpy = get_platform_display(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
        if (dpy != EGL_NO_DISPLAY) candidates.push_back({"device", dpy});
      }
    } else {
      fail("device", "no EGL devices");
    }
  } else {
    fail("device", "no EGL_EXT_platform_device");
  }
  if (has_token(client_ext, "EGL_MESA_platform_surfaceless") && get_platform_display != nullptr) {
    EGLDisplay dpy =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy != EGL_NO_DISPLAY) candidates.push_back({"surfaceless", dpy});
  }
  if (EGLDisplay dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY); dpy != EGL_NO_DISPLAY) {
    candidates.push_back({"default", dpy});
  }

  for (const Candidate& c : candidates) {
    std::string why;
    std::unique_ptr<Egl> egl = make_context(c.display, options.debug, &why);
    if (!egl) {
      fail(c.platform, why);
      continue;
    }
    try {
      load_gl(reinterpret_cast<GLADloadfunc>(eglGetProcAddress));
    } catch (const RuntimeError& e) {
      fail(c.platform, e.what());
      continue;
    }
    std::unique_ptr<HeadlessContext> ctx(new HeadlessContext());
    ctx->egl_ = std::move(egl);
    ctx->platform_ = c.platform;
    ctx->info_ = query_device_info();
    if (options.debug) enable_debug_output(true);
    return ctx;
  }
  if (reason != nullptr) {
    *reason = "cannot create a headless OpenGL 4.5 context (" +
              (failures.empty() ? std::string("no EGL display") : failures) + ")";
  }
  return nullptr;
}

std::unique_ptr<HeadlessContext> HeadlessContext::create(const Options& options) {
  std::string reason;
  std::unique_ptr<HeadlessContext> ctx = try_create(options, &reason);
  if (!ctx) throw RuntimeError(reason);
  return ctx;
}

HeadlessContext::~HeadlessContext() = default;

void HeadlessContext::make_current() {
  if (!eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context)) {
    throw RuntimeError("eglMakeCurrent failed: " + egl_error_string());
  }
}

std::unique_ptr<HeadlessContext::Egl> HeadlessContext::make_context(void* display_handle,
                                                                    bool debug, std::string* why) {
  auto display = static_cast<EGLDisplay>(display_handle);
  EGLint major = 0;
  EGLint minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    *why = "eglInitialize: " + egl_error_string();
    return nullptr;
  }
  auto egl = std::make_unique<HeadlessContext::Egl>();
  egl->display = display;
  retain_display(display);

  const char* ext = eglQueryString(display, EGL_EXTENSIONS);
  if (!has_token(ext, "EGL_KHR_surfaceless_context")) {
    *why = "no EGL_KHR_surfaceless_context";
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    *why = "eglBindAPI(EGL_OPENGL_API): " + egl_error_string();
    return nullptr;
  }
  // No surface is ever made, so any GL-capable config will do, or none where allowed.
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!has_token(ext, "EGL_KHR_no_config_context")) {
    const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(display, attribs, &config, 1, &n) || n < 1) {
      *why = "no EGL config with EGL_OPENGL_BIT";
      return nullptr;
    }
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_CONTEXT_OPENGL_DEBUG,
                                    debug ? EGL_TRUE : EGL_FALSE,
                                    EGL_NONE};
  egl->context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (egl->context == EGL_NO_CONTEXT) {
    *why = "eglCreateContext(OpenGL 4.5 core): " + egl_error_string();
    return nullptr;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl->context)) {
    *why = "eglMakeCurrent without a surface: " + egl_error_string();
    return nullptr;
  }
  return egl;
}

}  // namespace caustics::gl
