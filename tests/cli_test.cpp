// The command line as a user meets it: exit codes, one-line errors, no partial output.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "process.h"
#include "tinyexr.h"  // the implementation is the library's (core/image.cpp)

namespace fs = std::filesystem;

namespace {

using caustics::testing::Outcome;

fs::path test_dir() { return caustics::testing::test_dir("caustics_cli_test"); }

// Runs the caustics binary with `args` (shell words), capturing stdout and stderr.
// The memory check sees 2 GiB, whatever the machine has (CliMemory).
Outcome run_cli(const std::string& args) {
  return caustics::testing::run_shell(
      std::string("CAUSTICS_MAX_MEMORY=2G '") + CAUSTICS_BINARY + "' " + args, test_dir());
}

fs::path temp_path(const std::string& name) {
  fs::path p = test_dir() / name;
  fs::remove(p);
  return p;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A bad invocation: exit code 2, exactly one line on stderr mentioning `needle`, no output.
void expect_input_error(const std::string& args, const std::string& needle, const fs::path& output) {
  Outcome r = run_cli(args + " -o '" + output.string() + "'");
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(output)) << args;
  EXPECT_FALSE(fs::exists(output.string() + ".partial")) << args;
}

}  // namespace

TEST(Cli, HelpListsTheCommands) {
  Outcome r = run_cli("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("render"), std::string::npos);
  EXPECT_NE(r.out.find("bench"), std::string::npos);
  Outcome rh = run_cli("render --help");
  EXPECT_EQ(rh.code, 0);
  for (const char* opt : {"--photons", "--eps", "--kernel", "--gather", "--depth", "--size",
                          "--output", "--threads", "--seed", "--stats", "--backend"})
    EXPECT_NE(rh.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, RendersASmallPngAndPrintsStats) {
  fs::path png = temp_path("small.png"), pfm = temp_path("small.pfm");
  Outcome r = run_cli("render metaballs --backend cpu --photons 64x64 --size 96x54 --stats -q -o '" +
                   png.string() + "' --hdr '" + pfm.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(png));
  std::ifstream f(png, std::ios::binary);
  char sig[8];
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::ifstream h(pfm, std::ios::binary);
  std::string magic;
  unsigned w = 0, hgt = 0;
  h >> magic >> w >> hgt;
  EXPECT_EQ(magic, "PF");
  EXPECT_EQ(w, 96u);
  EXPECT_EQ(hgt, 54u);
  EXPECT_GE(fs::file_size(pfm), 96u * 54u * 12u);  // float RGB rows after the header
  nlohmann::json stats = nlohmann::json::parse(r.out);
  EXPECT_EQ(stats["photons_emitted"], 4096);
  EXPECT_GT(stats["photons_stored"].get<int>(), 0);
  EXPECT_GT(stats["voxels_used"].get<int>(), 0);
  for (const char* pass : {"trace", "sort", "build", "render", "total"})
    EXPECT_TRUE(stats["times_ms"].contains(pass)) << pass;
}

// A PFM's pixels (rows bottom to top), as written.
std::vector<float> read_pfm(const fs::path& path, int& w, int& h) {
  std::ifstream f(path, std::ios::binary);
  std::string magic;
  float scale = 0;
  f >> magic >> w >> h >> scale;
  f.get();
  std::vector<float> rgb(size_t(w) * h * 3);
  f.read(reinterpret_cast<char*>(rgb.data()), std::streamsize(rgb.size() * sizeof(float)));
  return rgb;
}

TEST(CliProgressive, PassesWriteTheirMeanAsPngPfmAndOpenExr) {
  fs::path png = temp_path("passes.png"), pfm = temp_path("passes.pfm"),
           exr = temp_path("passes.exr");
  const std::string common = "render metaballs --backend cpu --photons 32 --size 48x27 --passes 3 ";
  Outcome r = run_cli(common + "--stats -q -o '" + png.string() + "' --hdr '" + exr.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json stats = nlohmann::json::parse(r.out);
  EXPECT_EQ(stats["progressive"]["passes"], 3);
  EXPECT_LT(stats["progressive"]["eps_last"].get<double>(),
            stats["progressive"]["eps_first"].get<double>());
  EXPECT_GT(stats["progressive"]["error_estimate"].get<double>(), 0.0);
  ASSERT_EQ(run_cli(common + "-q -o '" + pfm.string() + "'").code, 0);
  // The EXR holds the PFM's floats: the same passes, the same mean.
  float* rgba = nullptr;
  int w = 0, h = 0;
  const char* err = nullptr;
  ASSERT_EQ(LoadEXR(&rgba, &w, &h, exr.string().c_str(), &err), TINYEXR_SUCCESS)
      << (err ? err : "");
  int pw = 0, ph = 0;
  const std::vector<float> expected = read_pfm(pfm, pw, ph);
  ASSERT_EQ(w, 48);
  ASSERT_EQ(h, 27);
  ASSERT_EQ(pw, 48);
  size_t differ = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        differ += rgba[(size_t(y) * w + x) * 4 + c] != expected[(size_t(h - 1 - y) * w + x) * 3 + c];
  std::free(rgba);
  EXPECT_EQ(differ, 0u);
}

TEST(CliProgressive, SecondsStopThePassesAndBadValuesAreRefused) {
  fs::path out = temp_path("timed.png");
  Outcome r = run_cli("render metaballs --backend cpu --photons 16 --size 16x9 --seconds 0.3 "
                      "--stats -q -o '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json stats = nlohmann::json::parse(r.out);
  EXPECT_GE(stats["progressive"]["passes"].get<int>(), 1);
  EXPECT_LT(stats["progressive"]["seconds"].get<double>(), 5.0);
  fs::path never = temp_path("never.png");
  expect_input_error("render --passes 0", "--passes", never);
  expect_input_error("render --seconds 0", "--seconds", never);
  expect_input_error("render --passes 4 --alpha 1.5", "--alpha", never);
  expect_input_error("render --passes 4 --grid bounds", "--grid", never);
  expect_input_error("render --hdr x.png", "--hdr", never);
}

TEST(CliProgressive, TheBenchTimesPassesAndMeasuresTheErrorAgainstAReference) {
  fs::path json = temp_path("passes.json"), chart = temp_path("passes.svg"),
           chart_s = temp_path("passes-seconds.svg");
  const std::string reference =
      std::string(CAUSTICS_SOURCE_DIR) + "/tests/data/metaballs-96x54.exr";
  Outcome r = run_cli("bench --backend cpu --size 96x54 --grids 32 --passes 8 --reference '" +
                      reference + "' --json '" + json.string() + "' --chart '" + chart.string() +
                      "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("passes/s"), std::string::npos) << r.out;
  std::ifstream f(json);
  nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_TRUE(j["progressive"].get<bool>());
  EXPECT_EQ(j["voxel_grid"], "hashed");
  ASSERT_EQ(j["rows"].size(), 1u);
  const nlohmann::json& samples = j["rows"][0]["samples"];
  ASSERT_EQ(samples.size(), 4u);  // after 1, 2, 4 and 8 passes
  EXPECT_EQ(samples[3]["passes"], 8);
  EXPECT_LT(samples[3]["error"].get<double>(), samples[0]["error"].get<double>());
  EXPECT_TRUE(fs::exists(chart));
  EXPECT_TRUE(fs::exists(chart_s));
  // `caustics chart` draws the other bench's results, and says so.
  Outcome charted = run_cli("chart '" + json.string() + "' -o '" + temp_path("x.svg").string() + "'");
  EXPECT_EQ(charted.code, 2);
  EXPECT_NE(charted.err.find("progressive bench"), std::string::npos) << charted.err;
  // A reference of another size, and methods the progressive bench does not run.
  Outcome wrong = run_cli("bench --backend cpu --size 48x27 --grids 32 --passes 2 --reference '" +
                          reference + "'");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("96 x 54"), std::string::npos) << wrong.err;
  Outcome methods = run_cli("bench --backend cpu --passes 2 --methods brute");
  EXPECT_EQ(methods.code, 2);
  EXPECT_NE(methods.err.find("--methods"), std::string::npos) << methods.err;
}

TEST(Cli, BadOptionsAreOneLineErrorsWithExitCodeTwo) {
  fs::path out = temp_path("never.png");
  expect_input_error("render --photons 12x", "--photons", out);
  expect_input_error("render --kernel cubic", "--kernel", out);
  expect_input_error("render --gather kdtree", "--gather", out);
  expect_input_error("render --depth 0", "--depth", out);
  expect_input_error("render --no-such-option", "no-such-option", out);
  expect_input_error("render --scene nowhere", "unknown scene 'nowhere'", out);
  expect_input_error("render --scene /no/such/file.json", "/no/such/file.json", out);
  // A newline in an option's value is shown escaped: still one line.
  expect_input_error("render --scene \"$(printf 'two\\nlines')\"", "unknown scene 'two\\nlines'", out);
  fs::path bad_ext = temp_path("image.bmp");
  Outcome r = run_cli("render --size 8x8 -o '" + bad_ext.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unsupported image type"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(bad_ext));
}

TEST(Cli, TooFineAVoxelGridIsRefusedWithTheNumbers) {
  fs::path out = temp_path("never.png");
  expect_input_error("render --size 8x8 --eps 0.001 --grid bounds",
                     "exceeds the limit of 16777216 cells", out);
}

// Over the photons (the default) the same eps renders: the grid grows its cells to fit the
// limit, and says so on stderr and in --stats.
TEST(Cli, TooFineAGridOverThePhotonsGrowsItsCellsAndSaysSo) {
  fs::path out = temp_path("grown.png");
  Outcome r = run_cli("render --backend cpu --size 8x8 --photons 32 --eps 0.001 --stats -o '" +
                      out.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cells grown from 0.001"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("\"grew\":true"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out));
}

TEST(Cli, BadSceneFileNamesFileLineAndField) {
  fs::path scene = temp_path("bad_scene.json");
  std::ofstream(scene) << "{\"camera\": {\"position\": [0, 2, 5], \"target\": [0, 1, 0]},\n  \"materials\": {\"g\": {\"type\": \"glass\", \"ior\": 1.5}},\n"
                          "  \"shapes\": [\n    {\"type\": \"sphere\", \"center\": [0, 1, 0],\n"
                          "     \"radius\": -2, \"material\": \"g\"}\n  ],\n"
                          "  \"lights\": [{\"type\": \"point\", \"position\": [0, 5, 0], "
                          "\"power\": 100}]\n}\n";
  fs::path out = temp_path("never.png");
  expect_input_error("render --scene '" + scene.string() + "'", scene.string() + ":5:", out);
  expect_input_error("render --scene '" + scene.string() + "'", "radius", out);
}

// Passes 2-3 by the OpenCL engine (PoCL in CI) give the very image the CPU reference gives: the
// engine's map and voxel array equal the CPU's byte for byte.
TEST(Cli, OpenClSortEngineRendersTheSameImage) {
#ifndef CAUSTICS_HAVE_OPENCL
  GTEST_SKIP() << "this build has no OpenCL engine (the sanitizer preset)";
#endif
  fs::path cpu = temp_path("cpu.png"), cl = temp_path("cl.png");
  const std::string common = "render --backend cpu --photons 64 --size 96x54 -q -o ";
  ASSERT_EQ(run_cli(common + "'" + cpu.string() + "'").code, 0);
  Outcome r = run_cli(common + "'" + cl.string() + "' --sort-engine opencl --sort radix");
  if (r.code != 0 && std::getenv("CI") == nullptr &&
      (r.err.find("no OpenCL") != std::string::npos || r.err.find("has no OpenCL") != std::string::npos))
    GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream a(cpu, std::ios::binary), b(cl, std::ios::binary);
  std::string bytes_a((std::istreambuf_iterator<char>(a)), {}), bytes_b((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(bytes_a, bytes_b);
  fs::path out = temp_path("never.png");
  // The library's errors name settings; the CLI says which flag gave them.
  expect_input_error("render --backend cpu --sort-engine opencl --gather lexicographic",
                     "--sort-engine: the OpenCL engine builds the voxel map: use the voxel gather",
                     out);
  expect_input_error("render --backend cpu --sort-engine opencl --handover staged",
                     "--handover: chooses how the GL backend hands its map", out);
  expect_input_error("render --handover staged", "--handover: chooses how the map passes to the "
                     "OpenCL engine, which this pipeline does not use", out);
  expect_input_error("render --sort-engine opencl --handover shm", "--handover", out);
  Outcome bench = run_cli("bench --backend cpu --handover staged --grids 8");
  EXPECT_EQ(bench.code, 2) << bench.err;
  EXPECT_EQ(lines(bench.err), 1) << bench.err;
  EXPECT_NE(bench.err.find("--backend gl"), std::string::npos) << bench.err;
}

// With the GL backend, passes 2-3 by OpenCL between the GL passes (the staged handover on PoCL
// and Mesa in CI) give the GL engine's image: its stable radix sort's, byte for byte. A path
// that cannot run here is refused before anything is rendered.
TEST(Cli, OpenClBetweenTheGlPassesRendersTheGlImage) {
#ifndef CAUSTICS_HAVE_INTEROP
  GTEST_SKIP() << "this build has no GL backend or OpenCL engine (the sanitizer preset)";
#endif
  fs::path gl = temp_path("gl.png"), cl = temp_path("gl_cl.png");
  const std::string common = "render --backend gl --photons 64 --size 96x54 -q -o ";
  Outcome g = run_cli(common + "'" + gl.string() + "' --sort radix");
  if (g.code != 0 && std::getenv("CI") == nullptr) GTEST_SKIP() << g.err;
  ASSERT_EQ(g.code, 0) << g.err;
  Outcome r = run_cli(common + "'" + cl.string() + "' --sort-engine opencl --handover staged --stats");
  if (r.code != 0 && std::getenv("CI") == nullptr && r.err.find("no OpenCL") != std::string::npos)
    GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json stats = nlohmann::json::parse(r.out);
  EXPECT_EQ(stats["backend"], "gl");
  EXPECT_EQ(stats["sort_engine"]["engine"], "opencl");
  EXPECT_EQ(stats["sort_engine"]["handover"], "staged");
  EXPECT_GT(stats["voxels_used"].get<int>(), 0);
  std::ifstream a(gl, std::ios::binary), b(cl, std::ios::binary);
  std::string bytes_a((std::istreambuf_iterator<char>(a)), {}), bytes_b((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(bytes_a, bytes_b);
  // PoCL (the CPU) never shares GL's memory.
  fs::path out = temp_path("never.png");
  expect_input_error("render --backend gl --sort-engine opencl --cl-platform portable "
                     "--handover gl_sharing", "cannot run here", out);
  expect_input_error("render --backend gl --sort-engine opencl --gather brute",
                     "use the voxel gather (not brute)", out);
}

// ---- Outputs: whole or not at all, checked before the render (issue 9) ----------------------------

namespace {

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// A runtime failure: exit code 1, one line on stderr mentioning `needle`.
void expect_runtime_error(const Outcome& r, const std::string& needle) {
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

}  // namespace

// A full disk, without mounting one: the shell's file-size limit (RLIMIT_FSIZE, which binds root
// too) makes the kernel fail the writes past it, as ENOSPC would (EFBIG; SIGXFSZ ignored).
TEST(CliOutputs, AFailedWriteExitsOneAndLeavesNoFile) {
  const std::string render = "render --backend cpu --photons 16 -q ";
  const std::string limit = "trap '' XFSZ; ulimit -f 1; ";  // 1 KiB
  // 200x200: the PFM fails in fwrite; the PNG (noise-free, small) fails too once over 1 KiB.
  // 16x16: the 3 KiB PFM sits in stdio's buffer, so the failure shows only at fflush/fclose.
  for (const char* size : {"200x200", "16x16"}) {
    for (const char* name : {"full.pfm", "full.png"}) {
      if (std::string(size) == "16x16" && std::string(name) == "full.png") continue;  // < 1 KiB
      fs::path out = temp_path(name);
      Outcome r = caustics::testing::run_shell(
          limit + "'" + CAUSTICS_BINARY + "' " + render + "--size " + size + " -o '" +
              out.string() + "'",
          test_dir());
      expect_runtime_error(r, "cannot write '" + out.string() + "': File too large");
      EXPECT_FALSE(fs::exists(out)) << size << " " << name;
      EXPECT_FALSE(fs::exists(out.string() + ".partial")) << size << " " << name;
    }
  }
  // An earlier file at the path is left as it was.
  fs::path out = temp_path("kept.pfm");
  std::ofstream(out) << "earlier";
  Outcome r = caustics::testing::run_shell(
      limit + "'" + CAUSTICS_BINARY + "' " + render + "--size 200x200 -o '" + out.string() + "'",
      test_dir());
  expect_runtime_error(r, "File too large");
  EXPECT_EQ(read_bytes(out), "earlier");
}

TEST(CliOutputs, BothOutputsOrNeither) {
  // The PNG (at most 200 x 200 x 3 bytes and zlib's framing) fits under 200 KiB, the 480 KB PFM
  // does not: the --hdr failure must take the -o image with it.
  fs::path png = temp_path("pair.png"), pfm = temp_path("pair.pfm");
  Outcome r = caustics::testing::run_shell(
      "trap '' XFSZ; ulimit -f 200; '" + std::string(CAUSTICS_BINARY) +
          "' render --backend cpu --photons 16 --size 200x200 -q -o '" + png.string() +
          "' --hdr '" + pfm.string() + "'",
      test_dir());
  expect_runtime_error(r, "cannot write '" + pfm.string() + "'");
  for (const fs::path& p : {png, pfm}) {
    EXPECT_FALSE(fs::exists(p)) << p;
    EXPECT_FALSE(fs::exists(p.string() + ".partial")) << p;
  }
}

TEST(CliOutputs, UnwritableOutputsAreRefusedBeforeTheRender) {
  // --progress would draw a bar on stderr had the render started: one line means it did not.
  const std::string render = "render --backend cpu --photons 16 --size 32x18 --progress ";
  fs::path dir = test_dir();
  fs::path ok = temp_path("ok.png");
  for (const std::string& args :
       {"-o '" + (dir / "no/such/folder/a.png").string() + "'",
        "-o '" + ok.string() + "' --hdr '" + (dir / "missing/a.pfm").string() + "'"}) {
    Outcome r = run_cli(render + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(ok)) << args;
    EXPECT_FALSE(fs::exists(ok.string() + ".partial")) << args;
  }
  fs::create_directories(dir / "folder.png");
  fs::path hdr = temp_path("x.pfm");
  Outcome folder = run_cli(render + "-o '" + (dir / "folder.png").string() + "'");
  EXPECT_EQ(folder.code, 2) << folder.err;
  EXPECT_NE(folder.err.find("is a folder"), std::string::npos) << folder.err;
  expect_input_error(render + "--hdr '" + hdr.string() + "'", "is the --output file too", hdr);
  // The HDR copy is linear radiance: a PNG cannot hold it.
  expect_input_error(render + "--hdr '" + (dir / "hdr.png").string() + "'", "use .pfm", ok);
  EXPECT_FALSE(fs::exists(dir / "hdr.png"));
}

// Decided (docs/errors.md): a symbolic link as an output is refused, and left as it is.
TEST(CliOutputs, ASymlinkOutputIsRefusedAndLeftAlone) {
  fs::path target = temp_path("target.png"), link = temp_path("link.png");
  std::ofstream(target) << "target";
  fs::create_symlink(target, link);
  Outcome r = run_cli("render --backend cpu --photons 16 --size 32x18 -q -o '" + link.string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("is a symbolic link"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_bytes(target), "target");
  EXPECT_FALSE(fs::exists(link.string() + ".partial"));
  fs::remove(link);
  // A dangling one too: nothing is created where it points.
  fs::create_symlink(test_dir() / "nowhere.png", link);
  r = run_cli("render --backend cpu --photons 16 --size 32x18 -q -o '" + link.string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(test_dir() / "nowhere.png"));
  fs::remove(link);
}

// ---- Options: the scene format's checks and words (issue 9) --------------------------------------

TEST(CliOptions, RefusedAsTheSceneFormatRefusesThem) {
  fs::path out = temp_path("never.png");
  // Each was accepted: infinity (a white image), NaN (ignored), 0 as a float (ignored), or a size
  // the format caps (65536x65536 ended in std::bad_alloc).
  expect_input_error("render --exposure 1e39", "--exposure: number out of range (got 1e39)", out);
  expect_input_error("render --exposure nan", "--exposure: must be > 0 (got nan)", out);
  expect_input_error("render --eps nan", "--eps: must be > 0 (got nan)", out);
  expect_input_error("render --eps -inf", "--eps: number out of range (got -inf)", out);
  expect_input_error("render --eps 1e-50", "--eps: number out of range (got 1e-50", out);
  expect_input_error("render --eps 0.04x", "--eps: expected a number (got '0.04x')", out);
  expect_input_error("render --voxel-side 0.5", "--voxel-side: must be in [1, 16] (got 0.5)", out);
  expect_input_error("render --voxel-side nan", "--voxel-side: must be in [1, 16] (got nan)", out);
  expect_input_error("render --size 65536x65536", "--size: must be in 1..16384 (got 65536x65536)",
                     out);
  expect_input_error("render --size 8x16385", "--size: must be in 1..16384", out);
  expect_input_error("render --depth 17", "--depth: must be in 1..16 (got 17)", out);
  expect_input_error("render --max-voxels 0", "--max-voxels: must be in 1..", out);
  expect_input_error("bench --backend cpu --grids 0", "--grids: must be in 1..65536 (got 0)", out);
  expect_input_error("bench --backend cpu --brute-budget nan", "--brute-budget: must be >= 0 (got nan)",
                     out);

  // The scene format says the same of the same values.
  const std::string scene_head =
      "{\"camera\": {\"position\": [0, 2, 5], \"target\": [0, 0, 0]}, \"render\": {";
  const std::string scene_tail =
      "}, \"materials\": {\"w\": {\"type\": \"diffuse\"}}, \"shapes\": [{\"type\": \"sphere\", "
      "\"center\": [0, 0, 0], \"radius\": 1, \"material\": \"w\"}], \"lights\": [{\"type\": "
      "\"point\", \"position\": [0, 5, 0], \"power\": 1}]}\n";
  struct Pair {
    const char* field;
    const char* option;
    const char* value;
    const char* words;
  };
  for (const Pair& p : {Pair{"exposure", "--exposure", "1e39", "number out of range (got "},
                        Pair{"eps", "--eps", "-1", "must be > 0 (got -1)"},
                        Pair{"width", "--size", "16385", "must be in 1..16384 (got 16385"},
                        Pair{"depth", "--depth", "17", "must be in 1..16 (got 17)"}}) {
    fs::path scene = temp_path(std::string(p.field) + ".json");
    std::ofstream(scene) << scene_head << "\"" << p.field << "\": " << p.value << scene_tail;
    expect_input_error("render '" + scene.string() + "'", std::string("render.") + p.field + ": " + p.words,
                       out);
    expect_input_error(std::string("render ") + p.option + " " + p.value,
                       std::string(p.option) + ": " + p.words, out);
  }
}

// ---- Memory: estimated and checked before anything is allocated (issue 9) -------------------------

TEST(CliMemory, AFrameThatDoesNotFitIsRefusedWithTheNumbers) {
  // CAUSTICS_MAX_MEMORY stands for the machine's memory, so that the test does not depend on it.
  fs::path out = temp_path("never.png");
  // 16384 x 16384 on the CPU: 3.3 GB in one allocation, then hours of rendering.
  expect_input_error("render --backend cpu --size 16384x16384 --progress",
                     "the frame needs about 4.9 GiB of memory", out);
  // 2 billion voxels: std::bad_alloc (exit 1) before. Over the bounds the grid is known; over
  // the photons, the frame may take the whole limit.
  expect_input_error("render --backend cpu --max-voxels 2000000000 -e 0.008 --size 8x8 --grid bounds",
                     "voxel array 14.7 GiB for 1967221277 cells", out);
  expect_input_error("render --backend cpu --max-voxels 2000000000 -e 0.008 --size 8x8",
                     "voxel array 14.9 GiB for 2000000000 cells", out);
  // The bench checks every row before the first.
  Outcome r = run_cli("bench --backend cpu --grids 8 8192 --size 8x8 --methods voxel");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("photon map 5.5 GiB for 67108864 photons"), std::string::npos) << r.err;
}

TEST(CliOutputs, BenchReportsThatCannotBeWrittenAreRefusedBeforeTheBench) {
  fs::path dir = test_dir();
  for (const char* option : {"--json", "--chart"}) {
    Outcome r = run_cli(std::string("bench --backend cpu --grids 8 --size 8x8 ") + option + " '" +
                        (dir / "missing" / "report").string() + "'");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;  // no table, no row printed
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  }
  fs::path json = temp_path("bench.json");
  Outcome r = run_cli("bench --backend cpu --grids 8 --size 8x8 --methods voxel --frames 1 "
                      "--warmup 0 --json '" + json.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  nlohmann::json report;
  ASSERT_NO_THROW(report = nlohmann::json::parse(read_bytes(json)));
  EXPECT_EQ(report.at("warmup"), 0) << "--warmup 0 is no warm-up, not the backend's default";
  EXPECT_FALSE(fs::exists(json.string() + ".partial"));
}

// The bench's voxel/2eps row is the voxel row with voxels of side 2 eps: the same photons
// within eps, found with fewer voxel reads.
TEST(CliOutputs, BenchComparesVoxelSidesInOneTable) {
  fs::path json = temp_path("bench-sides.json");
  Outcome r = run_cli("bench --backend cpu --grids 48 --size 64x36 --methods voxel voxel/2eps "
                      "--work --frames 1 --warmup 0 --json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(read_bytes(json));
  const nlohmann::json& rows = report.at("rows");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].at("method"), "voxel/2eps");
  const nlohmann::json& paper = rows[0].at("pass4_work");
  const nlohmann::json& large = rows[1].at("pass4_work");
  EXPECT_GT(paper.at("photons_within_eps").get<uint64_t>(), 0u);
  EXPECT_EQ(large.at("photons_within_eps"), paper.at("photons_within_eps"));
  EXPECT_LT(large.at("voxel_reads").get<uint64_t>(), paper.at("voxel_reads").get<uint64_t>() / 2);
}

TEST(CliOutputs, BenchRefusesZeroTimedFrames) {
  Outcome r = run_cli("bench --backend cpu --grids 8 --size 8x8 --frames 0");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
}
