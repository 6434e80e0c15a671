# The command-line tool: caustics render | bench | view (which runs caustics-view, src/view).

# The scene and settings options, shared with caustics-view.
add_library(caustics_cli STATIC options.cpp)
target_include_directories(caustics_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_cli PUBLIC caustics_core CLI11::CLI11
                      PRIVATE caustics_warnings caustics_options)

file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp)
if(NOT TARGET caustics_gl)
  list(FILTER APP_SOURCES EXCLUDE REGEX "/[^/]*_gl\\.cpp$")
endif()
add_executable(caustics ${APP_SOURCES})
target_include_directories(caustics PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics PRIVATE caustics_cpu caustics_cli nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
if(TARGET caustics_gl)
  target_link_libraries(caustics PRIVATE caustics_gl)
  target_compile_definitions(caustics PRIVATE CAUSTICS_HAVE_GL=1)
endif()
if(TARGET caustics_cl)
  target_link_libraries(caustics PRIVATE caustics_cl)
  target_compile_definitions(caustics PRIVATE CAUSTICS_HAVE_OPENCL=1)
endif()
if(TARGET caustics_interop)
  target_link_libraries(caustics PRIVATE caustics_interop)
  target_compile_definitions(caustics PRIVATE CAUSTICS_HAVE_INTEROP=1)
endif()
