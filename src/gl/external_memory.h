// Memory and semaphores that GL imports from another API (GL_EXT_memory_object_fd,
// GL_EXT_semaphore_fd): the GL side of the "external memory" handover to OpenCL (docs/opencl.md).
//
// Vulkan allocates the memory and the semaphores and exports them as opaque fds
// (interop/vulkan_memory.h); GL imports an fd of each, as OpenCL does another. Sharing is only
// possible on the same device, driven by the same driver: compare device_uuid() (and
// driver_uuid()) with the exporter's before importing anything. Everything here needs a current
// context whose entry points load_gl() loaded.
#pragma once

#include <glad/gl.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>

#include "gl/objects.h"

namespace caustics::gl {

// Whether the current context imports memory from opaque fds (GL_EXT_memory_object and
// GL_EXT_memory_object_fd).
bool has_external_memory();
// Whether the current context imports semaphores from opaque fds (GL_EXT_semaphore and
// GL_EXT_semaphore_fd).
bool has_external_semaphores();

// A UUID as GL gives it (GL_UUID_SIZE_EXT bytes, the size of Vulkan's and OpenCL's).
using Uuid = std::array<uint8_t, GL_UUID_SIZE_EXT>;

// The UUID of the context's (first) device, GL_DEVICE_UUID_EXT: the VkPhysicalDeviceIDProperties::
// deviceUUID and CL_DEVICE_UUID_KHR of the same device. Empty where neither GL_EXT_memory_object
// nor GL_EXT_semaphore is offered, or the context reports no device (GL_NUM_DEVICE_UUIDS_EXT).
std::optional<Uuid> device_uuid();
// The UUID of the driver, GL_DRIVER_UUID_EXT (Vulkan's driverUUID): opaque fds are only meant to
// pass between the same device and driver. Empty where device_uuid() is.
std::optional<Uuid> driver_uuid();

namespace detail {
struct MemoryObjectTraits {
  static void destroy(GLuint id) { glDeleteMemoryObjectsEXT(1, &id); }
};
struct SemaphoreTraits {
  static void destroy(GLuint id) { glDeleteSemaphoresEXT(1, &id); }
};
}  // namespace detail

// A GL memory object (glCreateMemoryObjectsEXT); Buffer::over_memory() puts buffers on it. It
// must outlive the buffers over it.
using MemoryObject = Object<detail::MemoryObjectTraits>;

// Imports `size` bytes (the exporter's allocation size, not the size asked of it) from the
// opaque fd `fd` (glImportMemoryFdEXT). `dedicated` must say whether the exporter made a dedicated
// allocation (VulkanExporter::Memory::dedicated()): it sets GL_DEDICATED_MEMORY_OBJECT_EXT. The
// fd is taken over in every case: GL owns it once imported, and it is closed here if the import
// fails. Throws RuntimeError (with the GL error) where GL reports that the import failed (Mesa
// does not: buffer_over() then does) or the context lacks has_external_memory().
MemoryObject import_memory_fd(int fd, uint64_t size, bool dedicated = false);

// A buffer of `bytes` on `memory` from `offset` on (Buffer::over_memory), checked: throws
// RuntimeError where GL refuses it. Mesa reports a failed import only here (glImportMemoryFdEXT
// sets no error; the buffer then gets GL_OUT_OF_MEMORY), as it does memory too small for the
// buffer (llvmpipe needs 48 bytes past its end: interop::VulkanExporter::kImportSlack). Mesa's
// llvmpipe ignores `offset` (llvmpipe_resource_from_memobj puts every buffer at the memory's
// start), so a non-zero offset is refused there rather than alias the start: one allocation per
// buffer.
Buffer buffer_over(const MemoryObject& memory, size_t bytes, uint64_t offset = 0);

// A GL semaphore (glGenSemaphoresEXT).
using Semaphore = Object<detail::SemaphoreTraits>;

// Imports a semaphore from the opaque fd `fd` (glImportSemaphoreFdEXT), taking the fd over as
// import_memory_fd() does. Throws RuntimeError where the import fails or the context lacks
// has_external_semaphores().
Semaphore import_semaphore_fd(int fd);

// Signals `semaphore` once the GL commands issued so far are done (glSignalSemaphoreEXT), with
// `buffers` (GL names) made available to the other API. A signal is flushed like any command:
// glFlush() before another API waits on it from this thread.
void signal(const Semaphore& semaphore, std::initializer_list<GLuint> buffers = {});
// Makes the GL commands issued after it wait, on the GPU, until `semaphore` is signalled
// (glWaitSemaphoreEXT), with `buffers` (GL names) made visible to GL.
void wait(const Semaphore& semaphore, std::initializer_list<GLuint> buffers = {});

}  // namespace caustics::gl
