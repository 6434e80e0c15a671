# One test binary (a small build for 2 cores); each *_test.cpp is a layer of STYLE.md point 6.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT TARGET caustics_gl)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/gl_[^/]*_test\\.cpp$")
endif()
add_executable(caustics_tests ${TEST_SOURCES})
target_link_libraries(caustics_tests PRIVATE caustics_cpu GTest::gtest GTest::gtest_main
                      caustics_warnings caustics_options)
if(TARGET caustics_gl)
  target_link_libraries(caustics_tests PRIVATE caustics_gl)
  target_compile_definitions(caustics_tests PRIVATE CAUSTICS_HAVE_GL=1)
endif()
# Tests compute references in double on purpose (source options come after the targets').
set_source_files_properties(${TEST_SOURCES} PROPERTIES COMPILE_OPTIONS -Wno-double-promotion)
target_compile_definitions(caustics_tests PRIVATE
  CAUSTICS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CAUSTICS_BINARY="$<TARGET_FILE:caustics>")
gtest_discover_tests(caustics_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
