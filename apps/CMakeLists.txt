# The command-line tool: caustics render | bench (| view, later).
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT TARGET caustics_gl)
  list(FILTER APP_SOURCES EXCLUDE REGEX "/[^/]*_gl\\.cpp$")
endif()
add_executable(caustics ${APP_SOURCES})
target_include_directories(caustics PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics PRIVATE caustics_cpu CLI11::CLI11 nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
if(TARGET caustics_gl)
  target_link_libraries(caustics PRIVATE caustics_gl)
  target_compile_definitions(caustics PRIVATE CAUSTICS_HAVE_GL=1)
endif()
