#include "core/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace caustics {

namespace {

std::string folder_of(const std::string& path) {
  std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode))
      throw InputError("output '" + path_ +
                       "' is a symbolic link: give the file it points to (outputs are replaced "
                       "by renaming, which would replace the link)");
    if (S_ISDIR(st.st_mode)) throw InputError("output '" + path_ + "' is a folder");
  }
  // O_NOFOLLOW: a link planted at the temporary's name is not written through either.
  int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    int e = errno;
    if (e == ENOENT || e == ENOTDIR)
      throw InputError("output '" + path_ + "': folder '" + folder_of(path_) + "' does not exist");
    throw RuntimeError("cannot create '" + tmp_ + "': " + std::strerror(e));
  }
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    int e = errno;
    ::close(fd);
    ::unlink(tmp_.c_str());
    throw RuntimeError("cannot create '" + tmp_ + "': " + std::strerror(e));
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void OutputFile::write(const void* data, size_t size) noexcept {
  if (error_ != 0 || file_ == nullptr || size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size) error_ = errno != 0 ? errno : EIO;
}

void OutputFile::fail(int error) const {
  throw RuntimeError("cannot write '" + path_ + "': " + std::strerror(error));
}

void OutputFile::finish() {
  if (finished_) return;
  finished_ = true;
  if (file_ == nullptr) fail(EBADF);
  int error = error_;
  if (std::fflush(file_) != 0 && error == 0) error = errno;
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0 && error == 0) error = errno;
  if (error != 0) fail(error);
}

void OutputFile::rename_into_place() {
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail(errno);
  committed_ = true;
}

void OutputFile::commit() {
  finish();
  rename_into_place();
}

void commit_all(const std::vector<OutputFile*>& files) {
  for (OutputFile* f : files) f->finish();  // a throw leaves every temporary to its destructor
  for (size_t i = 0; i < files.size(); ++i) {
    try {
      files[i]->rename_into_place();
    } catch (...) {
      for (size_t j = 0; j < i; ++j) ::unlink(files[j]->path_.c_str());
      throw;
    }
  }
}

void write_file(const std::string& path, const std::string& text) {
  OutputFile out(path);
  out.write(text);
  out.commit();
}

}  // namespace caustics
