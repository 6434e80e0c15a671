# The CPU reference of all four passes.
file(GLOB CPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(caustics_cpu STATIC ${CPU_SOURCES})
target_link_libraries(caustics_cpu PUBLIC caustics_core Threads::Threads
                      PRIVATE caustics_warnings caustics_options)
