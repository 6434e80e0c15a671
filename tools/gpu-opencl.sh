#!/usr/bin/env bash
# The GPU machine's run for the OpenCL engine and its GL handover (docs/opencl.md,
# docs/benchmarks.md): the OpenCL and handover tests, one frame through each handover path, and
# the bench rows. Run from the repository root on the GPU machine after `. .gl/prelude.sh`, with
# the `gpu` preset built here with tests (cmake --preset gpu -DCAUSTICS_BUILD_TESTS=ON
# -DCAUSTICS_WITH_VIEWER=OFF); results go to $1 (default: gpu-out).
set -u
out=${1:-gpu-out}
mkdir -p "$out"
bin=build/gpu/apps/caustics
tests=build/gpu/tests/caustics_tests
{
  nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
  date -u
  git rev-parse --short HEAD 2>/dev/null || true
} > "$out/machine.txt" 2>&1

CAUSTICS_REQUIRE_OPENCL=1 CAUSTICS_REQUIRE_GL=1 "$tests" \
  --gtest_filter='Interop*:Cl*:Gl*' > "$out/tests.log" 2>&1
echo "tests: exit $?" >> "$out/machine.txt"

for h in staged external_memory; do
  for sync in finish semaphores; do
    [ "$h" = staged ] && [ "$sync" = semaphores ] && continue
    echo "== --handover $h --handover-sync $sync" >> "$out/render.log"
    "$bin" render --backend gl --photons 1024 --sort-engine opencl --handover "$h" \
      --handover-sync "$sync" --stats -o "$out/cl_$h.png" >> "$out/render.log" 2>&1
  done
done
"$bin" render --backend gl --photons 1024 --sort radix -q -o "$out/gl_radix.png"
cmp "$out/gl_radix.png" "$out/cl_external_memory.png" >> "$out/render.log" 2>&1 &&
  echo "external_memory image == GL radix image" >> "$out/render.log"
rm -f "$out"/*.png

# 1M photons: every GL method (brute force is refused unprobed) and every OpenCL row.
"$bin" bench --backend gl --grids 1024 --json "$out/bench_1024.json" > "$out/bench_1024.txt" 2>&1
# The sweep, fewer frames.
"$bin" bench --backend gl --grids 128 256 512 2048 4096 --warmup 3 --frames 10 \
  --methods voxel voxel/unfused opencl opencl/radix opencl/bitonic \
  --json "$out/bench_sweep.json" > "$out/bench_sweep.txt" 2>&1
