// The common subset of C++20 and GLSL 4.50 that every file in src/shared/ is written in, and
// of OpenCL C 1.2 that types.h and voxel.h are written in.
//
// Files in src/shared/ compile as C++ (the CPU reference, the host side of the GPU passes, the
// tests) and as GLSL (pasted into compute and fragment shaders by the GL shader loader, which
// defines GLSL before including them); types.h, hash.h and voxel.h also as OpenCL C (pasted into the
// kernels of src/cl, where the compiler defines __OPENCL_VERSION__). The rules of the subset:
//   - types: float, int, uint, bool, vec2/3/4, ivec*, uvec*, mat3; structs of those; fixed-size
//     local arrays. No pointers, references, templates, recursion, `auto` or `unsigned`.
//   - float literals carry the f suffix (1.0f): GLSL accepts it and glm needs it, since a double
//     does not mix with a float vector in C++.
//   - out/inout parameters are written OUT(T) / INOUT(T); they never alias another argument.
//   - structs are built with initializer lists in declarations (`Ray r = {o, d, 0.0f, 1e30f};`),
//     which GLSL 4.20+ and C++ aggregates both accept; no constructors.
//   - no swizzles beyond .x/.y/.z/.w; vec3(v4) and vec4(v3, w) for conversions.
//   - every function is declared INLINE (C++ inline: the headers are included by many units);
//     INLINE_ALWAYS and OUT_OF_LINE override GCC's choice where it costs the CPU reference (the
//     metaball walk inlined into every shape test, and the scene test not inlined, made pass 4
//     30% slower); GLSL and OpenCL C read both as INLINE.
//   - file-scope constants are CONST (constexpr in C++, const in GLSL).
//   - a vec3 member of a types.h struct is declared VEC3(name) (uvec3: UVEC3): OpenCL's float3
//     takes 16 bytes where std430's and C++'s vec3 take 12, so OpenCL C spells it
//     float name[3] (read with vload3(0, s.name)); every vec3 member is followed by a 4-byte
//     scalar, so all three
//     languages lay the structs out alike (types.h checks the offsets in C++, and
//     tests/cl_layout_test.cpp the OpenCL ones);
//   - scene buffers are reached through the accessor macros of types.h (SHAPE(i), PHOTON(i),
//     ...), and a function that uses them takes SCENE_IN as its first parameter and is called
//     with SCENE as its first argument. In C++ these expand to a `const SceneBuffers&`
//     parameter; in GLSL to nothing, the macros naming shader storage blocks instead
//     (src/gl/shaders/bindings.glsl).
#ifndef CAUSTICS_SHARED_PRELUDE_H
#define CAUSTICS_SHARED_PRELUDE_H

#if !defined(GLSL) && !defined(__OPENCL_VERSION__)

#define CAUSTICS_CPP 1  // the C++ build: what only C++ has (static_asserts, SceneBuffers)

#include <glm/glm.hpp>

namespace caustics {
// Types and functions of the subset, brought into the project namespace under their GLSL names.
using glm::bvec3;
using glm::ivec2;
using glm::ivec3;
using glm::ivec4;
using glm::mat3;
using glm::uint;
using glm::uvec2;
using glm::uvec3;
using glm::uvec4;
using glm::vec2;
using glm::vec3;
using glm::vec4;

using glm::abs;
using glm::ceil;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::exp;
using glm::floatBitsToUint;
using glm::floor;
using glm::fract;
using glm::inversesqrt;
using glm::length;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::pow;
using glm::sign;
using glm::smoothstep;
using glm::sqrt;
using glm::uintBitsToFloat;
using glm::cos;
using glm::sin;
}  // namespace caustics

#define CONST constexpr
#define VEC3(name) vec3 name
#define UVEC3(name) uvec3 name
#define OUT(T) T&
#define INOUT(T) T&
#define INLINE inline  // shared functions live in headers
#define INLINE_ALWAYS inline __attribute__((always_inline))
#define OUT_OF_LINE __attribute__((noinline)) inline
#define CAUSTICS_BEGIN namespace caustics {
#define CAUSTICS_END }

#elif defined(GLSL)

#define CONST const
#define VEC3(name) vec3 name
#define UVEC3(name) uvec3 name
#define OUT(T) out T
#define INOUT(T) inout T
#define INLINE
#define INLINE_ALWAYS
#define OUT_OF_LINE
#define CAUSTICS_BEGIN
#define CAUSTICS_END

#else  // OpenCL C: types.h and voxel.h only (no OUT/INOUT: nothing there writes through one)

typedef float2 vec2;
typedef float3 vec3;
typedef float4 vec4;
typedef int2 ivec2;
typedef int3 ivec3;
typedef int4 ivec4;
typedef uint2 uvec2;
typedef uint3 uvec3;
typedef uint4 uvec4;
// GLSL's constructor-style conversions (a type name followed by '(' expands, the type does not).
#define ivec3(v) convert_int3(v)
#define uvec3(v) convert_uint3(v)
#define uint(v) ((uint)(v))

#define CONST __constant
#define VEC3(name) float name[3]
#define UVEC3(name) uint name[3]
#define INLINE
#define INLINE_ALWAYS
#define OUT_OF_LINE
#define CAUSTICS_BEGIN
#define CAUSTICS_END

#endif

#endif

// Pass 4's work counters (src/cpu/pass4_work.cpp): PASS4_COUNT(counter, n) marks where pass 4
// traces a ray, reads a voxel or visits a photon. It is nothing in every build of the passes
// themselves, so the hooks cost nothing; the one unit that counts defines it before it
// includes the shared code.
#ifndef PASS4_COUNT
#define PASS4_COUNT(counter, n)
#define CAUSTICS_PASS4_UNCOUNTED 1
#endif
  // CAUSTICS_SHARED_PRELUDE_H
