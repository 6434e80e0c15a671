#!/usr/bin/env bash
# Builds the scene loader's fuzz target (preset fuzz: clang, libFuzzer, ASan + UBSan) and runs
# it for SECONDS (default 60) over a fresh copy of the seeds (the shipped scenes), with the
# format's dictionary and inputs up to 1 MB, so that size blowups show as timeouts or memory
# reports. Findings are written to build/fuzz/findings/. The ctest test `fuzz_scene` runs this
# for 60 s; run it longer by hand: tests/fuzz/run.sh 3600.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
jobs=$(( $(nproc 2>/dev/null || echo 2) < 2 ? 1 : 2 ))
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target scene_fuzzer -j "$jobs" 2>&1 | grep -v '^\[' || true
corpus=build/fuzz/corpus
findings=build/fuzz/findings
rm -rf "$corpus"
mkdir -p "$corpus" "$findings"
cp scenes/*.json "$corpus"/
# -timeout: one input may take 30 s. Most load in well under 0.1 s under the sanitizers, but the
# shipped wine glass, a seed, builds a BVH of 29K pieces: 39 ms in a release build, 7 s here
# (build/fuzz/tests/fuzz/scene_fuzzer scenes/wine-glass.json), and 10.4 s at bc63a77^, with the
# builder's comparisons traced (src/core/CMakeLists.txt), at the 10 s limit this had then, which
# a loaded machine goes past. The blowups the limit is for are larger: the fuzzer's
# wine glass of 303K pieces took 277 ms to build in a release build (docs/benchmarks.md);
# -rss_limit_mb: the memory of a linear loader; -print_final_stats for the log.
exec build/fuzz/tests/fuzz/scene_fuzzer "$corpus" \
  -dict=tests/fuzz/scene.dict -max_len=1048576 -max_total_time="$seconds" \
  -timeout=30 -rss_limit_mb=2048 -artifact_prefix="$findings/" -print_final_stats=1
