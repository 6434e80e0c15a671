# The command-line tool: caustics render | bench | chart | view (which runs caustics-view,
# src/view). It renders through the Renderer interface (src/render) only.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(caustics ${APP_SOURCES})
target_include_directories(caustics PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics PRIVATE caustics_render caustics_cli nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
