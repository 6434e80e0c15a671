// The memory-sharing primitives of the external-memory handover: Vulkan allocates exportable
// memory (interop/vulkan_memory.h), GL imports fds of it (gl/external_memory.h). Two GL imports of
// one allocation must be the same bytes, which proves the fds share memory (a copy would not see
// the other's writes). Without a GPU this runs on Mesa: lavapipe exports, llvmpipe imports.
//
// Where Vulkan or the GL extensions are missing the tests skip, saying why, except where the
// pair is expected: under CI or CAUSTICS_REQUIRE_INTEROP, and under CAUSTICS_REQUIRE_GL when GL is
// Mesa's llvmpipe (tools/deps.txt installs lavapipe beside it), where they fail instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "gl/external_memory.h"
#include "gl_testing.h"
#include "interop/vulkan_memory.h"

namespace caustics::interop {
namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20;

bool env(const char* name) {
  return std::getenv(name) != nullptr;
}

// Whether the missing Vulkan/GL pair is a failure here rather than a skip.
bool interop_required(const gl::DeviceInfo& gl_device) {
  if (env("CI") || env("CAUSTICS_REQUIRE_INTEROP")) return true;
  return env("CAUSTICS_REQUIRE_GL") && gl_device.renderer.find("llvmpipe") != std::string::npos;
}

std::vector<uint32_t> pattern(size_t count, uint32_t seed) {
  std::vector<uint32_t> values(count);
  for (size_t i = 0; i < count; ++i) values[i] = uint32_t(i) * 2654435761u ^ seed;
  return values;
}

TEST(InteropMemory, UuidHexIsTheUsualForm) {
  Uuid uuid = {0x6d, 0x65, 0x73, 0x61, 0x32, 0x32, 0x2e, 0x33,
               0x2e, 0x36, 0x00, 0x00, 0x00, 0x00, 0x00, 0xff};
  EXPECT_EQ(uuid_hex(uuid), "6d657361-3232-2e33-2e36-0000000000ff");
}

TEST(InteropMemory, UnknownUuidIsRefusedNamingItAndTheDevices) {
  Uuid made_up = {0xde, 0xad, 0xbe, 0xef, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  std::string reason;
  std::unique_ptr<VulkanExporter> exporter = VulkanExporter::try_create(made_up, &reason);
  EXPECT_EQ(exporter, nullptr);
  EXPECT_FALSE(reason.empty());
  EXPECT_EQ(reason.find('\n'), std::string::npos) << reason;
  if (reason.rfind("no Vulkan device with UUID", 0) != 0) {
    // No loader or no driver: the reason says which, and there is nothing to list.
    if (env("CI") || env("CAUSTICS_REQUIRE_INTEROP")) FAIL() << reason;
    GTEST_SKIP() << reason;
  }
  EXPECT_NE(reason.find(uuid_hex(made_up)), std::string::npos) << reason;
  EXPECT_NE(reason.find(" among ["), std::string::npos) << reason;
  EXPECT_EQ(reason.back(), ']') << reason;
}

// GL's context, its device's UUID, and the Vulkan exporter on the same device.
class InteropMemoryTest : public gl::testing::GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    std::string why;
    if (!gl::has_external_memory()) {
      why = "GL (" + device().summary() + ") lacks GL_EXT_memory_object_fd";
    } else if (std::optional<gl::Uuid> uuid = gl::device_uuid(); !uuid) {
      why = "GL (" + device().summary() + ") reports no GL_DEVICE_UUID_EXT";
    } else {
      gl_uuid_ = *uuid;
      exporter_ = VulkanExporter::try_create(gl_uuid_, &why);
    }
    if (!exporter_) {
      if (interop_required(device())) FAIL() << why;
      GTEST_SKIP() << why;
    }
  }

  // Two GL buffers of `bytes` over two imports (two fds) of one allocation of `memory`.
  struct TwoViews {
    gl::MemoryObject memory_a, memory_b;
    gl::Buffer a, b;
  };
  static TwoViews two_views(const VulkanExporter::Memory& memory, size_t bytes) {
    TwoViews views;
    int fd_a = memory.export_fd();
    int fd_b = memory.export_fd();
    EXPECT_NE(fd_a, fd_b) << "export_fd() gives a new fd each call";
    views.memory_a = gl::import_memory_fd(fd_a, memory.size(), memory.dedicated());
    views.memory_b = gl::import_memory_fd(fd_b, memory.size(), memory.dedicated());
    views.a = gl::buffer_over(views.memory_a, bytes);
    views.b = gl::buffer_over(views.memory_b, bytes);
    return views;
  }

  gl::Uuid gl_uuid_{};
  std::unique_ptr<VulkanExporter> exporter_;
};

TEST_F(InteropMemoryTest, GlAndVulkanAgreeOnTheDriver) {
  std::optional<gl::Uuid> gl_driver = gl::driver_uuid();
  ASSERT_TRUE(gl_driver.has_value());
  std::cout << "GL " << device().summary() << ": device " << uuid_hex(gl_uuid_) << ", driver "
            << uuid_hex(*gl_driver) << "; Vulkan " << exporter_->device_name() << ": driver "
            << uuid_hex(exporter_->driver_uuid()) << "\n";
  EXPECT_EQ(uuid_hex(*gl_driver), uuid_hex(exporter_->driver_uuid()))
      << "opaque fds are only meant to pass between the same driver";
}

