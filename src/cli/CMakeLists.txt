# The command line's options (CLI11), shared by caustics (apps/) and caustics-view (src/view):
# the same words for the scene, the settings and the pipeline, and the flag of each setting the
# library's errors name.
add_library(caustics_cli STATIC options.cpp)
target_include_directories(caustics_cli PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(caustics_cli PUBLIC caustics_render CLI11::CLI11
                      PRIVATE caustics_warnings caustics_options)
