// The built-in scenes. Each is embedded here as JSON and parsed by load_scene_json, so a built-in
// is exactly what its file says: scenes/<name>.json holds the same text, and
// tests/scene_test.cpp checks that both load to the same arrays. To retune a built-in, edit both
// (the test names the one that differs).
#include <string>
#include <vector>

#include "core/error.h"
#include "core/scene.h"

namespace caustics {

namespace {

struct BuiltinScene {
  const char* name;
  const char* json;
};

// The paper's test scene and the default: six glass blobs (threshold 0.25, weight 1, radii
// 1.1-1.5) merged into one lump whose lowest point is about 1 unit above the floor, in a 10x10x10
// room with a red left and a green right wall; an aimed point light above (256x256 photons over a
// 5x5 square at y = 2.2); eps 0.04, depth 5, 1920x1080, as in the paper's measurements.
constexpr const char* kMetaballs = R"json({
  "description": "The paper's test scene (its figure 4): six glass metaballs merged into one lumpy blob in a 10x10x10 room, lit by a point light whose 256x256 photons are aimed at them; eps 0.04, depth 5, 1920x1080.",
  "camera": {"position": [0, 6.5, 4.8], "target": [0, 1.0, -0.3], "up": [0, 1, 0], "fov": 55},
  "render": {"eps": 0.04, "depth": 5, "kernel": "linear", "width": 1920, "height": 1080, "exposure": 1},
  "bounds": {"min": [-5, 0, -5], "max": [5, 10, 5]},
  "ambient": 0.02,
  "background": 0,
  "materials": {
    "white": {"type": "diffuse", "albedo": 0.75},
    "red": {"type": "diffuse", "albedo": [0.75, 0.25, 0.2]},
    "green": {"type": "diffuse", "albedo": [0.25, 0.6, 0.3]},
    "glass": {"type": "glass", "ior": 1.5, "absorption": [0.02, 0.03, 0.05]}
  },
  "shapes": [
    {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "white"},
    {"type": "plane", "normal": [0, -1, 0], "point": [0, 10, 0], "material": "white"},
    {"type": "plane", "normal": [0, 0, 1], "point": [0, 0, -5], "material": "white"},
    {"type": "plane", "normal": [0, 0, -1], "point": [0, 0, 5], "material": "white"},
    {"type": "plane", "normal": [1, 0, 0], "point": [-5, 0, 0], "material": "red"},
    {"type": "plane", "normal": [-1, 0, 0], "point": [5, 0, 0], "material": "green"},
    {"type": "metaballs", "threshold": 0.25, "material": "glass", "blobs": [
      {"center": [0.0, 2.35, 0.0], "radius": 1.5, "weight": 1},
      {"center": [0.95, 2.05, 0.35], "radius": 1.2, "weight": 1},
      {"center": [-0.85, 2.15, 0.45], "radius": 1.3, "weight": 1},
      {"center": [0.25, 2.6, -0.85], "radius": 1.2, "weight": 1},
      {"center": [-0.35, 1.62, -0.3], "radius": 1.1, "weight": 1},
      {"center": [0.45, 2.95, 0.6], "radius": 1.1, "weight": 1}
    ]}
  ],
  "lights": [
    {"type": "point", "position": [0.6, 8.5, 0.8], "power": [1850, 1800, 1700],
     "aim": {"center": [0, 2.2, 0], "size": [5, 5], "normal": [0, 1, 0]},
     "photons": [256, 256]}
  ]
}
)json";

// The analytic scene: a clear glass sphere (n = 1.5, R = 1, centre y = 1.5) under nearly parallel
// light from (0, 500, 0). Its paraxial focus, nR / (2(n - 1)) = 1.5 beyond the centre, lies on
// the floor at the origin, which the tests check.
constexpr const char* kBallLens = R"json({
  "description": "The analytic test: a clear glass sphere (n = 1.5, R = 1) under nearly parallel light from a point 500 units up. The paraxial focus lies nR/(2(n-1)) = 1.5 below the centre, so with the centre at y = 1.5 the light focuses on the floor at the origin.",
  "camera": {"position": [0, 4, 6], "target": [0, 0.8, 0], "fov": 45},
  "render": {"eps": 0.04, "depth": 5, "kernel": "linear", "width": 1280, "height": 720},
  "bounds": {"min": [-4, 0, -4], "max": [4, 8, 4]},
  "materials": {
    "floor": {"type": "diffuse", "albedo": 0.8},
    "glass": {"type": "glass", "ior": 1.5, "absorption": 0}
  },
  "shapes": [
    {"type": "plane", "normal": [0, 1, 0], "offset": 0, "material": "floor"},
    {"type": "sphere", "center": [0, 1.5, 0], "radius": 1, "material": "glass"}
  ],
  "lights": [
    {"type": "point", "position": [0, 500, 0], "power": 6.0e6,
     "aim": {"center": [0, 4, 0], "size": [2.2, 2.2], "normal": [0, 1, 0]},
     "photons": [256, 256]}
  ]
}
)json";

