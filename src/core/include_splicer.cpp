#include "core/include_splicer.h"

#include <algorithm>
#include <cctype>
#include <utility>

#include "core/error.h"

namespace caustics {
namespace {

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

}  // namespace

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

IncludeSplicer::IncludeSplicer(Sources sources, LineNames names, std::vector<std::string> dropped)
    : sources_(std::move(sources)), names_(names), dropped_(std::move(dropped)) {}

void IncludeSplicer::splice(const std::string& path) {
  const std::string p = normalize_path(path);
  if (included_.count(p) == 0) splice(p, "", 0);
}

void IncludeSplicer::line_directive(int line, int file) {
  out_ << "#line " << line << ' ';
  if (names_ == LineNames::index) {
    out_ << file << '\n';
  } else {
    out_ << '"' << files_[size_t(file)] << "\"\n";
  }
}

void IncludeSplicer::splice(const std::string& path, const std::string& included_from,
                            int depth) {
  if (depth > 32) throw RuntimeError(included_from + ": includes nested too deeply");
  const int id = int(files_.size());
  files_.push_back(path);
  included_.insert(path);
  std::string text;
  try {
    text = sources_.read(path);
  } catch (const RuntimeError& e) {
    throw RuntimeError((included_from.empty() ? "" : included_from + ": ") + e.what());
  }
  line_directive(1, id);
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
    if (std::find(dropped_.begin(), dropped_.end(), name) != dropped_.end()) {
      out_ << '\n';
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
      out_ << '\n';  // a C++ system header, in a branch the runtime compiler skips
      continue;
    }
    const std::string target = resolve(path, rest.substr(open + 1, end - open - 1), where);
    if (included_.count(target) == 0) {
      splice(target, where, depth + 1);
      line_directive(number + 1, id);
    } else {
      out_ << '\n';
    }
  }
}

std::string IncludeSplicer::resolve(const std::string& from, const std::string& name,
                                    const std::string& where) const {
  const std::string relative = normalize_path(directory_of(from) + name);
  if (sources_.exists(relative)) return relative;
  const std::string rooted = normalize_path(name);
  if (sources_.exists(rooted)) return rooted;
  throw RuntimeError(where + ": cannot find included file \"" + name + "\" (looked for " +
                     relative + " and " + rooted + ")");
}

}  // namespace caustics
