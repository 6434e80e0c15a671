// The built-in scenes are the files of scenes/ marked built-in below, embedded in the binary at
// build time (cmake/EmbedFiles.cmake), so a built-in is exactly what its file says and the
// binary needs no source tree. Each file's "description" says what it shows:
//   metaballs   the paper's test scene and the default (its figure 4)
//   ball-lens   the analytic check: a glass sphere focusing nearly parallel light on the floor
//   mirror      mirror caustics under an omnidirectional point light
//   rect-light  glass metaballs under a rectangular ceiling light
//   glass-sphere  the paper's room with one glass sphere: a tightly focused caustic (pass 4's
//                 worst case, issue 12)
//   empty-room  the paper's room with no objects: pass 4's fixed cost (issue 12)
//   dispersive-metaballs  the paper's scene in a dense flint: spectral photons and camera
//                         paths (issue 15)
//   prism       a flint prism casting a spectrum on a wall (issue 15)
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/scene.h"

namespace caustics {
namespace detail {
extern const std::pair<std::string_view, std::string_view> embedded_scenes[];
extern const unsigned embedded_scenes_count;
}  // namespace detail

namespace {

// In the order builtin_scene_names() lists them; the first is the default.
const char* const kBuiltins[] = {"metaballs",  "ball-lens",    "mirror",
                                "rect-light", "glass-sphere", "empty-room",
                                "dispersive-metaballs", "prism"};

std::string_view embedded_scene(const std::string& name) {
  std::string key = name + ".json";
  for (unsigned i = 0; i < detail::embedded_scenes_count; ++i)
    if (detail::embedded_scenes[i].first == key) return detail::embedded_scenes[i].second;
  return {};
}

}  // namespace

Scene builtin_scene(const std::string& name) {
  for (const char* b : kBuiltins) {
    if (name != b) continue;
    std::string_view json = embedded_scene(name);
    CAUSTICS_CHECK(!json.empty());
    // Errors in an embedded scene name "built-in scene 'x'" and the line in its JSON.
    Scene scene = load_scene_json(std::string(json), "built-in scene '" + name + "'");
    scene.name = name;
    scene.source = "";
    return scene;
  }
  std::string known;
  for (const char* b : kBuiltins) known += (known.empty() ? "" : ", ") + std::string(b);
  throw InputError("unknown built-in scene '" + name + "' (built-in scenes: " + known + ")");
}

std::vector<std::string> builtin_scene_names() { return {std::begin(kBuiltins), std::end(kBuiltins)}; }

}  // namespace caustics
