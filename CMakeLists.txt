cmake_minimum_required(VERSION 3.25)
project(caustics VERSION 0.1.0 LANGUAGES C CXX)

# Real-time caustics by GPU photon mapping: shared C++/GLSL optics (src/shared), the scene model
# (src/core), the CPU reference pipeline (src/cpu), the OpenGL compute pipeline (src/gl), the
# OpenCL sort engine (src/cl) and its handover from GL (src/interop), the Renderer interface over
# them all (src/render), the options (src/cli), the CLI (apps), the viewer (src/view) and the
# tests. docs/architecture.md draws the layers.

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
option(CAUSTICS_WITH_VIEWER "Build the interactive viewer, caustics-view (needs GLFW and Dear ImGui)" ON)
option(CAUSTICS_SLOW_TESTS "Add the sanitizer and fuzz runs to the tests (label slow)" ON)
option(CAUSTICS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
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
# The GL-OpenCL handover (--sort-engine opencl with the GL backend): where both exist.
if(TARGET caustics_gl AND TARGET caustics_cl)
  add_subdirectory(src/interop)
endif()
# The Renderer interface over every backend, and the command line's options.
add_subdirectory(src/render)
add_subdirectory(src/cli)
add_subdirectory(apps)
# The viewer (src/view): only where its libraries are; `caustics view` says when it is missing.
if(CAUSTICS_WITH_VIEWER AND TARGET caustics_gl)
  find_package(glfw3 3.3 QUIET)
  find_library(IMGUI_LIBRARY imgui)
  find_library(IMGUI_STB_LIBRARY NAMES libstb.a stb)  # ImGui's font rasteriser (Debian: libstb-dev)
  find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
  if(glfw3_FOUND AND IMGUI_LIBRARY AND IMGUI_STB_LIBRARY AND IMGUI_INCLUDE_DIR)
    add_subdirectory(src/view)
  else()
    message(STATUS "caustics-view not built: GLFW 3.3 or Dear ImGui missing (libglfw3-dev, libimgui-dev)")
  endif()
endif()

if(CAUSTICS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CAUSTICS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
