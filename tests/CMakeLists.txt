# One test binary (a small build for 2 cores); each *_test.cpp is a layer of STYLE.md point 6.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT TARGET caustics_gl)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/gl_[^/]*_test\\.cpp$")
endif()
if(NOT TARGET caustics_cl)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/cl_[^/]*_test\\.cpp$")
endif()
if(NOT TARGET caustics_interop)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/interop_[^/]*_test\\.cpp$")
endif()
if(NOT TARGET caustics_view)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/view_[^/]*_test\\.cpp$")
endif()
add_executable(caustics_tests ${TEST_SOURCES})
target_link_libraries(caustics_tests PRIVATE caustics_cpu caustics_render caustics_cli GTest::gtest
                      GTest::gtest_main
                      caustics_warnings caustics_options)
if(TARGET caustics_gl)
  target_link_libraries(caustics_tests PRIVATE caustics_gl)
  target_compile_definitions(caustics_tests PRIVATE CAUSTICS_HAVE_GL=1)
endif()
if(TARGET caustics_cl)
  target_link_libraries(caustics_tests PRIVATE caustics_cl)
  target_compile_definitions(caustics_tests PRIVATE CAUSTICS_HAVE_OPENCL=1)
endif()
if(TARGET caustics_interop)
  target_link_libraries(caustics_tests PRIVATE caustics_interop)
  target_compile_definitions(caustics_tests PRIVATE CAUSTICS_HAVE_INTEROP=1)
endif()
if(TARGET caustics_view)
  # The viewer's tests run caustics-view (under Xvfb) and its parts (headless).
  target_link_libraries(caustics_tests PRIVATE caustics_view)
  target_include_directories(caustics_tests PRIVATE ${STB_INCLUDE_DIR})
  add_dependencies(caustics_tests caustics-view)
endif()
# cli_test reads the OpenEXR output back with tinyexr (its implementation is in caustics_core).
target_include_directories(caustics_tests SYSTEM PRIVATE ${TINYEXR_INCLUDE_DIR})
# Tests compute references in double on purpose (source options come after the targets').
set_source_files_properties(${TEST_SOURCES} PROPERTIES COMPILE_OPTIONS -Wno-double-promotion)
target_compile_definitions(caustics_tests PRIVATE
  CAUSTICS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CAUSTICS_BINARY="$<TARGET_FILE:caustics>")
gtest_discover_tests(caustics_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The sanitizer build's CPU and CLI tests (preset asan) and a bounded fuzz run of the scene
# loader (preset fuzz), each building its own tree: reachable from `ctest --preset release`, so
# CI runs them on every push; `ctest -LE slow` leaves them out.
if(CAUSTICS_SLOW_TESTS)
  add_test(NAME sanitizers COMMAND ${PROJECT_SOURCE_DIR}/tests/run_sanitized.sh)
  add_test(NAME fuzz_scene COMMAND ${PROJECT_SOURCE_DIR}/tests/fuzz/run.sh 60)
  set_tests_properties(sanitizers fuzz_scene PROPERTIES LABELS slow TIMEOUT 2400)
endif()
