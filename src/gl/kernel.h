// A compute program with its dispatch helpers: what every GPU pass is made of.
#pragma once

#include <string>

#include "gl/objects.h"
#include "gl/shader_loader.h"
#include "gl/shaders/layout.h"

namespace caustics::gl {

// A uniform buffer of one DispatchParams (gl/shaders/layout.h), through which a pass hands its
// shaders what changes between its dispatches. GL orders a buffer update after the commands
// issued before it, so each dispatch or draw reads the values written last before it was
// issued: no barrier is needed, and one block can serve a whole sequence of dispatches.
class DispatchBlock {
 public:
  // Uploads `params` and binds the block at BINDING_DISPATCH. Needs a current context.
  void write(const DispatchParams& params);

 private:
  Buffer buffer_;  // made by the first write
};

class ComputeKernel {
 public:
  ComputeKernel() = default;
  // Compiles `path` (under src/) with `defines`. Throws RuntimeError with the real file and line.
  explicit ComputeKernel(const std::string& path, const Defines& defines = {});

  void dispatch(uint32_t groups_x, uint32_t groups_y = 1);
  // The same, for a shader that reads `params` (gl/shaders/dispatch.glsl).
  void dispatch(const DispatchParams& params, uint32_t groups_x, uint32_t groups_y = 1);
  // Group counts from `args` at `offset` (three uints written on the GPU).
  void dispatch_indirect(const Buffer& args, size_t offset = 0);
  void dispatch_indirect(const DispatchParams& params, const Buffer& args, size_t offset = 0);

  const std::string& name() const { return name_; }
  explicit operator bool() const { return bool(program_); }

 private:
  Program program_;
  std::string name_;
  DispatchBlock params_;
};

// Makes the writes of earlier dispatches visible to what follows: shader storage and uniform
// reads, indirect dispatch arguments, buffer copies and reads, image access.
void shader_write_barrier();

// Work groups of `group_size` needed for `count` invocations.
inline uint32_t group_count(uint64_t count, uint32_t group_size) {
  return uint32_t((count + group_size - 1) / group_size);
}

}  // namespace caustics::gl
