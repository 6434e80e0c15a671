# The handover between the GL passes (1 and 4) and the OpenCL engine (passes 2 and 3), the
# paper's division of the work: --sort-engine opencl with the GL backend. Three paths (see
# docs/opencl.md): cl_khr_gl_sharing, memory shared through opaque fds (allocated by Vulkan,
# imported by GL and OpenCL), and a staged copy through the host. The Vulkan loader is opened at
# run time (dlopen), so the binary does not need it where that path is not taken.
find_package(OpenCL REQUIRED)
find_path(VULKAN_INCLUDE_DIR vulkan/vulkan.h DOC "Vulkan headers (Debian: libvulkan-dev)" REQUIRED)

file(GLOB INTEROP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(caustics_interop STATIC ${INTEROP_SOURCES})
target_include_directories(caustics_interop PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(caustics_interop SYSTEM PRIVATE ${VULKAN_INCLUDE_DIR})
target_link_libraries(caustics_interop PUBLIC caustics_gl caustics_cl
                      PRIVATE OpenCL::OpenCL ${CMAKE_DL_LIBS} caustics_warnings caustics_options)
