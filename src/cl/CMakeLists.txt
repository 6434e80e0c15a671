# The OpenCL engine of passes 2 and 3 (the paper's division of the work: GLSL traces and renders,
# OpenCL sorts and builds the voxel array). It links only the ICD loader (libOpenCL), so whatever
# driver is installed runs it: NVIDIA's on the GPU machine, PoCL's CPU device in CI.
find_package(OpenCL REQUIRED)
find_path(OPENCL_CLHPP_INCLUDE_DIR CL/opencl.hpp
          DOC "Khronos OpenCL C++ bindings (Debian: opencl-clhpp-headers)" REQUIRED)

# The kernels and the shared headers they include, embedded by their path under src/
# ("cl/kernels/radix.cl", "shared/voxel.h"), so that the binary runs from anywhere.
file(GLOB KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl)
set(KERNEL_SHARED_HEADERS ${PROJECT_SOURCE_DIR}/src/shared/prelude.h
    ${PROJECT_SOURCE_DIR}/src/shared/types.h ${PROJECT_SOURCE_DIR}/src/shared/hash.h
    ${PROJECT_SOURCE_DIR}/src/shared/voxel.h)
caustics_embed_files(${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp
  ROOT ${PROJECT_SOURCE_DIR}/src NAMESPACE caustics::cl::detail SYMBOL embedded_kernels
  FILES ${KERNEL_FILES} ${KERNEL_SHARED_HEADERS})

file(GLOB CL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(caustics_cl STATIC ${CL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp)
target_include_directories(caustics_cl PUBLIC ${PROJECT_SOURCE_DIR}/src)
# The C headers at 3.0, for the entry points the GL handover imports memory with
# (clCreateBufferWithProperties); the engine itself calls only 1.2 (cl/clhpp.h).
target_compile_definitions(caustics_cl PUBLIC CL_TARGET_OPENCL_VERSION=300)
target_include_directories(caustics_cl SYSTEM PRIVATE ${OPENCL_CLHPP_INCLUDE_DIR})
target_link_libraries(caustics_cl PUBLIC caustics_core PRIVATE OpenCL::OpenCL caustics_warnings
                      caustics_options)
