// The shader loader: GLSL sources (src/gl/shaders) and the shared C++/GLSL headers (src/shared),
// embedded in the binary at build time, assembled into one compilable text.
//
// Paths are relative to src/ ("gl/shaders/trace.comp", "shared/types.h"). `#include "x"` is
// resolved by the loader itself, relative to the including file first and then to src/ (as the
// C++ build's include path does), each file at most once. `#include <...>` lines are C++ system
// headers in the C++-only branches of the shared headers; they are blanked. After each splice a
// `#line N FILEID` directive restores the numbering, so that a driver's message can be mapped
// back to the real file and line, which the compile functions do before throwing.
//
// Setting CAUSTICS_SHADER_DIR to a directory (the repository's src/) reads the same paths from
// disk instead of the embedded copies: shaders can be edited without rebuilding.
#pragma once

#include <string>
#include <vector>

#include "core/frame.h"
#include "gl/objects.h"

namespace caustics::gl {

// A preprocessor definition passed to a shader: `#define name value`.
struct Define {
  std::string name;
  std::string value = "1";
};
using Defines = std::vector<Define>;

// A shader source with its includes resolved.
struct ShaderSource {
  std::string text;                // what the driver compiles
  std::vector<std::string> files;  // files[id] is the path of source-string number id
};

// The text of a source file by its path under src/. Throws RuntimeError if there is none.
std::string read_shader_file(const std::string& path);
bool shader_file_exists(const std::string& path);

// `#version 450 core`, `#define GLSL 1`, the caller's defines, then the file with its includes
// spliced in. Throws RuntimeError("file:line: cannot find ...") for a missing include.
ShaderSource preprocess_shader(const std::string& path, const Defines& defines = {});

// Rewrites the locations in a compile log, "0:12(5): error" (Mesa) or "0(12) : error" (NVIDIA),
// to "path:12:5: error" / "path:12: error". Lines it does not recognise pass unchanged.
std::string rewrite_shader_log(const std::string& log, const std::vector<std::string>& files);

// Every program this process has compiled and linked, in order (GL calls come from one
// thread): the time of each, which on NVIDIA is many seconds for pass 4's first compile.
const std::vector<ProgramBuild>& program_builds();

// Compiles and links a compute program. Throws RuntimeError with the rewritten log on failure.
Program compile_compute(const std::string& path, const Defines& defines = {});

// Compiles and links a vertex + fragment program, with the same defines for both stages.
Program compile_graphics(const std::string& vertex_path, const std::string& fragment_path,
                         const Defines& defines = {});

}  // namespace caustics::gl
