#include "gl/kernel.h"

namespace caustics::gl {

ComputeKernel::ComputeKernel(const std::string& path, const Defines& defines)
    : program_(compile_compute(path, defines)), name_(path) {
  for (const Define& d : defines) name_ += " " + d.name + "=" + d.value;
}

ComputeKernel& ComputeKernel::set(const char* name, uint32_t value) {
  glProgramUniform1ui(program_.id(), glGetUniformLocation(program_.id(), name), value);
  return *this;
}

ComputeKernel& ComputeKernel::set(const char* name, float value) {
  glProgramUniform1f(program_.id(), glGetUniformLocation(program_.id(), name), value);
  return *this;
}

ComputeKernel& ComputeKernel::set(const char* name, float x, float y, float z) {
  glProgramUniform3f(program_.id(), glGetUniformLocation(program_.id(), name), x, y, z);
  return *this;
}

void ComputeKernel::dispatch(uint32_t groups_x, uint32_t groups_y) {
  if (groups_x == 0 || groups_y == 0) return;
  glUseProgram(program_.id());
  glDispatchCompute(groups_x, groups_y, 1);
}

void ComputeKernel::dispatch_indirect(const Buffer& args, size_t offset) {
  glUseProgram(program_.id());
  glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, args.id());
  glDispatchComputeIndirect(GLintptr(offset));
}

void shader_write_barrier() {
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_UNIFORM_BARRIER_BIT | GL_COMMAND_BARRIER_BIT |
                  GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                  GL_TEXTURE_UPDATE_BARRIER_BIT);
}

}  // namespace caustics::gl
