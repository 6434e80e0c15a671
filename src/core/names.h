// Every choice the renderer offers by name, one table each: the words a scene file, the command
// line, the viewer's panel, the bench and the JSON reports read and write. A table parses (with
// an InputError that lists the choices), prints, and lists its names for --help and the panel,
// so that a new choice is one line here, in the one place every front end reads it from.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "shared/grid.h"
#include "shared/types.h"

namespace caustics {

// Which renderer runs the frame (core/renderer.h): the CPU reference, the GL compute pipeline,
// or `automatic`, the GL one on a hardware GPU and the CPU reference elsewhere.
enum class Backend : uint32_t { automatic, cpu, gl };

// The sort of pass 2, on the GL and the OpenCL engine alike:
//   counting: a histogram of voxel keys, a prefix sum, a scatter (voxel map only; the fastest);
//   radix:    LSD radix sort of (key, index) pairs (the paper's "better choice"), stable;
//   bitonic:  the paper's sort, O(n log^2 n).
enum class SortMethod : uint32_t { counting, radix, bitonic };

// The sort a gather uses unless told otherwise: counting for the voxel map (the fastest), radix
// for the lexicographic one (counting sorts voxels only).
inline SortMethod default_sort(uint gather) {
  return gather == GATHER_LEXICOGRAPHIC ? SortMethod::radix : SortMethod::counting;
}

// Who runs passes 2 and 3: the backend itself, or the OpenCL engine (src/cl), which with the GL
// backend takes the map through a handover (src/interop).
enum class SortEngine : uint32_t { native, opencl };

// How the GL backend hands the photon map to OpenCL and back (docs/opencl.md).
enum class HandoverPath : uint32_t { automatic, gl_sharing, external_memory, staged };
// How the external-memory handover waits: exported semaphores, or glFinish / clFinish.
enum class HandoverSync : uint32_t { automatic, semaphores, finish };

template <class T>
struct NameEntry {
  T value;
  const char* name;
};

template <class T, size_t N>
struct NameTable {
  const char* what;  // "gather", "sort": the choice, as errors name it
  std::array<NameEntry<T>, N> entries;

  // The name of `value`, "?" for a value outside the table.
  const char* name(T value) const {
    for (const NameEntry<T>& e : entries)
      if (e.value == value) return e.name;
    return "?";
  }
  bool contains(std::string_view name) const {
    for (const NameEntry<T>& e : entries)
      if (name == e.name) return true;
    return false;
  }
  // The value named `name`; InputError "unknown sort 'x' (counting, radix, bitonic)".
  T parse(std::string_view name) const {
    for (const NameEntry<T>& e : entries)
      if (name == e.name) return e.value;
    throw InputError(
        one_line("unknown " + std::string(what) + " '" + std::string(name) + "' (" + list() + ")"));
  }
  std::vector<T> values() const {
    std::vector<T> out;
    for (const NameEntry<T>& e : entries) out.push_back(e.value);
    return out;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const NameEntry<T>& e : entries) out.push_back(e.name);
    return out;
  }
  // "counting, radix, bitonic"
  std::string list(const char* separator = ", ") const {
    std::string out;
    for (const NameEntry<T>& e : entries)
      out += (out.empty() ? "" : separator) + std::string(e.name);
    return out;
  }
};

namespace names {

inline constexpr NameTable<uint, 2> kernels{
    "kernel", {{{KERNEL_LINEAR, "linear"}, {KERNEL_SMOOTHSTEP, "smoothstep"}}}};
inline constexpr NameTable<uint, 4> gathers{"gather method",
                                            {{{GATHER_BRUTE, "brute"},
                                              {GATHER_LEXICOGRAPHIC, "lexicographic"},
                                              {GATHER_VOXEL, "voxel"},
                                              {GATHER_NONE, "none"}}}};
inline constexpr NameTable<uint, 3> grid_modes{
    "grid", {{{GRID_PHOTONS, "photons"}, {GRID_BOUNDS, "bounds"}, {GRID_HASHED, "hashed"}}}};
inline constexpr NameTable<Backend, 3> backends{
    "backend", {{{Backend::automatic, "auto"}, {Backend::cpu, "cpu"}, {Backend::gl, "gl"}}}};
inline constexpr NameTable<SortMethod, 3> sorts{"sort",
                                                {{{SortMethod::counting, "counting"},
                                                  {SortMethod::radix, "radix"},
                                                  {SortMethod::bitonic, "bitonic"}}}};
inline constexpr NameTable<SortEngine, 2> sort_engines{
    "sort engine", {{{SortEngine::native, "native"}, {SortEngine::opencl, "opencl"}}}};
inline constexpr NameTable<HandoverPath, 4> handovers{
    "handover",
    {{{HandoverPath::automatic, "auto"},
      {HandoverPath::gl_sharing, "gl_sharing"},
      {HandoverPath::external_memory, "external_memory"},
      {HandoverPath::staged, "staged"}}}};
inline constexpr NameTable<HandoverSync, 3> handover_syncs{
    "handover sync",
    {{{HandoverSync::automatic, "auto"},
      {HandoverSync::semaphores, "semaphores"},
      {HandoverSync::finish, "finish"}}}};

}  // namespace names

inline const char* name_of(Backend v) {
  return names::backends.name(v);
}
inline const char* name_of(SortMethod v) {
  return names::sorts.name(v);
}
inline const char* name_of(SortEngine v) {
  return names::sort_engines.name(v);
}
inline const char* name_of(HandoverPath v) {
  return names::handovers.name(v);
}
inline const char* name_of(HandoverSync v) {
  return names::handover_syncs.name(v);
}

}  // namespace caustics
