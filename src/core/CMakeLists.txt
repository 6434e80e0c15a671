# Scene model and file format, built-in scenes, render settings, image output.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(caustics_core STATIC ${CORE_SOURCES})
target_include_directories(caustics_core PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(caustics_core PUBLIC caustics_shared PRIVATE nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
