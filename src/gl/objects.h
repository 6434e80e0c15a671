// RAII owners of GL objects, and the few buffer operations the passes use.
//
// Every object is created with the direct-state-access calls of GL 4.5 (glCreate*), so none of
// them depends on, or changes, what is bound. Objects must be destroyed while their context is
// current, which the owners of these (the passes, the renderer) guarantee by living inside it.
#pragma once

#include <glad/gl.h>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace caustics::gl {

// A moveable, non-copyable GL name that `Traits::destroy` deletes.
template <class Traits>
class Object {
 public:
  Object() = default;
  explicit Object(GLuint id) : id_(id) {}
  ~Object() { reset(); }
  Object(Object&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  Object& operator=(Object&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ != 0) Traits::destroy(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

namespace detail {
struct BufferTraits {
  static void destroy(GLuint id) { glDeleteBuffers(1, &id); }
};
struct ShaderTraits {
  static void destroy(GLuint id) { glDeleteShader(id); }
};
struct ProgramTraits {
  static void destroy(GLuint id) { glDeleteProgram(id); }
};
struct QueryTraits {
  static void destroy(GLuint id) { glDeleteQueries(1, &id); }
};
struct TextureTraits {
  static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct VertexArrayTraits {
  static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};
struct FramebufferTraits {
  static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};
}  // namespace detail

using ShaderObject = Object<detail::ShaderTraits>;
using Program = Object<detail::ProgramTraits>;
using Query = Object<detail::QueryTraits>;
using Texture = Object<detail::TextureTraits>;
using VertexArray = Object<detail::VertexArrayTraits>;
using Framebuffer = Object<detail::FramebufferTraits>;

// An immutable-storage buffer (glNamedBufferStorage) of a fixed size in bytes.
class Buffer {
 public:
  Buffer() = default;
  // Storage of `bytes` (at least 4, so that an empty array still binds), initialised from `data`
  // if given. Dynamic storage allows glNamedBufferSubData updates (the frame block, counters).
  explicit Buffer(size_t bytes, const void* data = nullptr) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    object_ = Object<detail::BufferTraits>(id);
    size_ = bytes < 4 ? 4 : bytes;
    glNamedBufferStorage(id, GLsizeiptr(size_), data, GL_DYNAMIC_STORAGE_BIT);
  }
  template <class T>
  static Buffer from_vector(const std::vector<T>& v) {
    return Buffer(v.size() * sizeof(T), v.empty() ? nullptr : v.data());
  }
  // A buffer whose storage is `bytes` of an imported memory object from `offset` on
  // (glNamedBufferStorageMemEXT, GL_EXT_memory_object; see gl/external_memory.h). Such storage
  // has no GL_DYNAMIC_STORAGE_BIT, so upload() is not for it: fill it with fill_u32(), a copy or
  // a shader. The buffer does not own the memory object: keep that alive as long as the buffer.
  // Unchecked, as the rest of Buffer: gl::buffer_over() is the checked form, and says what
  // drivers make of it (Mesa's llvmpipe ignores `offset`).
  static Buffer over_memory(GLuint memory_object, size_t bytes, uint64_t offset = 0) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    Buffer buffer;
    buffer.object_ = Object<detail::BufferTraits>(id);
    buffer.size_ = bytes;
    glNamedBufferStorageMemEXT(id, GLsizeiptr(bytes), memory_object, GLuint64(offset));
    return buffer;
  }

  GLuint id() const { return object_.id(); }
  size_t size() const { return size_; }
  explicit operator bool() const { return bool(object_); }

  // Needs dynamic storage: not for a buffer over_memory().
  void upload(const void* data, size_t bytes, size_t offset = 0) {
    glNamedBufferSubData(id(), GLintptr(offset), GLsizeiptr(bytes), data);
  }
  // Fills the whole buffer with one 32-bit value.
  void fill_u32(uint32_t value) {
    glClearNamedBufferData(id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &value);
  }
  void fill_u32(uint32_t value, size_t offset, size_t bytes) {
    glClearNamedBufferSubData(id(), GL_R32UI, GLintptr(offset), GLsizeiptr(bytes), GL_RED_INTEGER,
                              GL_UNSIGNED_INT, &value);
  }
  void bind_storage(GLuint binding) const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, id());
  }
  void bind_uniform(GLuint binding) const { glBindBufferBase(GL_UNIFORM_BUFFER, binding, id()); }

  // Reads `count` elements from element `first` on (a synchronising read: tests, not frames).
  template <class T>
  std::vector<T> read(size_t count, size_t first = 0) const {
    std::vector<T> out(count);
    if (count > 0) {
      glGetNamedBufferSubData(id(), GLintptr(first * sizeof(T)), GLsizeiptr(count * sizeof(T)),
                              out.data());
    }
    return out;
  }
  template <class T>
  std::vector<T> read_all() const {
    return read<T>(size_ / sizeof(T));
  }

 private:
  Object<detail::BufferTraits> object_;
  size_t size_ = 0;
};

// Copies `bytes` between buffers on the GPU (no round trip through the host).
inline void copy_buffer(const Buffer& from, size_t from_offset, const Buffer& to, size_t to_offset,
                        size_t bytes) {
  glCopyNamedBufferSubData(from.id(), to.id(), GLintptr(from_offset), GLintptr(to_offset),
                           GLsizeiptr(bytes));
}

}  // namespace caustics::gl
