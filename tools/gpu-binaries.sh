#!/usr/bin/env bash
# Builds the binaries tools/gpu-bench.sh runs on the GPU machine: this tree's `gpu` preset build
# as gpu-bin/new/, and the same build of each COMMIT given as gpu-bin/NAME/ (NAME=COMMIT; built
# in a git worktree under /tmp, one after the other, a few minutes each on two cores). Without
# arguments, the bisect of pass 4's GPU regression (docs/benchmarks.md, "The GPU on
# 2026-12-21"), in history order:
#   a-aa7da13  before issue 11: the fast pass 4 (6.9 ms at 65K photons on the H100)
#   b-1ba843a  issue 12's second step: the deferred gather, the scene-type specialisation
#   c-1150f23  progressive passes
#   d-48d686b  dispersion's spectral paths
#   e-f141ece  the last commit before the BVH
#   f-f4c8b25  the BVH
# Then on the GPU machine, with .gl and gpu-bin carried: bash tools/gpu-bench.sh SECONDS.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
if [ $# -eq 0 ]; then
  set -- a-aa7da13=aa7da13 b-1ba843a=1ba843a c-1150f23=1150f23 d-48d686b=48d686b \
    e-f141ece=f141ece f-f4c8b25=f4c8b25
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
