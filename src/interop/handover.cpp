#include "interop/handover.h"

#include "core/error.h"
#include "interop/builders.h"

namespace caustics::interop {

const char* path_name(Path path) {
  switch (path) {
    case Path::automatic:
      return "auto";
    case Path::gl_sharing:
      return "gl_sharing";
    case Path::external_memory:
      return "external_memory";
    case Path::staged:
      return "staged";
  }
  return "?";
}

const std::vector<Path>& concrete_paths() {
  static const std::vector<Path> paths = {Path::gl_sharing, Path::external_memory, Path::staged};
  return paths;
}

Path parse_path(const std::string& name) {
  if (name == "auto") return Path::automatic;
  for (Path p : concrete_paths())
    if (name == path_name(p)) return p;
  throw InputError("unknown handover \"" + name +
                   "\" (choose auto, gl_sharing, external_memory or staged)");
}

const char* sync_name(Sync sync) {
  switch (sync) {
    case Sync::automatic:
      return "auto";
    case Sync::semaphores:
      return "semaphores";
    case Sync::finish:
      return "finish";
  }
  return "?";
}

Sync parse_sync(const std::string& name) {
  for (Sync s : {Sync::automatic, Sync::semaphores, Sync::finish})
    if (name == sync_name(s)) return s;
  throw InputError("unknown handover sync \"" + name + "\" (choose auto, semaphores or finish)");
}

std::vector<PathSupport> probe_paths(const cl::DeviceInfo& device) {
  PathSupport staged;
  staged.path = Path::staged;
  staged.available = true;
  staged.reason = "through the host: the map read back, the results uploaded";
  return {detail::probe_gl_sharing(device), detail::probe_external_memory(device), staged};
}

std::vector<BuilderOptions> runnable_options(const BuilderOptions& base,
                                             const std::vector<PathSupport>& paths) {
  std::vector<BuilderOptions> out;
  for (const PathSupport& p : paths) {
    if (base.path != Path::automatic && base.path != p.path) continue;
    if (!p.available) {
      if (base.path == p.path)
        throw InputError(std::string("--handover ") + path_name(p.path) +
                         " cannot run here: " + p.reason);
      continue;
    }
    BuilderOptions o = base;
    o.path = p.path;
    o.sync = Sync::finish;
    if (p.path == Path::external_memory) {
      if (base.sync == Sync::semaphores && !p.semaphores)
        throw InputError(
            "--handover-sync semaphores cannot run here: GL, OpenCL or Vulkan does not share "
            "opaque-fd semaphores");
      if (base.sync != Sync::semaphores) out.push_back(o);
      if (!p.semaphores || base.sync == Sync::finish) continue;
      o.sync = Sync::semaphores;
    }
    out.push_back(o);
  }
  return out;
}

std::unique_ptr<OpenClBuilder> make_opencl_builder(const gl::Renderer& renderer,
                                                   const BuilderOptions& options) {
  // The device the engine will select, to see what it offers.
  const cl::DeviceInfo device = cl::select_device(cl::list_devices(), options.device);
  for (Path path : concrete_paths()) {
    if (options.path != Path::automatic && options.path != path) continue;
    std::string why;
    std::unique_ptr<OpenClBuilder> builder =
        path == Path::gl_sharing ? detail::make_gl_sharing(renderer, options, device, &why)
        : path == Path::external_memory
            ? detail::make_external_memory(renderer, options, device, &why)
            : detail::make_staged(renderer, options);
    if (builder) return builder;
    if (options.path == path)
      throw InputError(std::string("--handover ") + path_name(path) + " cannot run here: " + why);
  }
  throw RuntimeError("no handover path made a builder");  // staged always does
}

}  // namespace caustics::interop
