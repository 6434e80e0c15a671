// Test support for the tests that run the built binaries as a user would (cli_test, view_app_test).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace caustics::testing {

struct Outcome {
  int code = -1;  // exit code, -1 if the process did not exit normally
  std::string out, err;
};

// A folder of the running test's own (`group` names the test file), so that tests run in
// parallel (ctest -j) never share files.
inline std::filesystem::path test_dir(const std::string& group) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::temp_directory_path() / group / t->name();
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs a shell command line, capturing stdout and stderr in `dir`.
inline Outcome run_shell(const std::string& command, const std::filesystem::path& dir) {
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const int status = std::system(("{ " + command + "; } >" + out + " 2>" + err).c_str());
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(out), e(err);
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

}  // namespace caustics::testing
