# The OpenGL 4.5 compute backend: headless EGL context, a shader loader over embedded sources,
# and the four passes as compute shaders (plus the paper's rasterised variant).
#
# Only libEGL is linked: every GL entry point comes through glad's loader (generated below from
# the Khronos XML that python3-glad ships), so the binary runs where only the GL vendor-neutral
# dispatch libraries are installed (the GPU machine has no libepoxy and no GL headers).

find_package(OpenGL REQUIRED COMPONENTS EGL)
find_program(GLAD_EXECUTABLE glad REQUIRED DOC "glad 2 loader generator (Debian: python3-glad)")

# ---- The GL loader (glad 2), generated at build time --------------------------------------------
set(GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
set(GLAD_EXTENSIONS
  GL_KHR_debug GL_ARB_gpu_shader_int64 GL_ARB_shader_ballot GL_EXT_memory_object
  GL_EXT_memory_object_fd GL_EXT_semaphore GL_EXT_semaphore_fd GL_NV_shader_atomic_float
  GL_KHR_shader_subgroup)
list(JOIN GLAD_EXTENSIONS "," GLAD_EXTENSION_LIST)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h ${GLAD_DIR}/include/KHR/khrplatform.h
  COMMAND ${GLAD_EXECUTABLE} --api gl:core=4.5 --extensions ${GLAD_EXTENSION_LIST}
          --out-path ${GLAD_DIR} --quiet --reproducible c
  COMMENT "Generating the OpenGL 4.5 core loader (glad)"
  VERBATIM)
add_library(caustics_glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(caustics_glad SYSTEM PUBLIC ${GLAD_DIR}/include)
set_target_properties(caustics_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- Shader sources embedded in the binary ------------------------------------------------------
# Every file a shader may include: the shared C++/GLSL headers and the GL shaders, keyed by their
# path under src/ ("shared/types.h", "gl/shaders/bindings.glsl"). CAUSTICS_SHADER_DIR=<repo>/src
# makes the loader read the same paths from disk instead, to edit shaders without rebuilding.
file(GLOB SHADER_FILES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/shared/*.h
  ${PROJECT_SOURCE_DIR}/src/gl/shaders/*)
set(EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
caustics_embed_files(${EMBEDDED_CPP} ROOT ${PROJECT_SOURCE_DIR}/src
  NAMESPACE caustics::gl::detail SYMBOL embedded_sources FILES ${SHADER_FILES})

# ---- The backend ---------------------------------------------------------------------------------
file(GLOB GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(caustics_gl STATIC ${GL_SOURCES} ${EMBEDDED_CPP})
target_include_directories(caustics_gl PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(caustics_gl PUBLIC caustics_core caustics_glad OpenGL::EGL
                      PRIVATE caustics_warnings caustics_options)
