// Keeps at most `depth` frames queued on the GPU: before a frame is issued, waits (a fence) for
// the one `depth` frames back. Swapping a window's buffers throttles the CPU too, but not
// always (no vsync, offscreen with --headless), and without a bound the commands of many frames
// pile up: the latency grows, and the renderer's ring of timer queries (gl::Renderer::
// kTimedFrames) would be re-used before it is read. Waiting for a frame two back stalls nothing
// while the GPU is the slower side: it is still busy with the frame after it.
#pragma once

#include <glad/gl.h>

#include <cstddef>
#include <vector>

namespace caustics::view {

class FramePacer {
 public:
  explicit FramePacer(int depth);
  ~FramePacer();
  FramePacer(const FramePacer&) = delete;
  FramePacer& operator=(const FramePacer&) = delete;

  void begin_frame();  // waits for frame n - depth
  void end_frame();    // fences frame n

 private:
  std::vector<GLsync> fences_;  // a ring, by frame number
  std::size_t frame_ = 0;
};

}  // namespace caustics::view
