#!/usr/bin/env bash
# The GPU measurements that docs/benchmarks.md still lacks, in one command for the GPU machine
# (shared/gpu/README.md), most wanted first, each section skipped once the time is nearly up
# (results so far stay under $OUT): first the bisect of pass 4's regression (docs/benchmarks.md,
# "The GPU on 2026-12-21"): the paper's scene at 1M photons and the glass sphere without its
# gather, for every binary under gpu-bin/ in name order; then issue 12's frame table, pass 4's
# counters on three scenes, issue 14's mesh scenes, the hashed grid, dispersion's cost and
# issue 13's progressive error. tools/gpu-binaries.sh builds gpu-bin/new/ (this tree) and the
# bisect's commits (gpu-bin/a-aa7da13/ ...; a-aa7da13 is also the baseline of the frame table,
# as gpu-bin/old/ would be). Then on the GPU machine, with .gl and gpu-bin carried:
#   bash tools/gpu-bench.sh [SECONDS]    (results under $OUT; stops starting sections after
#                                         SECONDS, default 500)
# The first frame of a build compiles its shaders: over 40 s on NVIDIA for today's, so each
# binary's first bench has time for it.
set -uo pipefail
. .gl/prelude.sh
new=gpu-bin/new/caustics
out=${OUT:-/tmp/gpu-bench}
budget=${1:-500}
start=$(date +%s)
mkdir -p "$out"
time_left() { [ $(( $(date +%s) - start )) -lt "$budget" ]; }
nvidia-smi --query-gpu=name,driver_version --format=csv > "$out/gpu.txt" 2>&1
for dir in gpu-bin/*/; do
  v=$(basename "$dir")
  bin=$dir/caustics
  [ -x "$bin" ] && time_left || continue
  timeout 120 "$bin" bench --backend gl --grids 1024 --methods voxel --frames 20 \
    --json "$out/bisect_$v.json" > "$out/bisect_$v.txt" 2>&1
  timeout 40 "$bin" bench --backend gl --scene scenes/glass-sphere.json --grids 1024 --methods none \
    --frames 20 > "$out/bisect_sphere_$v.txt" 2>&1
done
for v in old a-aa7da13 new; do
  bin=gpu-bin/$v/caustics
  [ -x "$bin" ] && time_left || continue
  timeout 90 "$bin" bench --backend gl --grids 256 1024 4096 --methods voxel --frames 30 \
    --json "$out/paper_$v.json" > "$out/paper_$v.txt" 2>&1
done
# Voxels of side 2 eps (a 2 x 2 x 2 walk) beside the paper's 27-voxel walk, with the counters.
time_left && timeout 90 "$new" bench --backend gl --grids 256 1024 4096 --methods voxel voxel/2eps \
  --work --frames 30 --json "$out/paper_side2.json" > "$out/paper_side2.txt" 2>&1
for s in metaballs glass-sphere empty-room; do
  time_left || break
  timeout 40 "$new" bench --backend gl --scene $s --grids 1024 --methods none voxel/inline voxel \
    --work --frames 30 --json "$out/work_$s.json" > "$out/work_$s.txt" 2>&1
done
# Issue 14: the million-triangle glass in the paper's room, the pool's 524K-triangle water moving
# (its move and refit in the row's note), the ring.
for s in room-vase pool ring; do
  time_left || break
  timeout 90 "$new" bench --backend gl --scene scenes/$s.json --grids 1024 --methods none voxel \
    --depth 5 --frames 30 --json "$out/mesh_$s.json" > "$out/mesh_$s.txt" 2>&1
done
time_left && timeout 30 "$new" bench --backend gl --grids 1024 4096 --methods voxel --grid hashed \
  --frames 30 --json "$out/hashed.json" > "$out/hashed.txt" 2>&1
for s in metaballs dispersive-metaballs; do
  time_left || break
  timeout 30 "$new" bench --backend gl --scene $s --grids 1024 --methods voxel --frames 30 \
    > "$out/dispersion_$s.txt" 2>&1
done
for s in metaballs glass-sphere; do
  time_left || break
  timeout 60 "$new" render --backend gl $s --photons 1024 --passes 2048 --seconds 40 --seed 1000 \
    -q -o "/tmp/ref_$s.exr"
  timeout 60 "$new" bench --backend gl --scene $s --passes 256 --seconds 4 --grids 256 512 1024 \
    --reference "/tmp/ref_$s.exr" --json "$out/progressive_$s.json" \
    --chart "$out/progressive_$s.svg" > "$out/progressive_$s.txt" 2>&1
done
echo "elapsed $(( $(date +%s) - start )) s" >> "$out/gpu.txt"
cat "$out"/*.txt | grep -v '^  [0-9]* photons'
