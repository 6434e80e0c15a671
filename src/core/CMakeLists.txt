# Scene model and file format, built-in scenes (the embedded files of scenes/), render settings,
# image output.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB SCENE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.json)
caustics_embed_files(${CMAKE_CURRENT_BINARY_DIR}/embedded_scenes.cpp
  ROOT ${PROJECT_SOURCE_DIR}/scenes NAMESPACE caustics::detail SYMBOL embedded_scenes
  FILES ${SCENE_FILES})
add_library(caustics_core STATIC ${CORE_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenes.cpp)
target_include_directories(caustics_core PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(caustics_core PUBLIC caustics_shared PRIVATE nlohmann_json::nlohmann_json
                      caustics_warnings caustics_options)
# OpenEXR output (image.cpp): tinyexr's implementation over zlib, whose static archive keeps the
# binary free of libz.so (the GPU machine's binary may need only glibc, libstdc++ and GL/CL).
find_path(TINYEXR_INCLUDE_DIR tinyexr.h REQUIRED)
find_library(ZLIB_STATIC_LIBRARY NAMES libz.a z REQUIRED)
target_include_directories(caustics_core SYSTEM PRIVATE ${TINYEXR_INCLUDE_DIR})
target_link_libraries(caustics_core PRIVATE ${ZLIB_STATIC_LIBRARY})
# The fuzz build (preset fuzz): the BVH builder without libFuzzer's comparison tracing. Its
# comparisons are of coordinates, which steer no parsing, and tracing each of them took the
# shipped wine glass (29K pieces, 39 ms in a release build) to 10.4 s of its 10 s limit an input.
# Its edges are still covered, and ASan and UBSan still check it.
if(CAUSTICS_FUZZ)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/bvh.cpp PROPERTIES
                              COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
endif()
