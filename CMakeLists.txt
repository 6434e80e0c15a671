cmake_minimum_required(VERSION 3.25)
project(caustics VERSION 0.1.0 LANGUAGES C CXX)

# Real-time caustics by GPU photon mapping: shared C++/GLSL optics (src/shared), the scene model
# (src/core), the CPU reference pipeline (src/cpu), the OpenGL compute pipeline (src/gl), the CLI
# (apps) and the tests.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CAUSTICS_BUILD_TESTS "Build the test suite" ON)
option(CAUSTICS_WITH_GL "Build the OpenGL backend (needs EGL and glad)" ON)
option(CAUSTICS_WITH_OPENCL "Build the OpenCL sort engine (needs the OpenCL loader and C++ bindings)" ON)
option(CAUSTICS_NATIVE "Optimise for this CPU (-march=native); off for binaries that travel" OFF)

include(cmake/Warnings.cmake)
include(cmake/EmbedFiles.cmake)

find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

add_subdirectory(src/shared)
add_subdirectory(src/core)
add_subdirectory(src/cpu)
if(CAUSTICS_WITH_GL)
  add_subdirectory(src/gl)
endif()
if(CAUSTICS_WITH_OPENCL)
  add_subdirectory(src/cl)
endif()
add_subdirectory(apps)

if(CAUSTICS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
