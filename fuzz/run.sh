#!/usr/bin/env bash
# Runs every fuzz target for FUZZ_SECONDS (default 60) from its seed corpus; new inputs go to a temporary folder
# (libFuzzer writes into its first corpus folder), crashes are reported and fail the run.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${FUZZ_SECONDS:-60}
PY=${PY:-.venv/bin/python}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
  local target=$1; shift
  mkdir -p "$work/$target"
  echo "fuzz $target: ${SECONDS_EACH} s"
  "$PY" "fuzz/$target.py" -max_total_time="$SECONDS_EACH" -artifact_prefix="$work/$target-" -print_final_stats=1 \
    "$work/$target" "$@" 2>&1 | grep -E "^(stat::number_of_executed_units|Done|==|.*Error|.*crash)" || true
  if ls "$work/$target-"crash-* >/dev/null 2>&1; then
    echo "fuzz $target: CRASH, inputs in $work" >&2
    for f in "$work/$target-"crash-*; do base64 -w0 "$f"; echo; done >&2
    exit 1
  fi
}
run fuzz_off fuzz/corpus/off
run fuzz_ppm fuzz/corpus/ppm
run fuzz_png fuzz/corpus/png
run fuzz_scene scenes/lines scenes/triangles scenes/interpolation scenes/zbuffer scenes/projection scenes/shading \
  scenes/mesh scenes/programmable scenes/texture scenes/extremes
run fuzz_render scenes/lines scenes/triangles scenes/interpolation scenes/zbuffer scenes/projection scenes/shading \
  scenes/programmable scenes/texture scenes/extremes
run fuzz_report scenes/lines scenes/triangles scenes/interpolation scenes/zbuffer scenes/projection scenes/shading \
  scenes/programmable scenes/extremes
