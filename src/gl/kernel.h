// A compute program with its dispatch helpers: what every GPU pass is made of.
#pragma once

#include <string>

#include "gl/objects.h"
#include "gl/shader_loader.h"

namespace caustics::gl {

class ComputeKernel {
 public:
  ComputeKernel() = default;
  // Compiles `path` (under src/) with `defines`. Throws RuntimeError with the real file and line.
  explicit ComputeKernel(const std::string& path, const Defines& defines = {});

  // Sets a uint uniform (ignored where the compiler removed it).
  ComputeKernel& set(const char* name, uint32_t value);
  ComputeKernel& set(const char* name, float value);
  ComputeKernel& set(const char* name, float x, float y, float z);  // a vec3
  void dispatch(uint32_t groups_x, uint32_t groups_y = 1);
  // Group counts from `args` at `offset` (three uints written on the GPU).
  void dispatch_indirect(const Buffer& args, size_t offset = 0);

  const std::string& name() const { return name_; }
  explicit operator bool() const { return bool(program_); }

 private:
  Program program_;
  std::string name_;
};

// Makes the writes of earlier dispatches visible to what follows: shader storage and uniform
// reads, indirect dispatch arguments, buffer copies and reads, image access.
void shader_write_barrier();

// Work groups of `group_size` needed for `count` invocations.
inline uint32_t group_count(uint64_t count, uint32_t group_size) {
  return uint32_t((count + group_size - 1) / group_size);
}

}  // namespace caustics::gl
