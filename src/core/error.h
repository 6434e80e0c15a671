// The error policy (see docs/errors.md):
//   - InputError: the user gave something wrong (scene file, option, a size the GPU cannot hold).
//     One line that names what is wrong and where; the CLI prints it and exits with code 2.
//   - RuntimeError: the environment failed (cannot write a file, GL/CL failure). Exit code 1.
//   - CAUSTICS_CHECK: invariants of the program itself; prints both sides and aborts.
// Per-photon and per-pixel code (src/shared) never throws: it marks photons invalid instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace caustics {

// A message as one printable line: control characters escaped ("\n", "\t", "\x1b"), so that a
// name from a file or an option cannot break the one-line rule.
inline std::string one_line(const std::string& s) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    unsigned char u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An InputError about one setting, in the library's words: `setting` is its name as
// RenderSettings and PipelineOptions spell it ("eps", "max_voxels", "sort", "raster",
// "sort_engine"), so that a front end can say where the user gave it (the CLI: "--max-voxels:
// ...", the viewer: the panel's field). what() is "<setting>: <message>".
class SettingError : public InputError {
 public:
  SettingError(const std::string& setting, const std::string& message)
      : InputError(one_line(setting + ": " + message)), setting_(setting), message_(message) {}
  const std::string& setting() const { return setting_; }
  const std::string& message() const { return message_; }

 private:
  std::string setting_;
  std::string message_;
};

// A scene-file error: "<file>:<line>: <field>: <message>".
class SceneError : public InputError {
 public:
  SceneError(const std::string& file, int line, const std::string& field, const std::string& what)
      : InputError(format(file, line, field, what)), file_(file), line_(line), field_(field) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& field,
                            const std::string& what) {
    std::string s = file;
    if (line > 0) s.append(":").append(std::to_string(line));
    s.append(": ");
    if (!field.empty()) s.append(field).append(": ");
    return one_line(s.append(what));
  }
  std::string file_;
  int line_;
  std::string field_;
};

}  // namespace caustics

#define CAUSTICS_CHECK(cond)                                                           \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: internal check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                    \
    }                                                                                  \
  } while (0)

#define CAUSTICS_CHECK_EQ(a, b)                                                                \
  do {                                                                                         \
    auto caustics_a_ = (a);                                                                    \
    auto caustics_b_ = (b);                                                                    \
    if (!(caustics_a_ == caustics_b_)) {                                                       \
      std::fprintf(stderr, "%s:%d: internal check failed: %s == %s (%s vs %s)\n", __FILE__,  \
                   __LINE__, #a, #b, std::to_string(caustics_a_).c_str(),                      \
                   std::to_string(caustics_b_).c_str());                                       \
      std::abort();                                                                            \
    }                                                                                          \
  } while (0)
