// `caustics view`: the viewer is its own binary, caustics-view, built beside this one. A window
// needs GLFW and X11, which this binary must not need (it runs on GPU machines that have only
// the C/C++ runtime and the GL/EGL/OpenCL loaders), so `view` replaces this process with the
// viewer, passing every word after `view` on: the viewer parses them (src/cli/options.h) itself.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "core/error.h"

namespace caustics::app {

int run_view(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw RuntimeError("cannot find this program's folder: " + error.message());
  const fs::path viewer = self.parent_path() / "caustics-view";
  if (access(viewer.c_str(), X_OK) != 0) {
    throw RuntimeError("the viewer " + viewer.string() +
                       " is missing (it is built beside caustics where GLFW and Dear ImGui "
                       "are installed: libglfw3-dev, libimgui-dev)");
  }
  std::vector<char*> argv;
  std::string name = viewer.string();
  argv.push_back(name.data());
  std::vector<std::string> words = args;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(viewer.c_str(), argv.data());
  throw RuntimeError("cannot run " + viewer.string() + ": " +
                     std::error_code(errno, std::generic_category()).message());
}

}  // namespace caustics::app
