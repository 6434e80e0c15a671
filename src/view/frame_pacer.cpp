#include "view/frame_pacer.h"

namespace caustics::view {

FramePacer::FramePacer(int depth) : fences_(std::size_t(depth), nullptr) {}

FramePacer::~FramePacer() {
  for (GLsync fence : fences_) {
    if (fence) glDeleteSync(fence);
  }
}

void FramePacer::begin_frame() {
  GLsync& fence = fences_[frame_ % fences_.size()];
  if (!fence) return;
  // The first wait flushes, so that the fence is sure to be reached; then plain waits.
  GLbitfield flags = GL_SYNC_FLUSH_COMMANDS_BIT;
  while (glClientWaitSync(fence, flags, 100'000'000) == GL_TIMEOUT_EXPIRED) flags = 0;
  glDeleteSync(fence);
  fence = nullptr;
}

void FramePacer::end_frame() {
  fences_[frame_ % fences_.size()] = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  ++frame_;
}

}  // namespace caustics::view
