#!/usr/bin/env bash
# The CPU and CLI tests under AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer
# (float-cast-overflow included, every report fatal): configures the asan preset (build/asan,
# no GL, OpenCL or viewer: Mesa and PoCL are not ours to check), builds the caustics binary and
# the test binary there, and runs every test. The ctest test `sanitizers` runs this.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(( $(nproc 2>/dev/null || echo 2) < 2 ? 1 : 2 ))
cmake --preset asan >/dev/null
cmake --build --preset asan --target caustics caustics_tests -j "$jobs" 2>&1 | grep -v '^\[' || true
test -x build/asan/tests/caustics_tests
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=""
# The CLI tests run build/asan/apps/caustics, sanitized too: a report there makes it exit
# non-zero, which the tests see as a failure.
exec build/asan/tests/caustics_tests --gtest_brief=1
