#include "interop/handover.h"

#include "core/error.h"
#include "interop/builders.h"

namespace caustics::interop {

const std::vector<HandoverPath>& concrete_paths() {
  static const std::vector<HandoverPath> paths = {
      HandoverPath::gl_sharing, HandoverPath::external_memory, HandoverPath::staged};
  return paths;
}

std::vector<PathSupport> probe_paths(const cl::DeviceInfo& device) {
  PathSupport staged;
  staged.path = HandoverPath::staged;
  staged.available = true;
  staged.reason = "through the host: the map read back, the results uploaded";
  return {detail::probe_gl_sharing(device), detail::probe_external_memory(device), staged};
}

std::vector<BuilderOptions> runnable_options(const BuilderOptions& base,
                                             const std::vector<PathSupport>& paths) {
  std::vector<BuilderOptions> out;
  for (const PathSupport& p : paths) {
    if (base.path != HandoverPath::automatic && base.path != p.path) continue;
    if (!p.available) {
      if (base.path == p.path)
        throw SettingError("handover", std::string(name_of(p.path)) +
                                             " cannot run here: " + p.reason);
      continue;
    }
    BuilderOptions o = base;
    o.path = p.path;
    o.sync = HandoverSync::finish;
    if (p.path == HandoverPath::external_memory) {
      if (base.sync == HandoverSync::semaphores && !p.semaphores)
        throw SettingError("handover_sync",
            "semaphores cannot run here: GL, OpenCL or Vulkan does not share "
            "opaque-fd semaphores");
      if (base.sync != HandoverSync::semaphores) out.push_back(o);
      if (!p.semaphores || base.sync == HandoverSync::finish) continue;
      o.sync = HandoverSync::semaphores;
    }
    out.push_back(o);
  }
  return out;
}

std::unique_ptr<OpenClBuilder> make_opencl_builder(const gl::Renderer& renderer,
                                                   const BuilderOptions& options) {
  // The device the engine will select, to see what it offers.
  const cl::DeviceInfo device = cl::select_device(cl::list_devices(), options.device);
  for (HandoverPath path : concrete_paths()) {
    if (options.path != HandoverPath::automatic && options.path != path) continue;
    std::string why;
    std::unique_ptr<OpenClBuilder> builder =
        path == HandoverPath::gl_sharing ? detail::make_gl_sharing(renderer, options, device, &why)
        : path == HandoverPath::external_memory
            ? detail::make_external_memory(renderer, options, device, &why)
            : detail::make_staged(renderer, options);
    if (builder) return builder;
    if (options.path == path)
      throw SettingError("handover", std::string(name_of(path)) + " cannot run here: " + why);
  }
  throw RuntimeError("no handover path made a builder");  // staged always does
}

}  // namespace caustics::interop
