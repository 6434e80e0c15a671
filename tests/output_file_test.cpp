// Tests of the one writer of outputs (src/core/output_file.cpp): whole files or none. The CLI
// tests (cli_test.cpp) make the writes fail; these take the renames and the paths.
#include "core/output_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/error.h"

using namespace caustics;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir() {
  fs::path dir = fs::temp_directory_path() / "caustics_output_file_test" /
                 ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace

TEST(OutputFile, WrittenBesideThenRenamed) {
  fs::path dir = fresh_dir(), path = dir / "a.txt";
  {
    OutputFile out(path.string());
    EXPECT_TRUE(fs::exists(dir / "a.txt.partial"));  // created up front
    EXPECT_FALSE(fs::exists(path));
    out.write("hello ");
    out.write(std::string("world"));
    out.commit();
  }
  EXPECT_EQ(read(path), "hello world");
  EXPECT_FALSE(fs::exists(dir / "a.txt.partial"));
}

TEST(OutputFile, NeverCommittedLeavesNothing) {
  fs::path dir = fresh_dir(), path = dir / "a.txt";
  std::ofstream(path) << "earlier";
  {
    OutputFile out(path.string());
    out.write("new");
  }
  EXPECT_EQ(read(path), "earlier");
  EXPECT_FALSE(fs::exists(dir / "a.txt.partial"));
}

TEST(OutputFile, AllOrNoneWhenARenameFails) {
  fs::path dir = fresh_dir(), a = dir / "a.txt", b = dir / "b.txt";
  OutputFile first(a.string()), second(b.string());
  first.write("a");
  second.write("b");
  // A folder with a file in it appears at the second path: the rename onto it fails.
  fs::create_directories(b / "inside");
  EXPECT_THROW(commit_all({&first, &second}), RuntimeError);
  EXPECT_FALSE(fs::exists(a)) << "the first file must be taken back";
  EXPECT_TRUE(fs::is_directory(b));
}

TEST(OutputFile, PathsThatCannotBeOutputsAreInputErrors) {
  fs::path dir = fresh_dir();
  EXPECT_THROW(OutputFile((dir / "missing" / "a.txt").string()), InputError);
  EXPECT_THROW(OutputFile(dir.string()), InputError);  // a folder
  fs::create_symlink(dir / "target.txt", dir / "link.txt");
  EXPECT_THROW(OutputFile((dir / "link.txt").string()), InputError);
  EXPECT_FALSE(fs::exists(dir / "target.txt"));
  // A link planted at the temporary's name is not written through (O_NOFOLLOW).
  fs::create_symlink(dir / "elsewhere.txt", dir / "b.txt.partial");
  EXPECT_THROW(OutputFile((dir / "b.txt").string()), RuntimeError);
  EXPECT_FALSE(fs::exists(dir / "elsewhere.txt"));
}
