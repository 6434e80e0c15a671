// Pastes a source file and what it #includes into one text for a runtime compiler (GLSL shaders
// in src/gl, OpenCL kernels in src/cl), with #line directives so that the compiler's messages
// point at the real files and lines. One mechanism for both: the shared headers of src/shared
// are included by both kinds of source.
#pragma once

#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace caustics {

// "a/./b/../c.h" -> "a/c.h"; leading "../" that cannot be collapsed are kept.
std::string normalize_path(const std::string& path);

class IncludeSplicer {
 public:
  // How a #line directive names its file: GLSL takes only a number (the file's index in
  // files()), OpenCL C a quoted name.
  enum class LineNames { index, quoted_path };

  struct Sources {
    std::function<bool(const std::string& path)> exists;
    std::function<std::string(const std::string& path)> read;  // throws RuntimeError
  };

  // `dropped`: directives whose lines are blanked (GLSL: "version", which the caller writes once).
  IncludeSplicer(Sources sources, LineNames names, std::vector<std::string> dropped = {});

  // Appends `path` and, recursively, each file it includes with "..." (relative to the including
  // file, else to the root), each file once. <...> includes are blanked: they belong to the C++
  // branches of the shared headers. Throws RuntimeError "<file>:<line>: ..." for a malformed or
  // missing include, or nesting deeper than 32.
  void splice(const std::string& path);

  std::string text() const { return out_.str(); }
  const std::vector<std::string>& files() const { return files_; }  // by #line index

 private:
  void splice(const std::string& path, const std::string& included_from, int depth);
  std::string resolve(const std::string& from, const std::string& name,
                      const std::string& where) const;
  void line_directive(int line, int file);

  Sources sources_;
  LineNames names_;
  std::vector<std::string> dropped_;
  std::ostringstream out_;
  std::vector<std::string> files_;
  std::set<std::string> included_;
};

}  // namespace caustics
