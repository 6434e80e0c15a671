// The common subset of C++20 and GLSL 4.50 that every file in src/shared/ is written in.
//
// Files in src/shared/ compile twice: as C++ (the CPU reference, the host side of the GPU
// passes, the tests) and as GLSL (pasted into compute and fragment shaders by the GL shader
// loader, which defines GLSL before including them). The rules of the subset:
//   - types: float, int, uint, bool, vec2/3/4, ivec*, uvec*, mat3; structs of those; fixed-size
//     local arrays. No pointers, references, templates, recursion, `auto` or `unsigned`.
//   - float literals carry the f suffix (1.0f): GLSL accepts it and glm needs it, since a double
//     does not mix with a float vector in C++.
//   - out/inout parameters are written OUT(T) / INOUT(T); they never alias another argument.
//   - structs are built with initializer lists in declarations (`Ray r = {o, d, 0.0f, 1e30f};`),
//     which GLSL 4.20+ and C++ aggregates both accept; no constructors.
//   - no swizzles beyond .x/.y/.z/.w; vec3(v4) and vec4(v3, w) for conversions.
//   - every function is declared INLINE (C++ inline: the headers are included by many units).
//   - file-scope constants are CONST (constexpr in C++, const in GLSL).
//   - scene buffers are reached through the accessor macros below (SHAPE(i), PHOTON(i), ...),
//     and a function that uses them takes SCENE_IN as its first parameter and is called with
//     SCENE as its first argument. In C++ these expand to a `const SceneBuffers&` parameter; in
//     GLSL to nothing, the macros naming shader storage blocks instead (src/gl/shaders/).
#ifndef CAUSTICS_SHARED_PRELUDE_H
#define CAUSTICS_SHARED_PRELUDE_H

#ifndef GLSL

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
using glm::floatBitsToInt;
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
using glm::intBitsToFloat;
using glm::uintBitsToFloat;
using glm::cos;
using glm::sin;
}  // namespace caustics

#define CONST constexpr
#define OUT(T) T&
#define INOUT(T) T&
#define INLINE inline  // shared functions live in headers
#define CAUSTICS_BEGIN namespace caustics {
#define CAUSTICS_END }

#else  // GLSL

#define CONST const
#define OUT(T) out T
#define INOUT(T) inout T
#define INLINE
#define CAUSTICS_BEGIN
#define CAUSTICS_END

#endif  // GLSL

#endif  // CAUSTICS_SHARED_PRELUDE_H
