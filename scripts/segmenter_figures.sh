#!/usr/bin/env bash
# Reproduces the F1 table and the ablations of docs/segmenter.md: simulates the three 60 s bags
# (seed 1), runs process_bag with the defaults and with each ablation, and evaluates each run.
#   scripts/segmenter_figures.sh OUT_DIR [BIN_DIR [LIB_DIR]]
# BIN_DIR defaults to the workspace's devel/lib/livox_surveillance (LIB_DIR: the package's
# libraries for a copy of older binaries); OUT_DIR receives the bags and one evaluate table per
# run (OUT_DIR/eval_<run>.txt); a summary of the F1 figures is printed.
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS=${LIVOX_WS:-$ROOT/.ws}
OUT=${1:?usage: segmenter_figures.sh OUT_DIR [BIN_DIR]}
BIN=${2:-$WS/devel/lib/livox_surveillance}
set +u
source "$WS/devel/setup.bash"
set -u
[ -n "${3:-}" ] && export LD_LIBRARY_PATH=$3:$LD_LIBRARY_PATH
mkdir -p "$OUT"
SCENES=(courtyard city_center street)
for s in "${SCENES[@]}"; do
  [ -f "$OUT/$s.bag" ] || "$BIN/simulate_bag" --quiet --scene "$s" --duration 60 --format pointcloud2 "$OUT/$s.bag"
done
declare -A ABLATION=(
  [defaults]=""
  [neighbourhood0]="neighbourhood: 0"
  [absorb10]="absorb_time: 10"
  [warmup86400]="warmup_time: 86400"
  [norefinement]="refinement_enabled: false"
)
for run in defaults neighbourhood0 absorb10 warmup86400 norefinement; do
  params=()
  if [ -n "${ABLATION[$run]}" ]; then
    echo "${ABLATION[$run]}" >"$OUT/$run.yaml"
    params=(--params "$OUT/$run.yaml")
  fi
  outs=()
  for s in "${SCENES[@]}"; do
    # The segmenter's figures only: the interpolator (on by default in process_bag) is not needed.
    "$BIN/process_bag" "${params[@]}" --interpolator-rate 0 "$OUT/$s.bag" "$OUT/${s}_out.bag" >/dev/null 2>&1 </dev/null
    outs+=("$OUT/${s}_out.bag")
  done
  "$BIN/evaluate" "${outs[@]}" --plots "$OUT/$run" >"$OUT/eval_$run.txt" 2>&1
  echo "== $run (${ABLATION[$run]:-defaults})"
  grep -E "MoG|MOG2|median" "$OUT/eval_$run.txt" | grep -v "^Point" || true
  rm -f "${outs[@]}"
done
