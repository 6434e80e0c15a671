#include "gl/shader_loader.h"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/error.h"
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

// "a/b/../c.h" -> "a/c.h"; leading "../" that cannot be collapsed are kept.
std::string normalize_path(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream in(path);
  std::string part;
  while (std::getline(in, part, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == ".." && !parts.empty() && parts.back() != "..") {
      parts.pop_back();
    } else {
      parts.push_back(part);
    }
  }
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "/") + p;
  return out;
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// A preprocessor directive's name and the rest of its line, if `line` is one.
bool parse_directive(const std::string& line, std::string* name, std::string* rest) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos || line[i] != '#') return false;
  i = line.find_first_not_of(" \t", i + 1);
  if (i == std::string::npos) return false;
  size_t end = i;
  while (end < line.size() && std::isalpha(static_cast<unsigned char>(line[end]))) ++end;
  *name = line.substr(i, end - i);
  *rest = line.substr(end);
  return true;
}

class Preprocessor {
 public:
  ShaderSource run(const std::string& path, const Defines& defines) {
    out_ << "#version 450 core\n#define GLSL 1\n";
    for (const Define& d : defines) out_ << "#define " << d.name << ' ' << d.value << '\n';
    splice(normalize_path(path), "", 0);
    return {out_.str(), files_};
  }

 private:
  void splice(const std::string& path, const std::string& included_from, int depth) {
    if (depth > 32) throw RuntimeError(included_from + ": includes nested too deeply");
    const int id = int(files_.size());
    files_.push_back(path);
    included_.insert(path);
    std::string text;
    try {
      text = read_shader_file(path);
    } catch (const RuntimeError& e) {
      throw RuntimeError((included_from.empty() ? "" : included_from + ": ") + e.what());
    }
    out_ << "#line 1 " << id << '\n';
    std::istringstream in(text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::string name;
      std::string rest;
      if (!parse_directive(line, &name, &rest)) {
        out_ << line << '\n';
        continue;
      }
      if (name == "version") {
        out_ << '\n';  // the loader writes the one #version line
        continue;
      }
      if (name != "include") {
        out_ << line << '\n';
        continue;
      }
      const std::string where = path + ":" + std::to_string(number);
      const size_t open = rest.find_first_of("\"<");
      const char close = open != std::string::npos && rest[open] == '<' ? '>' : '"';
      const size_t end = open == std::string::npos ? open : rest.find(close, open + 1);
      if (end == std::string::npos) throw RuntimeError(where + ": malformed #include");
      if (close == '>') {
        out_ << '\n';  // a C++ system header, in a branch GLSL does not compile
        continue;
      }
      const std::string target = resolve(path, rest.substr(open + 1, end - open - 1), where);
      if (included_.count(target) == 0) {
        splice(target, where, depth + 1);
        out_ << "#line " << number + 1 << ' ' << id << '\n';
      } else {
        out_ << '\n';
      }
    }
  }

  static std::string resolve(const std::string& from, const std::string& name,
                             const std::string& where) {
    const std::string relative = normalize_path(directory_of(from) + name);
    if (shader_file_exists(relative)) return relative;
    const std::string rooted = normalize_path(name);
    if (shader_file_exists(rooted)) return rooted;
    throw RuntimeError(where + ": cannot find included file \"" + name + "\" (looked for " +
                       relative + " and " + rooted + ")");
  }

  std::ostringstream out_;
  std::vector<std::string> files_;
  std::set<std::string> included_;
};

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

Program link(const std::vector<const ShaderObject*>& stages, const std::string& what) {
  Program program(glCreateProgram());
  for (const ShaderObject* s : stages) glAttachShader(program.id(), s->id());
  glLinkProgram(program.id());
  for (const ShaderObject* s : stages) glDetachShader(program.id(), s->id());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    discard_gl_errors();
    throw RuntimeError("cannot link " + what + ":\n" + info_log(program.id(), true));
  }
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
  return Preprocessor().run(path, defines);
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

Program compile_compute(const std::string& path, const Defines& defines) {
  const ShaderObject shader = compile_stage(GL_COMPUTE_SHADER, path, defines);
  return link({&shader}, path + defines_note(defines));
}

Program compile_graphics(const std::string& vertex_path, const std::string& fragment_path,
                         const Defines& defines) {
  const ShaderObject vs = compile_stage(GL_VERTEX_SHADER, vertex_path, defines);
  const ShaderObject fs = compile_stage(GL_FRAGMENT_SHADER, fragment_path, defines);
  return link({&vs, &fs}, vertex_path + " + " + fragment_path + defines_note(defines));
}

}  // namespace caustics::gl
