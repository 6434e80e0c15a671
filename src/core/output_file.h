// Output files that appear whole or not at all (docs/errors.md, "No partial output").
//
// An OutputFile is created as "<path>.partial" beside its target when constructed, so that a
// path that cannot be written is refused before any work is spent on it. Writes are checked
// (fwrite, fflush, fclose: a full disk shows at any of them), and commit() renames the finished
// file into place. One never committed removes its temporary.
//
// A target that is a symbolic link is refused: the rename would replace the link by a regular
// file, and writing through it would write where the user may not have meant.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace caustics {

class OutputFile {
 public:
  // InputError: the path is a symbolic link, a folder, or in a folder that does not exist.
  // RuntimeError: the file system refuses to create the temporary (permissions, read-only).
  explicit OutputFile(std::string path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  const std::string& path() const { return path_; }

  // Appends; a failure is kept and reported by finish() (so C callbacks may call this).
  void write(const void* data, size_t size) noexcept;
  void write(const std::string& text) noexcept { write(text.data(), text.size()); }
  // Flushes and closes the temporary. RuntimeError naming the path and the system's reason when
  // any write, the flush or the close failed.
  void finish();
  // finish(), then renames the temporary onto the path. RuntimeError on failure.
  void commit();

 private:
  friend void commit_all(const std::vector<OutputFile*>& files);
  [[noreturn]] void fail(int error) const;
  void rename_into_place();

  std::string path_;
  std::string tmp_;
  std::FILE* file_ = nullptr;
  int error_ = 0;  // errno of the first failed write
  bool finished_ = false;
  bool committed_ = false;
};

// All or none: finishes every file, then renames each into place. When any step fails, the
// temporaries are removed and the files already renamed are removed again, so that no output
// of a failed run is left (an earlier file at such a path is then gone too).
void commit_all(const std::vector<OutputFile*>& files);

// One whole file at once: OutputFile, write, commit.
void write_file(const std::string& path, const std::string& text);

}  // namespace caustics
