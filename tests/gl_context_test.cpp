// The headless context: it is made, is GL 4.5 core, reports what it is, and turns GL errors into
// exceptions.
#include <gtest/gtest.h>

#include "core/error.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl_testing.h"

namespace caustics::gl {
namespace {

class GlContextTest : public testing::GlTest {};

TEST_F(GlContextTest, IsCoreFourFiveWithComputeLimits) {
  const DeviceInfo& info = device();
  std::printf("GL device: %s (platform %s)\n", info.summary().c_str(),
              testing::shared_context().context->platform().c_str());
  GLint major = 0;
  GLint minor = 0;
  GLint profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  std::printf(
      "limits: storage block %lld B, shared %d B, invocations %d, groups %d x %d x %d, "
      "storage bindings %d, compute storage blocks %d\n",
      static_cast<long long>(info.max_storage_block_size), info.max_shared_memory,
      info.max_invocations, info.max_group_count[0], info.max_group_count[1],
      info.max_group_count[2], info.max_storage_bindings, info.max_compute_storage_blocks);
  EXPECT_GE(major * 10 + minor, 45);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  EXPECT_FALSE(info.vendor.empty());
  EXPECT_GE(info.max_invocations, 1024);
  EXPECT_GE(info.max_shared_memory, 32768);
  EXPECT_GE(info.max_group_count[0], 65535);
  EXPECT_GE(info.max_storage_block_size, int64_t(1) << 24);
  if (info.renderer.find("llvmpipe") != std::string::npos) {
    EXPECT_TRUE(info.is_software());
  }
}

TEST_F(GlContextTest, GlErrorBecomesRuntimeError) {
  Buffer buffer(16);
  // Reading past the end of a buffer is GL_INVALID_VALUE.
  uint32_t out[8];
  glGetNamedBufferSubData(buffer.id(), 0, 32, out);
  try {
    throw_gl_errors("reading past the end");
    FAIL() << "no error reported";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("reading past the end: "), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(throw_gl_errors("after the error was reported"));
}

TEST_F(GlContextTest, BufferRoundTrip) {
  std::vector<uint32_t> data = {1, 2, 3, 4, 5};
  Buffer buffer = Buffer::from_vector(data);
  EXPECT_EQ(buffer.read<uint32_t>(5), data);
  buffer.fill_u32(7u, 4, 8);
  EXPECT_EQ(buffer.read<uint32_t>(5), (std::vector<uint32_t>{1, 7, 7, 4, 5}));
}

}  // namespace
}  // namespace caustics::gl
