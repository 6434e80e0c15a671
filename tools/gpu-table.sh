#!/usr/bin/env bash
# Issue 12's and 14's table on the GPU machine, for one or more binaries side by side: each
# bench after a settling run that compiles its programs (its rows dropped), then --frames 20
# --warmup 10. The paper's scene at 65K, 1M and 16M photons with and without the gather, the
# room with the vase and the pool for every binary; the glass sphere, the room without objects
# and passes 2 + 3 step by step (CAUSTICS_BUILD_STEPS=1) for the first. Before it, the first
# binary's voxel frame from a cold driver cache (its JSON row's gl_programs: how many programs,
# how long, the slowest). As run on 2026-12-22 (docs/benchmarks.md, "The table at d21f6f0"):
#   bash tools/gpu-table.sh gpu-bin/new/caustics gpu-bin/b-46ad959/caustics
# with .gl and gpu-bin carried. Output: $OUT/results.txt and $OUT/json.tar (NAME-N.json, N the
# binary's place in the list).
set -uo pipefail
[ $# -gt 0 ] || { echo "gpu-table: name at least one binary" >&2; exit 2; }
. "$(dirname "$0")/gpu-setup.sh"
gpu_setup gpu-table
bench() {  # NAME LIMIT BINARY ARGS...
  local name=$1 limit=$2 bin=$3
  shift 3
  timeout "$limit" "$bin" bench --backend gl "$@" --frames 1 --warmup 2 > /dev/null 2>&1
  echo "== $name ($(( $(date +%s) - start )) s: $bin $*)" >> "$r"
  timeout "$limit" "$bin" bench --backend gl "$@" --frames 20 --warmup 10 \
    --json "$json/$name.json" >> "$r" 2>&1 || echo "(exit $?)" >> "$r"
  tar -cf "$out/json.tar" -C "$json" .
}
echo "== cold compile of $1's voxel frame" >> "$r"
timeout 150 "$1" bench --backend gl --grids 1024 --methods voxel --frames 1 --warmup 1 \
  --json "$json/cold-1.json" >> "$r" 2>&1
n=0
for bin in "$@"; do
  n=$((n + 1))
  bench "paper-$n" 120 "$bin" --grids 256 1024 4096 --methods none voxel
  bench "vase-$n" 120 "$bin" --scene scenes/room-vase.json --grids 1024 --methods none voxel
  bench "pool-$n" 90 "$bin" --scene scenes/pool.json --grids 1024 --methods voxel
done
bench sphere-1 60 "$1" --scene glass-sphere --grids 1024 --methods none voxel
bench empty-1 60 "$1" --scene empty-room --grids 1024 --methods none voxel
echo "== build steps ($1)" >> "$r"
CAUSTICS_BUILD_STEPS=1 timeout 60 "$1" bench --backend gl --grids 1024 --methods voxel \
  --frames 5 --warmup 10 2>&1 | grep 'build steps' | tail -2 >> "$r"
echo "elapsed $(( $(date +%s) - start )) s" >> "$r"
tar -cf "$out/json.tar" -C "$json" .
grep -v '^  [0-9]* photons' "$r"
