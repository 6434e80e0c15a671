# The Renderer interface and its backends joined (renderer.h): the CPU reference (src/cpu), the
# GL pipeline (src/gl), and passes 2-3 by the OpenCL engine (src/cl) on either, through the
# handover for GL (src/interop). Everything above it, the CLI, the bench, the viewer and the
# equivalence tests, renders through this library only.
set(RENDER_SOURCES devices.cpp cpu_renderer.cpp progressive.cpp)
if(TARGET caustics_gl)
  list(APPEND RENDER_SOURCES gl_renderer.cpp)
endif()
add_library(caustics_render STATIC ${RENDER_SOURCES})
target_include_directories(caustics_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(caustics_render PUBLIC caustics_cpu PRIVATE caustics_warnings caustics_options)
if(TARGET caustics_gl)
  target_link_libraries(caustics_render PUBLIC caustics_gl)
  target_compile_definitions(caustics_render PRIVATE CAUSTICS_HAVE_GL=1)
endif()
if(TARGET caustics_cl)
  target_link_libraries(caustics_render PRIVATE caustics_cl)
  target_compile_definitions(caustics_render PRIVATE CAUSTICS_HAVE_OPENCL=1)
endif()
if(TARGET caustics_interop)
  target_link_libraries(caustics_render PRIVATE caustics_interop)
  target_compile_definitions(caustics_render PRIVATE CAUSTICS_HAVE_INTEROP=1)
endif()
