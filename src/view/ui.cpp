#include "view/ui.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "core/names.h"
#include "view/window.h"

namespace caustics::view {
namespace {

constexpr float kMessageSeconds = 4.0f;

// caustics-001.png, caustics-002.png, ...: the first that does not exist in the working folder.
std::string next_screenshot_path() {
  for (int i = 1;; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "caustics-%03d.png", i);
    if (!std::filesystem::exists(name)) return name;
  }
}

// A combo box over a table of names (core/names.h): true where the user picked another value.
template <class T, size_t N>
bool choice(const char* label, const NameTable<T, N>& table, T& value) {
  bool changed = false;
  if (ImGui::BeginCombo(label, table.name(value))) {
    for (const NameEntry<T>& e : table.entries) {
      if (ImGui::Selectable(e.name, e.value == value) && e.value != value) {
        value = e.value;
        changed = true;
      }
    }
    ImGui::EndCombo();
  }
  return changed;
}

// The same with "default" first, for a choice left to the renderer (empty).
template <class T, size_t N>
bool optional_choice(const char* label, const NameTable<T, N>& table, std::optional<T>& value) {
  bool changed = false;
  if (ImGui::BeginCombo(label, value ? table.name(*value) : "default")) {
    if (ImGui::Selectable("default", !value) && value) {
      value.reset();
      changed = true;
    }
    for (const NameEntry<T>& e : table.entries) {
      if (ImGui::Selectable(e.name, value == e.value) && value != e.value) {
        value = e.value;
        changed = true;
      }
    }
    ImGui::EndCombo();
  }
  return changed;
}

}  // namespace

Ui::Ui(GLFWwindow* window) : has_window_(window != nullptr) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to wherever the viewer runs
  ImGui::StyleColorsDark();
  // No callbacks of its own: Controls (window.cpp) hands ImGui each event first.
  if (window) ImGui_ImplGlfw_InitForOpenGL(window, false);
  ImGui_ImplOpenGL3_Init("#version 450 core");
}

