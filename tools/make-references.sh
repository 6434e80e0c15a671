#!/usr/bin/env bash
# Writes the converged reference images the tests compare progressive renders with
# (tests/data/<scene>-96x54.exr): the CPU reference, 4096 progressive passes of 256 x 256
# photons each from seed 1000 (the tests use other seeds), the hashed grid. Run after a change
# that is meant to change the pictures; about two minutes a scene on two cores.
#   tools/make-references.sh [path/to/caustics]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/apps/caustics}
for scene in metaballs glass-sphere; do
  "$bin" render "$scene" --backend cpu --size 96x54 --photons 256 --passes 4096 --seed 1000 \
    -q -o "tests/data/$scene-96x54.exr"
  echo "wrote tests/data/$scene-96x54.exr"
done