// Mirror caustics: a mirror sphere and a glass sphere in a room lit by an omnidirectional point
// light (LIGHT_POINT), 1024x1024 photons since most of them miss the spheres.
constexpr const char* kMirror = R"json({
  "description": "Mirror caustics: a mirror sphere and a glass sphere on the floor of a room, lit by an omnidirectional point light (its photons go everywhere, hence the larger grid and eps).",
  "camera": {"position": [0, 5.5, 4.8], "target": [0, 1.0, -0.5], "fov": 55},
  "render": {"eps": 0.06, "depth": 5, "kernel": "linear", "width": 1280, "height": 720},
  "bounds": {"min": [-5, 0, -5], "max": [5, 10, 5]},
  "materials": {
    "white": {"type": "diffuse", "albedo": 0.75},
    "blue": {"type": "diffuse", "albedo": [0.25, 0.35, 0.7]},
    "mirror": {"type": "mirror", "reflectance": 0.95},
    "glass": {"type": "glass", "ior": 1.5}
  },
  "shapes": [
    {"type": "plane", "normal": [0, 1, 0], "offset": 0, "material": "white"},
    {"type": "plane", "normal": [0, -1, 0], "offset": -10, "material": "white"},
    {"type": "plane", "normal": [0, 0, 1], "offset": -5, "material": "white"},
    {"type": "plane", "normal": [0, 0, -1], "offset": -5, "material": "white"},
    {"type": "plane", "normal": [1, 0, 0], "offset": -5, "material": "blue"},
    {"type": "plane", "normal": [-1, 0, 0], "offset": -5, "material": "white"},
    {"type": "sphere", "center": [-1.5, 1.2, -0.5], "radius": 1.2, "material": "mirror"},
    {"type": "sphere", "center": [1.6, 1.0, 0.4], "radius": 1.0, "material": "glass"}
  ],
  "lights": [
    {"type": "point", "position": [0, 8, 1], "power": [1800, 1750, 1700], "photons": [1024, 1024]}
  ]
}
)json";

// Glass metaballs under a rectangular ceiling light (LIGHT_RECT) emitting downwards.
constexpr const char* kRectLight = R"json({
  "description": "Glass metaballs under a 1.5x1.5 rectangular light just below the ceiling, emitting downwards: the area light softens the caustic's edges.",
  "camera": {"position": [0, 6.5, 4.8], "target": [0, 1.0, -0.3], "fov": 55},
  "render": {"eps": 0.05, "depth": 5, "kernel": "linear", "width": 1280, "height": 720},
  "bounds": {"min": [-5, 0, -5], "max": [5, 10, 5]},
  "materials": {
    "white": {"type": "diffuse", "albedo": 0.75},
    "red": {"type": "diffuse", "albedo": [0.75, 0.25, 0.2]},
    "green": {"type": "diffuse", "albedo": [0.25, 0.6, 0.3]},
    "glass": {"type": "glass", "ior": 1.5, "absorption": [0.02, 0.03, 0.05]}
  },
  "shapes": [
    {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "white"},
    {"type": "plane", "normal": [0, -1, 0], "point": [0, 10, 0], "material": "white"},
    {"type": "plane", "normal": [0, 0, 1], "point": [0, 0, -5], "material": "white"},
    {"type": "plane", "normal": [0, 0, -1], "point": [0, 0, 5], "material": "white"},
    {"type": "plane", "normal": [1, 0, 0], "point": [-5, 0, 0], "material": "red"},
    {"type": "plane", "normal": [-1, 0, 0], "point": [5, 0, 0], "material": "green"},
    {"type": "metaballs", "threshold": 0.25, "material": "glass", "blobs": [
      {"center": [0.0, 1.9, 0.0], "radius": 1.4},
      {"center": [0.9, 1.6, 0.3], "radius": 1.1},
      {"center": [-0.8, 1.7, -0.4], "radius": 1.2},
      {"center": [0.1, 2.5, -0.5], "radius": 1.0}
    ]}
  ],
  "lights": [
    {"type": "rect", "center": [0, 9.98, 0], "size": [1.5, 1.5], "normal": [0, -1, 0],
     "power": [900, 870, 820], "shadow_samples": 4, "photons": [1024, 1024]}
  ]
}
)json";

// In the order builtin_scene_names() lists them; the first is the default.
constexpr BuiltinScene kBuiltins[] = {
    {"metaballs", kMetaballs},
    {"ball-lens", kBallLens},
    {"mirror", kMirror},
    {"rect-light", kRectLight},
};

}  // namespace

Scene builtin_scene(const std::string& name) {
  for (const BuiltinScene& b : kBuiltins) {
    if (name != b.name) continue;
    // Errors in an embedded scene would name "built-in scene 'x'" and the line in its JSON.
    Scene scene = load_scene_json(b.json, "built-in scene '" + name + "'");
    scene.name = name;
    scene.source = "";
    return scene;
  }
  std::string known;
  for (const BuiltinScene& b : kBuiltins)
    known += (known.empty() ? "" : ", ") + std::string(b.name);
  throw InputError("unknown built-in scene '" + name + "' (built-in scenes: " + known + ")");
}

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const BuiltinScene& b : kBuiltins) names.emplace_back(b.name);
  return names;
}

}  // namespace caustics