Ui::~Ui() {
  ImGui_ImplOpenGL3_Shutdown();
  if (has_window_) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

bool Ui::wants_mouse() const {
  return ImGui::GetIO().WantCaptureMouse;
}
bool Ui::wants_keyboard() const {
  return ImGui::GetIO().WantCaptureKeyboard;
}

void Ui::save_screenshot(const Viewer& viewer) {
  try {
    const std::string path = next_screenshot_path();
    viewer.screenshot(path);
    notify("saved " + path);
  } catch (const std::exception& error) {
    notify(std::string("screenshot failed: ") + error.what());
  }
}

void Ui::notify(const std::string& message) {
  message_ = message;
  message_age_ = 0.0f;
}

void Ui::frame(Viewer& viewer, const FrameStats& stats, float dt, uvec2 size) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  if (has_window_) {
    ImGui_ImplGlfw_NewFrame();
  } else {
    io.DisplaySize = ImVec2(float(size.x), float(size.y));
    io.DeltaTime = dt > 0.0f ? dt : 1.0f / 60.0f;
  }
  message_age_ += io.DeltaTime;
  ImGui::NewFrame();
  overlay(viewer, stats);
  if (panel_visible) panel(viewer);
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Ui::overlay(const Viewer& viewer, const FrameStats& stats) const {
  ImGui::SetNextWindowPos(ImVec2(8, 8));
  ImGui::SetNextWindowBgAlpha(0.45f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav |
                                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoInputs;
  ImGui::Begin("overlay", nullptr, flags);
  const double fps = stats.frame_ms > 0.0 ? 1000.0 / stats.frame_ms : 0.0;
  ImGui::Text("%.1f fps  %.2f ms a frame", fps, stats.frame_ms);
  if (const std::optional<PassTimes>& t = viewer.pass_times()) {
    ImGui::Text("GPU %.2f ms: trace %.2f  sort %.2f  build %.2f  render %.2f", t->total_ms,
                t->trace_ms, t->sort_ms, t->build_ms, t->render_ms);
  } else {
    ImGui::TextUnformatted("GPU times: waiting for the first frame");
  }
  const ViewSettings& s = viewer.settings();
  ImGui::Text("%u photons, eps %.3g, %s gather, %s", viewer.photons_emitted(), double(s.render.eps),
              names::gathers.name(s.render.gather), viewer.device().device_name().c_str());
  ImGui::Text("passes 2-3: %s", viewer.engine_description().c_str());
  if (viewer.passes() > 0) {
    ImGui::Text("progressive: pass %u", viewer.passes());
  } else {
    ImGui::TextUnformatted(s.accumulate ? "progressive: restarts when the view stands still"
                                        : "progressive: off");
  }
  if (!message_.empty() && message_age_ < kMessageSeconds) ImGui::TextUnformatted(message_.c_str());
  ImGui::End();
}

void Ui::panel(Viewer& viewer) {
  // Follow the viewer unless a widget is being edited (its value is ours until released).
  if (!ImGui::IsAnyItemActive()) edit_ = viewer.settings();
  ViewSettings& e = edit_;
  bool apply_now = false;   // a change that applies at once
  bool apply_done = false;  // an edit of a widget whose change re-creates the renderer, on release

  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x - 340.0f, 8.0f),
                          ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330.0f, 0.0f), ImGuiCond_FirstUseEver);
  ImGui::Begin("caustics (H hides)");

  if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
    const std::vector<std::string> names = builtin_scene_names();
    if (ImGui::BeginCombo("built-in", e.scene.c_str())) {
      for (const std::string& name : names) {
        if (ImGui::Selectable(name.c_str(), name == e.scene)) {
          e.scene = name;
          e.photons = uvec2(0u);  // the new scene's own grid
          apply_now = true;
        }
      }
      ImGui::EndCombo();
    }
    ImGui::InputText("file", &scene_file_);
    ImGui::SameLine();
    if (ImGui::Button("load") && !scene_file_.empty()) {
      e.scene = scene_file_;
      e.photons = uvec2(0u);
      apply_now = true;
    }
  }

  if (ImGui::CollapsingHeader("Photon map and gather", ImGuiTreeNodeFlags_DefaultOpen)) {
    int grid[2] = {int(e.photons.x), int(e.photons.y)};
    if (ImGui::DragInt2("photons", grid, 4.0f, 1, 65536))
      e.photons = uvec2(uint(std::max(grid[0], 1)), uint(std::max(grid[1], 1)));
    apply_done |= ImGui::IsItemDeactivatedAfterEdit();
    ImGui::SliderFloat("eps", &e.render.eps, 0.005f, 0.5f, "%.4f", ImGuiSliderFlags_Logarithmic);
    apply_done |= ImGui::IsItemDeactivatedAfterEdit();
    uint64_t max_voxels = e.render.max_voxels;
    if (ImGui::InputScalar("max voxels", ImGuiDataType_U64, &max_voxels, nullptr, nullptr, "%llu",
                           ImGuiInputTextFlags_EnterReturnsTrue)) {
      e.render.max_voxels = std::max<uint64_t>(max_voxels, 1);
      apply_now = true;
    }

    // GRID_PHOTONS, GRID_BOUNDS, GRID_HASHED (shared/grid.h): over this frame's photons, the
    // paper's, or hashed cells of side eps.
    apply_now |= choice("voxel grid", names::grid_modes, e.render.grid);
    apply_now |= choice("kernel", names::kernels, e.render.kernel);
    if (choice("gather", names::gathers, e.render.gather)) {
      if (e.render.gather == GATHER_LEXICOGRAPHIC && e.pipeline.sort == SortMethod::counting)
        e.pipeline.sort.reset();
      apply_now = true;
    }
    apply_now |= optional_choice("sort", names::sorts, e.pipeline.sort);
    int depth = int(e.render.max_depth);
    if (ImGui::SliderInt("depth", &depth, 1, int(MAX_TRACE_DEPTH))) {
      e.render.max_depth = uint(depth);
      apply_now = true;
    }
    apply_now |= ImGui::SliderFloat("exposure", &e.render.exposure, 0.05f, 20.0f, "%.2f",
                                    ImGuiSliderFlags_Logarithmic);
    auto flag = [&](const char* label, uint bit) {
      bool on = (e.render.flags & bit) != 0;
      if (ImGui::Checkbox(label, &on)) {
        e.render.flags = on ? (e.render.flags | bit) : (e.render.flags & ~bit);
        apply_now = true;
      }
    };
    flag("store direct", FRAME_STORE_DIRECT);
    ImGui::SameLine();
    flag("roulette", FRAME_PHOTON_ROULETTE);
    ImGui::SameLine();
    flag("jitter", FRAME_JITTER);
    int seed = int(e.render.seed);
    if (ImGui::InputInt("seed", &seed)) {
      e.render.seed = uint(std::max(seed, 0));
      apply_now = true;
    }
    apply_now |=
        ImGui::Checkbox("raster (passes 1 and 4 as fragment shaders)", &e.pipeline.raster);
    // The paper's division of the frame: the sort above is then the OpenCL engine's.
    bool opencl = e.pipeline.sort_engine == SortEngine::opencl;
    if (ImGui::Checkbox("OpenCL engine for passes 2-3", &opencl)) {
      e.pipeline.sort_engine = opencl ? SortEngine::opencl : SortEngine::native;
      if (opencl) {
        e.render.gather = GATHER_VOXEL;
        e.pipeline.raster = false;
      } else {
        e.pipeline.handover = HandoverPath::automatic;
        e.pipeline.handover_sync = HandoverSync::automatic;
      }
      apply_now = true;
    }
    if (opencl) apply_now |= choice("handover", names::handovers, e.pipeline.handover);
  }

  if (ImGui::CollapsingHeader("Animation, light, camera", ImGuiTreeNodeFlags_DefaultOpen)) {
    apply_now |= ImGui::Checkbox("paused (space)", &e.paused);
    ImGui::SameLine();
    if (ImGui::Button("restart")) viewer.set_time(0.0f);
    apply_now |= ImGui::SliderFloat("speed (+/-)", &e.speed, 0.0f, 4.0f, "%.2f");
    apply_now |= ImGui::Checkbox("accumulate while still", &e.accumulate);
    int temporal = int(e.temporal_frames);
    if (ImGui::SliderInt("temporal average (frames)", &temporal, 0, 32)) {
      e.temporal_frames = uint32_t(temporal);
      apply_now = true;
    }
    ImGui::Text("time %.2f s", double(viewer.time()));
    vec3 light = viewer.light_position();
    if (ImGui::DragFloat3("light", &light.x, 0.02f)) {
      viewer.light_offset += light - viewer.light_position();
    }
    float fov = viewer.camera().fov_y_degrees();
    if (ImGui::SliderFloat("fov", &fov, 10.0f, 120.0f, "%.0f deg"))
      viewer.camera().set_fov_y_degrees(fov);
    if (ImGui::Button("reset camera (R)")) viewer.reset_camera();
    ImGui::SameLine();
    if (ImGui::Button("screenshot (P)")) save_screenshot(viewer);
  }

  if (ImGui::CollapsingHeader("Controls")) ImGui::TextUnformatted(controls_help());
  ImGui::End();

  if (apply_now || apply_done) {
    try {
      viewer.apply(e);
    } catch (const std::exception& error) {
      notify(std::string("not applied: ") + error.what());
    }
  }
}

}  // namespace caustics::view
