// The viewer as a user starts it, `caustics view`: in a window under Xvfb with Mesa (CI has no
// display and no GPU), it runs a few frames, saves a screenshot whose caustic is brighter than
// its surroundings, and exits cleanly with no GL error (a debug context: any error fails the
// run). Then the headless mode (the same picture as `caustics render`, the bench's JSON), bad
// options, and the split that keeps GLFW out of the main binary.
//
// xvfb-run starts a private X server for each run (-a: a free display number). Where it is not
// installed the window tests skip, unless CI is set: CI must run them (tools/deps.txt lists
// xvfb and xauth).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process.h"

#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>

namespace fs = std::filesystem;

namespace {

using caustics::testing::Outcome;

fs::path temp_dir() { return caustics::testing::test_dir("caustics_view_test"); }

Outcome shell(const std::string& command) { return caustics::testing::run_shell(command, temp_dir()); }

std::string caustics(const std::string& args) {
  return std::string("'") + CAUSTICS_BINARY + "' " + args;
}

// `caustics view ARGS` in a window on a fresh Xvfb screen.
Outcome view_in_window(const std::string& args) {
  return shell("xvfb-run -a -s '-screen 0 1280x720x24' " + caustics("view " + args));
}

bool have_xvfb() {
  return shell("command -v xvfb-run && command -v Xvfb").code == 0;
}

#define REQUIRE_XVFB()                                                              \
  do {                                                                              \
    if (!have_xvfb()) {                                                             \
      if (std::getenv("CI") != nullptr) FAIL() << "xvfb-run or Xvfb missing on CI"; \
      GTEST_SKIP() << "xvfb-run or Xvfb missing (apt-get install xvfb xauth)";      \
    }                                                                               \
  } while (0)

struct Picture {
  int width = 0, height = 0;
  std::vector<float> luminance;  // 8-bit codes, row 0 the top
  float at(int x, int y) const { return luminance[size_t(y) * size_t(width) + size_t(x)]; }
};

Picture load_png(const fs::path& path) {
  Picture p;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &p.width, &p.height, &channels, 3);
  if (!data) return p;
  for (int i = 0; i < p.width * p.height; ++i) {
    p.luminance.push_back(0.2126f * data[i * 3] + 0.7152f * data[i * 3 + 1] +
                          0.0722f * data[i * 3 + 2]);
  }
  stbi_image_free(data);
  return p;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The size and photon grid of these runs: llvmpipe makes a frame of them in a fraction of a
// second; eps 0.08 gathers enough of 128 x 128 photons for a smooth caustic.
const std::string kSmall = "--size 200x112 --photons 128 --eps 0.08";

TEST(ViewApp, RunsInAWindowAndItsScreenshotShowsTheCaustic) {
  REQUIRE_XVFB();
  const fs::path shot = temp_dir() / "window.png";
  fs::remove(shot);
  const Outcome r =
      view_in_window(kSmall + " --frames 4 --gl-debug --screenshot '" + shot.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;

  // The caustic's place: where the photons' light adds to the direct light, which a frame
  // with no gather shows alone.
  const fs::path direct = temp_dir() / "direct.png";
  const Outcome d = shell(
      caustics("render --backend gl -q --gather none " + kSmall + " -o '" + direct.string() + "'"));
  ASSERT_EQ(d.code, 0) << d.err;
  const Picture view = load_png(shot), base = load_png(direct);
  ASSERT_EQ(view.width, 200);
  ASSERT_EQ(view.height, 112);
  ASSERT_EQ(base.width, view.width);

  std::vector<float> added;
  for (size_t i = 0; i < view.luminance.size(); ++i)
    added.push_back(view.luminance[i] - base.luminance[i]);
  std::vector<float> sorted = added;
  std::sort(sorted.begin(), sorted.end());
  const float threshold = std::max(sorted[sorted.size() * 98 / 100], 10.0f);
  // The caustic: pixels that gained the most; its surroundings: the pixels within 6 of it that
  // are not part of it (the blob's shadow, the floor around it).
  std::vector<char> in_caustic(added.size());
  for (size_t i = 0; i < added.size(); ++i) in_caustic[i] = added[i] >= threshold;
  double caustic_sum = 0.0, around_sum = 0.0;
  int caustic_n = 0, around_n = 0;
  const int r6 = 6;
  for (int y = 0; y < view.height; ++y) {
    for (int x = 0; x < view.width; ++x) {
      const size_t i = size_t(y) * size_t(view.width) + size_t(x);
      if (in_caustic[i]) {
        caustic_sum += view.at(x, y);
        ++caustic_n;
        continue;
      }
      bool near = false;
      for (int dy = -r6; dy <= r6 && !near; ++dy)
        for (int dx = -r6; dx <= r6 && !near; ++dx) {
          const int u = x + dx, v = y + dy;
          near = u >= 0 && v >= 0 && u < view.width && v < view.height &&
                 in_caustic[size_t(v) * size_t(view.width) + size_t(u)];
        }
      if (near) {
        around_sum += view.at(x, y);
        ++around_n;
      }
    }
  }
  ASSERT_GT(caustic_n, 20) << "no caustic: the screenshot adds nothing to the direct light";
  ASSERT_GT(around_n, 0);
  const double caustic = caustic_sum / caustic_n, around = around_sum / around_n;
  EXPECT_GT(caustic, 1.5 * around)
      << "caustic " << caustic << " vs surroundings " << around << " (8-bit luminance)";
}

TEST(ViewApp, HeadlessPausedFramesAreWhatRenderMakes) {
  const fs::path shot = temp_dir() / "headless.png", rendered = temp_dir() / "render.png";
  // The radix sort is stable, so the gather sums each voxel's photons in one order: the same
  // bytes every run (the counting sort's atomics may order them otherwise from run to run).
  const std::string options = kSmall + " --kernel smoothstep --sort radix";
  const Outcome v = shell(caustics("view --headless --paused --no-accumulate --frames 3 --gl-debug " +
                                   options + " --screenshot '" + shot.string() + "'"));
  ASSERT_EQ(v.code, 0) << v.err;
  const Outcome r =
      shell(caustics("render --backend gl -q " + options + " -o '" + rendered.string() + "'"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(shot), read_file(rendered))
      << "the paused viewer's frame differs from render's";
}

TEST(ViewApp, TheTemporalAverageSteadiesAMovingCaustic) {
  // The blobs move every frame: the shown image's change from frame to frame (--measure-flicker)
  // falls with a temporal average of 8 frames to well under that of single frames.
  auto flicker = [](const std::string& temporal) {
    const Outcome r = shell(caustics("view --headless --bench-frames 12 --warmup 2 --size 160x90 "
                                     "--photons 96 --no-accumulate --measure-flicker --temporal " +
                                     temporal));
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out)["flicker"]["mean"].get<double>();
  };
  const double single = flicker("0"), averaged = flicker("8");
  EXPECT_GT(single, 0.0);
  EXPECT_LT(averaged, 0.6 * single) << "single frames " << single << ", averaged " << averaged;
}

TEST(ViewApp, AStillViewAccumulatesWhatRenderPassesMake) {
  // Frame 1 sees the view unchanged and starts the passes; frames 2-4 add passes 1-3: the
  // screenshot is the mean of four passes, as `render --passes 4` makes it (the PFM: linear
  // floats, compared within the float sums' rounding).
  const fs::path shot = temp_dir() / "passes.pfm", rendered = temp_dir() / "render_passes.pfm";
  const std::string options = kSmall + " --sort radix";
  const Outcome v = shell(caustics("view --headless --paused --frames 5 " + options +
                                   " --screenshot '" + shot.string() + "'"));
  ASSERT_EQ(v.code, 0) << v.err;
  const Outcome r = shell(caustics("render --backend gl -q --passes 4 " + options + " -o '" +
                                   rendered.string() + "'"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string a = read_file(shot), b = read_file(rendered);
  ASSERT_EQ(a.size(), b.size());
  const size_t header = a.find("-1.0\n") + 5;
  ASSERT_EQ(a.substr(0, header), b.substr(0, header));
  size_t differ = 0, n = (a.size() - header) / 4;
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    float x, y;
    std::memcpy(&x, a.data() + header + 4 * i, 4);
    std::memcpy(&y, b.data() + header + 4 * i, 4);
    differ += std::abs(x - y) > 1e-5f * std::abs(y) + 1e-7f;
    sum += y;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(sum, 0.0);
  // And the passes are not one frame again: the single frame differs.
  const fs::path single = temp_dir() / "single.pfm";
  ASSERT_EQ(shell(caustics("render --backend gl -q " + options + " -o '" + single.string() + "'")).code, 0);
  EXPECT_NE(read_file(single), b);
}

// Passes 2-3 by the OpenCL engine (the staged handover on PoCL in CI): the frame the GL engine's
// stable radix sort gives, byte for byte.
TEST(ViewApp, HeadlessOpenClFramesAreWhatRenderMakes) {
  const fs::path shot = temp_dir() / "headless_cl.png", rendered = temp_dir() / "render_gl.png";
  const Outcome v = shell(caustics("view --headless --paused --no-accumulate --frames 3 " + kSmall +
                                   " --sort-engine opencl --sort radix --screenshot '" +
                                   shot.string() + "'"));
  if (v.code != 0 && std::getenv("CI") == nullptr && v.err.find("no OpenCL") != std::string::npos)
    GTEST_SKIP() << v.err;
  ASSERT_EQ(v.code, 0) << v.err;
  const Outcome r = shell(
      caustics("render --backend gl -q " + kSmall + " --sort radix -o '" + rendered.string() + "'"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(shot), read_file(rendered)) << "the OpenCL engine's frame differs";
}

TEST(ViewApp, BenchFramesPrintsTheMeanFrameTime) {
  const Outcome r = shell(caustics("view --headless --bench-frames 6 --warmup 2 " + kSmall));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 6);
  EXPECT_GT(j["frame_ms"]["mean"].get<double>(), 0.0);
  EXPECT_GT(j["gpu_ms"]["total"].get<double>(), 0.0);
  EXPECT_EQ(j["image"], nlohmann::json::array({200, 112}));
  EXPECT_EQ(j["photons"], 128 * 128);
}

TEST(ViewApp, BadInputIsOneLineAndExitCode2) {
  for (const char* args :
       {"--eps -1", "--photons 0", "--bogus", "no-such-scene --headless --frames 1",
        "--gather lexicographic --sort counting --headless --frames 1", "--headless",
        "--screenshot x.jpg", "--sort-engine opencl --gather brute --headless --frames 1",
        "--handover staged --headless --frames 1", "--measure-flicker --headless --frames 1",
        "--temporal 5000 --headless --frames 1",
        // Checked before the frames (issue 9): the screenshot's folder, the options' ranges.
        "--headless --frames 1 --screenshot /no/such/folder/x.png", "--exposure nan",
        "--size 16385x16"}) {
    const Outcome r = shell(caustics(std::string("view ") + args));
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("caustics view: error: ", 0), 0u) << r.err;
  }
  // The viewer runs a backend that can present; the CPU reference cannot, and it says why.
  const Outcome cpu = shell(caustics("view --backend cpu --headless --frames 1"));
  EXPECT_EQ(cpu.code, 2) << cpu.err;
  EXPECT_NE(cpu.err.find("--backend: cpu cannot present"), std::string::npos) << cpu.err;
}

TEST(ViewApp, HelpListsTheRenderOptionsAndTheViewersOwn) {
  const Outcome r = shell(caustics("view --help"));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* option :
       {"--photons", "--eps", "--kernel", "--gather", "--sort", "--depth", "--size", "--exposure",
        "--screenshot", "--frames", "--bench-frames", "--speed"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

TEST(ViewApp, MissingViewerBinaryIsAClearError) {
  const fs::path alone = temp_dir() / "alone";
  fs::create_directories(alone);
  fs::copy_file(CAUSTICS_BINARY, alone / "caustics", fs::copy_options::overwrite_existing);
  const Outcome r = shell("'" + (alone / "caustics").string() + "' view");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("caustics-view"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
}

TEST(ViewApp, TheMainBinaryLinksNoWindowLibraries) {
  const Outcome r = shell("ldd '" + std::string(CAUSTICS_BINARY) + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* library : {"libglfw", "libX11", "libxcb", "libwayland"}) {
    EXPECT_EQ(r.out.find(library), std::string::npos) << library << " in\n" << r.out;
  }
}

}  // namespace
