# Sourced by the tools that time binaries on the GPU machine (gpu-table.sh, gpu-rounds.sh,
# gpu-variants.sh): `gpu_setup NAME` loads the GL loader that .gl/ carries (.gl/prelude.sh), and
# sets `out` ($OUT, else /tmp/NAME), `json` (a folder of this run's own for the bench JSON),
# `r` ($out/results.txt, begun with the card and its driver) and `start` (the run's start, s).
gpu_setup() {
  . .gl/prelude.sh
  out=${OUT:-/tmp/$1}
  json=$(mktemp -d "/tmp/$1-json.XXXXXX")
  mkdir -p "$out" "$json"
  r=$out/results.txt
  nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$r" 2>&1
  start=$(date +%s)
}
