#!/usr/bin/env bash
# Shader variants of pass 4 timed on the GPU machine, each in its own bench run, in rounds (the
# first run of a variant compiles its shaders, about 50 s on NVIDIA (bench's gl_programs), and
# its first frames are off; the later rounds agree to 0.01-0.03 ms). Made here first:
#   tools/pass4-variants.py --base 956128a --out gpu-bin/var base plaintree-u3000bb4 ...
#   tools/gpu-binaries.sh            # gpu-bin/new/caustics, this tree's binary
# Then on the GPU machine, with .gl and gpu-bin carried:
#   bash tools/gpu-variants.sh [-r ROUNDS] [-s SECONDS] [-b BINARY] VARIANT... [-- BENCH ARGS]
# VARIANT is a folder under gpu-bin/var/ (CAUSTICS_SHADER_DIR), or "own" for the binary's own
# shaders. Defaults: 2 rounds, stop starting runs after 400 s, gpu-bin/new/caustics, and the
# paper's scene at 1M photons: --grids 1024 --methods voxel --frames 20 --warmup 10.
# Output: $OUT/results.txt (the bench tables) and $OUT/json.tar (VARIANT.rN.json); back here,
# `tools/pass4-variants.py --summary json.tar` splits pass 4 into the ray trees and the gathers.
set -uo pipefail
rounds=2 budget=400 bin=gpu-bin/new/caustics
while getopts "r:s:b:" opt; do
  case $opt in r) rounds=$OPTARG ;; s) budget=$OPTARG ;; b) bin=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
variants=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do variants+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--grids 1024 --methods voxel --frames 20 --warmup 10)
[ ${#variants[@]} -gt 0 ] || { echo "gpu-variants: name at least one variant" >&2; exit 2; }
. "$(dirname "$0")/gpu-setup.sh"
gpu_setup gpu-variants
for round in $(seq 1 "$rounds"); do
  for v in "${variants[@]}"; do
    if [ $(( $(date +%s) - start )) -ge "$budget" ]; then
      echo "== $v round $round: skipped (time)" >> "$r"
      continue
    fi
    echo "== $v round $round ($(( $(date +%s) - start )) s)" >> "$r"
    dir=gpu-bin/var/$v
    [ "$v" = own ] && dir=  # an empty CAUSTICS_SHADER_DIR: the binary's embedded sources
    CAUSTICS_SHADER_DIR=$dir timeout 150 "$bin" bench --backend gl "${args[@]}" \
      --json "$json/$v.r$round.json" >> "$r" 2>&1
    tar -cf "$out/json.tar" -C "$json" .
  done
done
echo "elapsed $(( $(date +%s) - start )) s" >> "$r"
grep -v '^  [0-9]* photons' "$r"
