#!/usr/bin/env bash
# Builds the binaries tools/gpu-bench.sh runs on the GPU machine: this tree's `gpu` preset build
# as gpu-bin/new/, and the same build of each COMMIT given as gpu-bin/NAME/ (NAME=COMMIT; built
# in a git worktree under /tmp, one after the other, a few minutes each on two cores). Without
# arguments, the baseline every GPU run times beside this tree: a-aa7da13, the code before issue
# 11 (6.9 ms at 65K photons on the H100). The bisect of 2026-12-21 (docs/benchmarks.md, "The GPU
# regression found") built b-1ba843a=1ba843a, c-1150f23=1150f23, d-48d686b=48d686b,
# e-f141ece=f141ece and f-f4c8b25=f4c8b25 the same way; tools/pass4-variants.py's shader
# variants name the binary they need (h-60f69b8=60f69b8, for instance).
# Then on the GPU machine, with .gl and gpu-bin carried: bash tools/gpu-bench.sh SECONDS.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
if [ $# -eq 0 ]; then
  set -- a-aa7da13=aa7da13
fi
cmake --preset gpu >/dev/null
cmake --build --preset gpu -j "$jobs" --target caustics >/dev/null
mkdir -p gpu-bin/new
cp build/gpu/apps/caustics gpu-bin/new/
echo "gpu-bin/new: this tree"
for pair in "$@"; do
  name=${pair%%=*}
  commit=${pair#*=}
  dir=/tmp/caustics-gpu-$name
  git worktree remove --force "$dir" 2>/dev/null || rm -rf "$dir"
  git worktree add --quiet -f --detach "$dir" "$commit"
  (cd "$dir" && cmake --preset gpu >/dev/null &&
    cmake --build --preset gpu -j "$jobs" --target caustics >/dev/null)
  mkdir -p "gpu-bin/$name"
  cp "$dir/build/gpu/apps/caustics" "gpu-bin/$name/"
  git worktree remove --force "$dir"
  echo "gpu-bin/$name: $(git log -1 --format='%h %s' "$commit" | cut -c1-80)"
done
