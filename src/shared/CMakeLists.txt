# Header-only code written in the common subset of C++ and GLSL (see prelude.h). The GL backend
# pastes the same files into its shaders.
add_library(caustics_shared INTERFACE)
target_include_directories(caustics_shared INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(caustics_shared INTERFACE glm::glm)
