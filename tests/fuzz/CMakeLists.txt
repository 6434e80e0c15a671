# libFuzzer targets (preset fuzz: clang, ASan + UBSan). tests/fuzz/run.sh builds and runs them.
add_executable(scene_fuzzer scene_fuzzer.cpp)
target_link_libraries(scene_fuzzer PRIVATE caustics_core caustics_warnings caustics_options)
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
