#include "gl/shader_loader.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "core/include_splicer.h"
#include "gl/context.h"

namespace caustics::gl {
namespace detail {
// The generated table (build/.../embedded_shaders.cpp): path under src/ -> text.
extern const std::pair<std::string_view, std::string_view> embedded_sources[];
extern const unsigned embedded_sources_count;
}  // namespace detail

namespace {

const char* shader_dir() {
  const char* dir = std::getenv("CAUSTICS_SHADER_DIR");
  return dir != nullptr && *dir != '\0' ? dir : nullptr;
}

// CAUSTICS_DUMP_PROGRAMS=DIR: see dump_program_binary.
const char* dump_dir() {
  const char* dir = std::getenv("CAUSTICS_DUMP_PROGRAMS");
  return dir != nullptr && *dir != '\0' ? dir : nullptr;
}

const std::string_view* find_embedded(const std::string& path) {
  for (unsigned i = 0; i < detail::embedded_sources_count; ++i) {
    if (detail::embedded_sources[i].first == path) return &detail::embedded_sources[i].second;
  }
  return nullptr;
}

bool read_disk_file(const std::string& path, std::string* text) {
  std::ifstream in(std::string(shader_dir()) + "/" + path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

std::string defines_note(const Defines& defines) {
  if (defines.empty()) return "";
  std::string s = " (with";
  for (const Define& d : defines) s += " " + d.name + "=" + d.value;
  return s + ")";
}

std::string info_log(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) {
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  } else {
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  }
  std::string log(size_t(length > 0 ? length : 0), '\0');
  if (length > 0) {
    if (is_program) {
      glGetProgramInfoLog(object, length, nullptr, log.data());
    } else {
      glGetShaderInfoLog(object, length, nullptr, log.data());
    }
  }
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

ShaderObject compile_stage(GLenum stage, const std::string& path, const Defines& defines) {
  const ShaderSource source = preprocess_shader(path, defines);
  ShaderObject shader(glCreateShader(stage));
  const char* text = source.text.c_str();
  glShaderSource(shader.id(), 1, &text, nullptr);
  glCompileShader(shader.id());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    discard_gl_errors();  // the log below says it all
    throw RuntimeError("cannot compile " + path + defines_note(defines) + ":\n" +
                       rewrite_shader_log(info_log(shader.id(), false), source.files));
  }
  return shader;
}

// CAUSTICS_DUMP_PROGRAMS=DIR: each linked program's driver binary (glGetProgramBinary) goes to
// DIR/NN-<program>.bin, for looking at what the driver made of a shader: NVIDIA's blob holds
// its assembly as text, with the local memory each program declares (`strings DIR/*.bin | grep
// 'TEMP lmem'`: 16-byte slots). A developer's tool; a failed write is ignored.
void dump_program_binary(GLuint program, const std::string& what) {
  const char* dir = dump_dir();
  if (dir == nullptr) return;
  GLint length = 0;
  glGetProgramiv(program, GL_PROGRAM_BINARY_LENGTH, &length);
  if (length <= 0) return;
  std::string blob(size_t(length), '\0');
  GLenum format = 0;
  glGetProgramBinary(program, length, nullptr, &format, blob.data());
  std::string name;
  for (char c : what) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  static int dumped = 0;
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "%02d-", dumped++);
  std::ofstream(std::string(dir) + "/" + prefix + name.substr(0, 150) + ".bin", std::ios::binary)
      .write(blob.data(), std::streamsize(blob.size()));
}

std::vector<ProgramBuild>& builds() {
  static std::vector<ProgramBuild> list;
  return list;
}

// Runs `build` (compile and link), recording its wall time as `what`'s.
template <class Build>
Program timed_build(const std::string& what, const Build& build) {
  const auto start = std::chrono::steady_clock::now();
  Program program = build();
  const std::chrono::duration<double, std::milli> ms = std::chrono::steady_clock::now() - start;
  builds().push_back(ProgramBuild{what, ms.count()});
  return program;
}

Program link(const std::vector<const ShaderObject*>& stages, const std::string& what) {
  Program program(glCreateProgram());
  for (const ShaderObject* s : stages) glAttachShader(program.id(), s->id());
  if (dump_dir() != nullptr)
    glProgramParameteri(program.id(), GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
  glLinkProgram(program.id());
  for (const ShaderObject* s : stages) glDetachShader(program.id(), s->id());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    discard_gl_errors();
    throw RuntimeError("cannot link " + what + ":\n" + info_log(program.id(), true));
  }
  dump_program_binary(program.id(), what);
  return program;
}

}  // namespace

bool shader_file_exists(const std::string& path) {
  if (shader_dir() != nullptr) {
    std::ifstream in(std::string(shader_dir()) + "/" + path);
    return bool(in);
  }
  return find_embedded(path) != nullptr;
}

std::string read_shader_file(const std::string& path) {
  if (shader_dir() != nullptr) {
    std::string text;
    if (!read_disk_file(path, &text)) {
      throw RuntimeError("no shader source " + std::string(shader_dir()) + "/" + path +
                         " (CAUSTICS_SHADER_DIR)");
    }
    return text;
  }
  if (const std::string_view* text = find_embedded(path)) return std::string(*text);
  throw RuntimeError("no embedded shader source " + path);
}

ShaderSource preprocess_shader(const std::string& path, const Defines& defines) {
  std::ostringstream head;
  head << "#version 450 core\n#define GLSL 1\n";
  for (const Define& d : defines) head << "#define " << d.name << ' ' << d.value << '\n';
  // GLSL's #line takes a number, not a name: the log is mapped back through files().
  IncludeSplicer splicer({shader_file_exists, read_shader_file}, IncludeSplicer::LineNames::index,
                         {"version"});  // the one #version line is written above
  splicer.splice(path);
  return {head.str() + splicer.text(), splicer.files()};
}

std::string rewrite_shader_log(const std::string& log, const std::vector<std::string>& files) {
  // Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error C0000: ...".
  static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\): (.*)$)");
  static const std::regex nvidia(R"(^(\d+)\((\d+)\) ?: (.*)$)");
  auto file = [&](const std::string& id) {
    const size_t i = size_t(std::stoul(id));
    return i < files.size() ? files[i] : "<source " + id + ">";
  };
  std::istringstream in(log);
  std::string out;
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, mesa)) {
      line = file(m[1]) + ":" + m[2].str() + ":" + m[3].str() + ": " + m[4].str();
    } else if (std::regex_match(line, m, nvidia)) {
      line = file(m[1]) + ":" + m[2].str() + ": " + m[3].str();
    }
    out += (out.empty() ? "" : "\n") + line;
  }
  return out;
}

const std::vector<ProgramBuild>& program_builds() { return builds(); }

Program compile_compute(const std::string& path, const Defines& defines) {
  const std::string what = path + defines_note(defines);
  return timed_build(what, [&] {
    const ShaderObject shader = compile_stage(GL_COMPUTE_SHADER, path, defines);
    return link({&shader}, what);
  });
}

Program compile_graphics(const std::string& vertex_path, const std::string& fragment_path,
                         const Defines& defines) {
  const std::string what = vertex_path + " + " + fragment_path + defines_note(defines);
  return timed_build(what, [&] {
    const ShaderObject vs = compile_stage(GL_VERTEX_SHADER, vertex_path, defines);
    const ShaderObject fs = compile_stage(GL_FRAGMENT_SHADER, fragment_path, defines);
    return link({&vs, &fs}, what);
  });
}

}  // namespace caustics::gl
