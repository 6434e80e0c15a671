#include "gl/kernel.h"

namespace caustics::gl {

ComputeKernel::ComputeKernel(const std::string& path, const Defines& defines)
    : program_(compile_compute(path, defines)), name_(path) {
  for (const Define& d : defines) name_ += " " + d.name + "=" + d.value;
}

void DispatchBlock::write(const DispatchParams& params) {
  if (!buffer_) buffer_ = Buffer(sizeof(DispatchParams));
  buffer_.upload(&params, sizeof params);
  buffer_.bind_uniform(BINDING_DISPATCH);
}

void ComputeKernel::dispatch(uint32_t groups_x, uint32_t groups_y) {
  if (groups_x == 0 || groups_y == 0) return;
  glUseProgram(program_.id());
  glDispatchCompute(groups_x, groups_y, 1);
}

void ComputeKernel::dispatch(const DispatchParams& params, uint32_t groups_x, uint32_t groups_y) {
  if (groups_x == 0 || groups_y == 0) return;
  params_.write(params);
  dispatch(groups_x, groups_y);
}

void ComputeKernel::dispatch_indirect(const Buffer& args, size_t offset) {
  glUseProgram(program_.id());
  glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, args.id());
  glDispatchComputeIndirect(GLintptr(offset));
}

void ComputeKernel::dispatch_indirect(const DispatchParams& params, const Buffer& args,
                                      size_t offset) {
  params_.write(params);
  dispatch_indirect(args, offset);
}

void shader_write_barrier() {
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_UNIFORM_BARRIER_BIT | GL_COMMAND_BARRIER_BIT |
                  GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                  GL_TEXTURE_UPDATE_BARRIER_BIT);
}

}  // namespace caustics::gl
