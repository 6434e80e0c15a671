# The interactive viewer, caustics-view: the GL pipeline every frame in a GLFW window, with a
# Dear ImGui panel. Its own binary, built beside `caustics` (which runs it for `caustics view`),
# because a window needs GLFW and X11 and the main binary must run where only the GL/EGL/OpenCL
# loaders are installed. Debian's libimgui.a holds ImGui with its GLFW and OpenGL 3 backends;
# libstb.a its font rasteriser; both are linked statically.

# caustics_view: everything but main(), for the tests too.
file(GLOB VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM VIEW_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(caustics_view STATIC ${VIEW_SOURCES})
target_include_directories(caustics_view PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(caustics_view SYSTEM PRIVATE ${IMGUI_INCLUDE_DIR})
target_link_libraries(caustics_view PUBLIC caustics_render caustics_gl glfw ${IMGUI_LIBRARY}
                      ${IMGUI_STB_LIBRARY}
                      ${CMAKE_DL_LIBS}
                      PRIVATE caustics_warnings caustics_options)

add_executable(caustics-view main.cpp)
target_link_libraries(caustics-view PRIVATE caustics_view caustics_cli nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
# Beside caustics, where `caustics view` looks for it.
set_target_properties(caustics-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:caustics>)
