// The shader loader: includes resolved once, #line kept right, driver logs rewritten to the real
// file and line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "gl/shader_loader.h"
#include "gl_testing.h"

namespace caustics::gl {
namespace {

// Points the loader at a scratch source tree for the lifetime of the object.
class ScratchShaderDir {
 public:
  ScratchShaderDir() {
    root_ =
        std::filesystem::temp_directory_path() / ("caustics_shaders_" + std::to_string(::getpid()));
    std::filesystem::create_directories(root_ / "gl" / "shaders");
    setenv("CAUSTICS_SHADER_DIR", root_.c_str(), 1);
  }
  ~ScratchShaderDir() {
    unsetenv("CAUSTICS_SHADER_DIR");
    std::filesystem::remove_all(root_);
  }
  void write(const std::string& path, const std::string& text) {
    std::ofstream(root_ / path) << text;
  }

 private:
  std::filesystem::path root_;
};

TEST(ShaderLoader, EmbedsTheSharedHeadersAndShaders) {
  EXPECT_TRUE(shader_file_exists("shared/types.h"));
  EXPECT_TRUE(shader_file_exists("shared/intersect.h"));
  EXPECT_TRUE(shader_file_exists("gl/shaders/bindings.glsl"));
  EXPECT_FALSE(shader_file_exists("gl/shaders/no_such_file.glsl"));
  EXPECT_THROW(read_shader_file("gl/shaders/no_such_file.glsl"), RuntimeError);
}

TEST(ShaderLoader, ResolvesIncludesOnceWithLineDirectives) {
  ScratchShaderDir dir;
  dir.write("gl/shaders/main.comp",
            "#include \"common.glsl\"\n#include \"common.glsl\"\nvoid main() {}\n");
  dir.write("gl/shaders/common.glsl", "#include <cstdio>\n#include \"shared/x.h\"\nint c;\n");
  std::filesystem::create_directories(std::filesystem::path(std::getenv("CAUSTICS_SHADER_DIR")) /
                                      "shared");
  dir.write("shared/x.h", "#include \"../gl/shaders/common.glsl\"\nint x;\n");
  const ShaderSource s = preprocess_shader("gl/shaders/main.comp", {{"N", "4"}});
  ASSERT_EQ(s.files.size(), 3u);
  EXPECT_EQ(s.files[0], "gl/shaders/main.comp");
  EXPECT_EQ(s.files[1], "gl/shaders/common.glsl");
  EXPECT_EQ(s.files[2], "shared/x.h");
  EXPECT_EQ(s.text,
            "#version 450 core\n#define GLSL 1\n#define N 4\n"
            "#line 1 0\n"
            "#line 1 1\n"
            "\n"  // <cstdio>: C++ only
            "#line 1 2\n"
            "\n"  // common.glsl again: already included
            "int x;\n"
            "#line 3 1\n"
            "int c;\n"
            "#line 2 0\n"
            "\n"  // the second include of common.glsl
            "void main() {}\n");
}

TEST(ShaderLoader, MissingIncludeNamesFileAndLine) {
  ScratchShaderDir dir;
  dir.write("gl/shaders/main.comp", "\n\n#include \"nowhere.glsl\"\n");
  try {
    preprocess_shader("gl/shaders/main.comp");
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("gl/shaders/main.comp:3: cannot find included file "
                                         "\"nowhere.glsl\""),
              std::string::npos)
        << e.what();
  }
}

TEST(ShaderLoader, RewritesMesaAndNvidiaLogs) {
  const std::vector<std::string> files = {"gl/shaders/a.comp", "shared/b.h"};
  EXPECT_EQ(rewrite_shader_log("1:12(5): error: `x' undeclared", files),
            "shared/b.h:12:5: error: `x' undeclared");
  EXPECT_EQ(
      rewrite_shader_log("0(7) : error C1008: undefined variable \"y\"\nsome other line", files),
      "gl/shaders/a.comp:7: error C1008: undefined variable \"y\"\nsome other line");
}

class GlShaderLoaderTest : public testing::GlTest {};

TEST_F(GlShaderLoaderTest, CompileErrorPointsAtTheIncludedFile) {
  ScratchShaderDir dir;
  dir.write("gl/shaders/broken.comp",
            "layout(local_size_x = 1) in;\n#include \"helpers.glsl\"\nvoid main() { f(); }\n");
  dir.write("gl/shaders/helpers.glsl",
            "// a helper\n\nfloat f() {\n  return undeclared_name;\n}\n");
  try {
    compile_compute("gl/shaders/broken.comp");
    FAIL() << "the broken shader compiled";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot compile gl/shaders/broken.comp"), std::string::npos) << what;
    EXPECT_NE(what.find("gl/shaders/helpers.glsl:4"), std::string::npos) << what;
  }
}

TEST_F(GlShaderLoaderTest, CompilesTheSharedHeaders) {
  EXPECT_NO_THROW(compile_compute("gl/shaders/test_intersect.comp"));
}

}  // namespace
}  // namespace caustics::gl