TEST_F(InteropMemoryTest, TwoGlImportsOfOneAllocationAreTheSameBytes) {
  std::unique_ptr<VulkanExporter::Memory> memory = exporter_->allocate(kMiB);
  ASSERT_GE(memory->size(), kMiB);
  std::cout << "1 MiB asked, " << memory->size() << " bytes allocated"
            << (memory->dedicated() ? " (dedicated)" : "") << " on " << exporter_->device_name()
            << "\n";
  ASSERT_GE(memory->size(), kMiB + VulkanExporter::kImportSlack);
  TwoViews views = two_views(*memory, kMiB);  // the size asked for fits, whatever the driver

  // A copy from an ordinary buffer into A is seen through B...
  std::vector<uint32_t> expected = pattern(kMiB / 4, 0x5bd1e995u);
  gl::Buffer source = gl::Buffer::from_vector(expected);
  gl::copy_buffer(source, 0, views.a, 0, kMiB);
  glFinish();
  EXPECT_EQ(views.b.read_all<uint32_t>(), expected);

  // ...and a clear of part of B through A.
  views.b.fill_u32(0xcafef00du, 4096, 8192);
  glFinish();
  std::fill(expected.begin() + 1024, expected.begin() + 3072, 0xcafef00du);
  EXPECT_EQ(views.a.read_all<uint32_t>(), expected);
}

TEST_F(InteropMemoryTest, BufferAtAnOffsetStartsThereOrIsRefused) {
  std::unique_ptr<VulkanExporter::Memory> memory = exporter_->allocate(kMiB);
  TwoViews views = two_views(*memory, kMiB);
  std::vector<uint32_t> expected = pattern(kMiB / 4, 0x9e3779b9u);
  gl::Buffer source = gl::Buffer::from_vector(expected);
  gl::copy_buffer(source, 0, views.a, 0, kMiB);
  glFinish();
  const size_t offset = 256 * 1024, bytes = 64 * 1024;
  std::vector<uint32_t> from_offset(expected.begin() + offset / 4,
                                    expected.begin() + (offset + bytes) / 4);
  if (device().renderer.find("llvmpipe") != std::string::npos) {
    EXPECT_THROW(gl::buffer_over(views.memory_b, bytes, offset), RuntimeError);
    // What the refusal guards against (told, not checked: a later Mesa may honour the offset).
    gl::Buffer raw = gl::Buffer::over_memory(views.memory_b.id(), bytes, offset);
    gl::throw_gl_errors("an unchecked buffer at an offset");
    bool honoured = raw.read_all<uint32_t>() == from_offset;
    std::cout << "llvmpipe " << (honoured ? "honours" : "ignores") << " the offset of "
              << "glNamedBufferStorageMemEXT\n";
    return;
  }
  gl::Buffer window = gl::buffer_over(views.memory_b, bytes, offset);
  EXPECT_EQ(window.read_all<uint32_t>(), from_offset);
}

TEST_F(InteropMemoryTest, MemoryOutlivesTheExporter) {
  std::unique_ptr<VulkanExporter::Memory> memory = exporter_->allocate(64 * 1024);
  exporter_.reset();  // the memory keeps the Vulkan device
  TwoViews views = two_views(*memory, 64 * 1024);
  views.a.fill_u32(0x12345678u);
  glFinish();
  EXPECT_EQ(views.b.read_all<uint32_t>(), std::vector<uint32_t>(16 * 1024, 0x12345678u));
}

TEST_F(InteropMemoryTest, SemaphoreImportsAndSignals) {
  if (!exporter_->has_semaphores() || !gl::has_external_semaphores()) {
    GTEST_SKIP() << "semaphores are optional: Vulkan " << exporter_->device_name()
                 << (exporter_->has_semaphores() ? " exports them" : " does not export them")
                 << ", GL "
                 << (gl::has_external_semaphores() ? "imports them" : "does not import them");
  }
  std::unique_ptr<VulkanExporter::Memory> memory = exporter_->allocate(4096);
  TwoViews views = two_views(*memory, 4096);
  std::unique_ptr<VulkanExporter::Semaphore> semaphore = exporter_->create_semaphore();
  gl::Semaphore imported = gl::import_semaphore_fd(semaphore->export_fd());
  ASSERT_TRUE(imported);
  // GL signals, then waits on its own signal: a pair that must complete.
  views.a.fill_u32(7u);
  gl::signal(imported, {views.a.id()});
  gl::wait(imported, {views.b.id()});
  glFinish();
  gl::throw_gl_errors("signalling and waiting on an imported semaphore");
  EXPECT_EQ(views.b.read_all<uint32_t>(), std::vector<uint32_t>(1024, 7u));
}

}  // namespace
}  // namespace caustics::interop
