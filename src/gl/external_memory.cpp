#include "gl/external_memory.h"

#include <unistd.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "gl/context.h"

namespace caustics::gl {

namespace {

// The UUID `which` (GL_DEVICE_UUID_EXT, GL_DRIVER_UUID_EXT) of device 0, where GL tells it.
std::optional<Uuid> query_uuid(GLenum which) {
  if (!GLAD_GL_EXT_memory_object && !GLAD_GL_EXT_semaphore) return std::nullopt;
  Uuid uuid{};
  if (which == GL_DEVICE_UUID_EXT) {
    GLint devices = 0;
    glGetIntegerv(GL_NUM_DEVICE_UUIDS_EXT, &devices);
    if (devices < 1) return std::nullopt;
    glGetUnsignedBytei_vEXT(GL_DEVICE_UUID_EXT, 0, uuid.data());
  } else {
    glGetUnsignedBytevEXT(which, uuid.data());
  }
  if (glGetError() != GL_NO_ERROR) return std::nullopt;
  return uuid;
}

// GL's error after an import, or an empty string; clears it (and what the debug callback
// recorded) so that the caller's throw names the import.
std::string import_error() {
  try {
    throw_gl_errors("import");
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

bool has_external_memory() {
  return GLAD_GL_EXT_memory_object && GLAD_GL_EXT_memory_object_fd;
}

bool has_external_semaphores() {
  return GLAD_GL_EXT_semaphore && GLAD_GL_EXT_semaphore_fd;
}

std::optional<Uuid> device_uuid() {
  return query_uuid(GL_DEVICE_UUID_EXT);
}

std::optional<Uuid> driver_uuid() {
  if (!device_uuid()) return std::nullopt;
  return query_uuid(GL_DRIVER_UUID_EXT);
}

MemoryObject import_memory_fd(int fd, uint64_t size, bool dedicated) {
  if (!has_external_memory()) {
    close(fd);
    throw RuntimeError("importing memory from an fd: GL_EXT_memory_object_fd is not offered");
  }
  throw_gl_errors("before importing memory");  // so that what follows belongs to the import
  GLuint id = 0;
  glCreateMemoryObjectsEXT(1, &id);
  MemoryObject memory(id);
  if (dedicated) {
    GLint value = GL_TRUE;
    glMemoryObjectParameterivEXT(id, GL_DEDICATED_MEMORY_OBJECT_EXT, &value);
  }
  glImportMemoryFdEXT(id, GLuint64(size), GL_HANDLE_TYPE_OPAQUE_FD_EXT, fd);
  std::string error = import_error();
  if (!error.empty()) {
    close(fd);  // a failed import leaves the fd with the caller (EXT_memory_object_fd)
    throw RuntimeError("glImportMemoryFdEXT of " + std::to_string(size) + " bytes" +
                       (dedicated ? " (dedicated)" : "") + " failed: " + error);
  }
  return memory;
}

Buffer buffer_over(const MemoryObject& memory, size_t bytes, uint64_t offset) {
  if (offset != 0) {
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (renderer != nullptr && std::string(renderer).find("llvmpipe") != std::string::npos)
      throw RuntimeError("a GL buffer at offset " + std::to_string(offset) +
                         " into imported memory: llvmpipe ignores the offset (it would alias the "
                         "memory's start); use one allocation per buffer");
  }
  throw_gl_errors("before putting a buffer on imported memory");
  Buffer buffer = Buffer::over_memory(memory.id(), bytes, offset);
  std::string error = import_error();
  if (!error.empty())
    throw RuntimeError("glNamedBufferStorageMemEXT of " + std::to_string(bytes) +
                       " bytes at offset " + std::to_string(offset) +
                       " failed (the import failed, or the memory is too small): " + error);
  return buffer;
}

Semaphore import_semaphore_fd(int fd) {
  if (!has_external_semaphores()) {
    close(fd);
    throw RuntimeError("importing a semaphore from an fd: GL_EXT_semaphore_fd is not offered");
  }
  throw_gl_errors("before importing a semaphore");
  GLuint id = 0;
  glGenSemaphoresEXT(1, &id);
  Semaphore semaphore(id);
  glImportSemaphoreFdEXT(id, GL_HANDLE_TYPE_OPAQUE_FD_EXT, fd);
  std::string error = import_error();
  if (!error.empty()) {
    close(fd);
    throw RuntimeError("glImportSemaphoreFdEXT failed: " + error);
  }
  return semaphore;
}

void signal(const Semaphore& semaphore, std::initializer_list<GLuint> buffers) {
  // Buffers have no layouts; textures (which have) are not shared.
  std::vector<GLuint> names(buffers);
  glSignalSemaphoreEXT(semaphore.id(), GLuint(names.size()), names.data(), 0, nullptr, nullptr);
}

void wait(const Semaphore& semaphore, std::initializer_list<GLuint> buffers) {
  std::vector<GLuint> names(buffers);
  glWaitSemaphoreEXT(semaphore.id(), GLuint(names.size()), names.data(), 0, nullptr, nullptr);
}

}  // namespace caustics::gl
