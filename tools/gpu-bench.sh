#!/usr/bin/env bash
# The GPU measurements that docs/benchmarks.md follows, in one command for the GPU machine
# (shared/gpu/README.md), most wanted first, each section skipped once the time is nearly up.
# tools/gpu-binaries.sh builds gpu-bin/new/ (this tree) and the baseline gpu-bin/a-aa7da13/.
# Then on the GPU machine, with .gl and gpu-bin carried:
#   bash tools/gpu-bench.sh [SECONDS]    (stops starting sections after SECONDS, default 480)
# Everything printed goes to $OUT/results.txt and the JSON files into $OUT/json.tar: the GPU
# machine sends back only a few files.
# Each bench is run twice, the first time to compile its shaders and let the driver settle
# (over 40 s cold on NVIDIA for the paper's scene), its output dropped: the first rows a binary
# timed after compiling came out slow, up to 5 times, on 2026-12-21 (docs/benchmarks.md).
# Sections: every binary under gpu-bin/ on the paper's scene at 1M photons and the glass sphere
# without its gather (the cross-build table); issue 12's frame table with voxels of side eps and
# 2 eps; pass 4's counters; passes 2 and 3 step by step; the built-in scenes; issue 14's mesh scenes; the hashed
# grid; dispersion; issue 13's progressive error.
set -uo pipefail
. .gl/prelude.sh
new=gpu-bin/new/caustics
out=${OUT:-/tmp/gpu-bench}
json=/tmp/gpu-bench-json
budget=${1:-480}
start=$(date +%s)
mkdir -p "$out" "$json"
r=$out/results.txt
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$r" 2>&1
time_left() { [ $(( $(date +%s) - start )) -lt "$budget" ]; }
# bench NAME TIMEOUT BINARY ARGS...: a settling run, then the timed one (its JSON as NAME.json).
bench() {
  local name=$1 limit=$2 bin=$3
  shift 3
  time_left || { echo "== $name: skipped (time)" >> "$r"; return; }
  local settle=() skip=0 a
  for a in "$@"; do  # the same bench without its --frames, and --json, for a frame or two
    if [ $skip -eq 1 ]; then skip=0; continue; fi
    case $a in --frames | --json) skip=1 ;; *) settle+=("$a") ;; esac
  done
  timeout "$limit" "$bin" bench --backend gl "${settle[@]}" --frames 1 --warmup 2 > /dev/null 2>&1
  echo "== $name ($bin bench --backend gl $*)" >> "$r"
  timeout "$limit" "$bin" bench --backend gl "$@" --json "$json/$name.json" >> "$r" 2>&1 ||
    echo "(exit $?)" >> "$r"
}
for dir in gpu-bin/*/; do
  v=$(basename "$dir")
  [ -x "$dir/caustics" ] || continue
  bench "paper-1m-$v" 150 "$dir/caustics" --grids 1024 --methods voxel --frames 20
  bench "sphere-none-$v" 60 "$dir/caustics" --scene scenes/glass-sphere.json --grids 1024 \
    --methods none --frames 20
done
bench paper 150 "$new" --grids 256 1024 4096 --methods none voxel voxel/2eps --frames 20
bench paper-work 90 "$new" --grids 1024 --methods voxel --work --frames 20
# Passes 2 and 3 command by command (gl/map_builder.h): the last frames' lines.
if time_left; then
  echo "== build steps (CAUSTICS_BUILD_STEPS=1 $new bench --grids 1024 --methods voxel)" >> "$r"
  CAUSTICS_BUILD_STEPS=1 timeout 60 "$new" bench --backend gl --grids 1024 --methods voxel \
    --frames 5 --warmup 10 2>&1 | grep 'build steps' | tail -3 >> "$r"
fi
for s in glass-sphere empty-room; do
  bench "$s" 60 "$new" --scene $s --grids 1024 --methods none voxel voxel/2eps --frames 20
done
# Issue 14: the million-triangle glass in the paper's room, the pool's 524K-triangle water moving
# (its move and refit in the row's note), the ring.
for s in room-vase pool ring; do
  bench "$s" 90 "$new" --scene scenes/$s.json --grids 1024 --methods none voxel --depth 5 \
    --frames 20
done
bench hashed 60 "$new" --grids 1024 4096 --methods voxel --grid hashed --frames 20
for s in metaballs dispersive-metaballs; do
  bench "dispersion-$s" 60 "$new" --scene $s --grids 1024 --methods voxel --frames 20
done
for s in metaballs glass-sphere; do
  time_left || break
  timeout 90 "$new" render --backend gl $s --photons 1024 --passes 2048 --seconds 40 --seed 1000 \
    -q -o "/tmp/ref_$s.exr"
  echo "== progressive $s" >> "$r"
  timeout 60 "$new" bench --backend gl --scene $s --passes 256 --seconds 4 --grids 256 512 1024 \
    --reference "/tmp/ref_$s.exr" --json "$json/progressive_$s.json" \
    --chart "$out/progressive_$s.svg" >> "$r" 2>&1
done
echo "elapsed $(( $(date +%s) - start )) s" >> "$r"
tar -cf "$out/json.tar" -C "$json" .
grep -v '^  [0-9]* photons' "$r"
