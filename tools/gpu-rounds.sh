#!/usr/bin/env bash
# Binaries timed side by side on the GPU machine, in rounds: each round runs every scene on every
# binary in turn (bench --backend gl ... --frames 20 --warmup 10), so that a drift of the card
# falls on all of them alike; the first round's first run of each binary compiles its programs
# (its rows are off: compare the later rounds). Stops starting runs after SECONDS. As run on
# 2026-12-24 (docs/benchmarks.md, "Planes for every point"), with .gl and gpu-bin carried:
#   bash tools/gpu-rounds.sh -r 2 gpu-bin/head/caustics gpu-bin/planes/caustics
# Scenes: the paper's at 65K, 1M and 16M photons, the glass of water, the glass sphere, the wine
# glass, the room with the vase, the pool and the room without objects (-q: the paper's, the
# pool, the vase and the sphere only). Output: $OUT/results.txt and $OUT/json.tar
# (SCENE-N.rR.json, N the binary's place in the list, R the round).
set -uo pipefail
rounds=2 budget=540 quick=0
while getopts "r:s:q" opt; do
  case $opt in r) rounds=$OPTARG ;; s) budget=$OPTARG ;; q) quick=1 ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
[ $# -gt 0 ] || { echo "gpu-rounds: name at least one binary" >&2; exit 2; }
. "$(dirname "$0")/gpu-setup.sh"
gpu_setup gpu-rounds
scenes=(
  "paper|--grids 256 1024 4096 --methods none voxel"
  "pool|--scene scenes/pool.json --grids 1024 --methods voxel"
  "vase|--scene scenes/room-vase.json --grids 1024 --methods none voxel"
  "sphere|--scene glass-sphere --grids 1024 --methods none voxel"
)
[ $quick = 1 ] || scenes+=(
  "water|--scene scenes/glass-of-water.json --grids 1024 --methods none voxel"
  "wine|--scene scenes/wine-glass.json --grids 1024 --methods voxel"
  "empty|--scene empty-room --grids 1024 --methods none voxel"
)
for round in $(seq 1 "$rounds"); do
  for entry in "${scenes[@]}"; do
    name=${entry%%|*}
    read -r -a args <<< "${entry#*|}"
    n=0
    for bin in "$@"; do
      n=$((n + 1))
      if [ $(( $(date +%s) - start )) -ge "$budget" ]; then
        echo "== skipped $name-$n.r$round" >> "$r"
        continue
      fi
      echo "== $name-$n.r$round ($(( $(date +%s) - start )) s: $bin ${args[*]})" >> "$r"
      timeout 100 "$bin" bench --backend gl "${args[@]}" --frames 20 --warmup 10 \
        --json "$json/$name-$n.r$round.json" >> "$r" 2>&1 || echo "(exit $?)" >> "$r"
      tar -cf "$out/json.tar" -C "$json" .
    done
  done
done
echo "elapsed $(( $(date +%s) - start )) s" >> "$r"
tar -cf "$out/json.tar" -C "$json" .
grep -v '^  [0-9]* photons' "$r"
