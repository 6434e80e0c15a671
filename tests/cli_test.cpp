// The command line as a user meets it: exit codes, one-line errors, no partial output.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "process.h"

namespace fs = std::filesystem;

namespace {

using caustics::testing::Outcome;

fs::path test_dir() { return caustics::testing::test_dir("caustics_cli_test"); }

// Runs the caustics binary with `args` (shell words), capturing stdout and stderr.
Outcome run_cli(const std::string& args) {
  return caustics::testing::run_shell(std::string("'") + CAUSTICS_BINARY + "' " + args, test_dir());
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

TEST(Cli, BadOptionsAreOneLineErrorsWithExitCodeTwo) {
  fs::path out = temp_path("never.png");
  expect_input_error("render --photons 12x", "--photons", out);
  expect_input_error("render --kernel cubic", "--kernel", out);
  expect_input_error("render --gather kdtree", "--gather", out);
  expect_input_error("render --depth 0", "--depth", out);
  expect_input_error("render --no-such-option", "no-such-option", out);
  expect_input_error("render --scene nowhere", "unknown scene 'nowhere'", out);
  expect_input_error("render --scene /no/such/file.json", "/no/such/file.json", out);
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
  EXPECT_NE(r.err.find("cells grown from eps 0.001"), std::string::npos) << r.err;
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
  expect_input_error("render --backend cpu --sort-engine opencl --gather lexicographic",
                     "--gather voxel", out);
  expect_input_error("render --backend cpu --sort-engine opencl --handover staged",
                     "--backend gl", out);
  expect_input_error("render --handover staged", "--sort-engine opencl", out);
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
  expect_input_error("render --backend gl --sort-engine opencl --gather brute", "--gather voxel",
                     out);
}
