#!/usr/bin/env bash
# The numbers of docs/benchmarks.md:
#   1. end to end (render 2 x 30, measure, adjust) on the default scene at noise 2, seeds 1..N,
#      and on the mixed scene (uncoded and retro targets), seeds 1..3
#   2. measurement accuracy at other noise and blur levels (seed 1)
#   3. per-frame speed at 1.3 MP and 12 MP on one core (cib_measure_speed)
#   tools/bench/measure/run_bench.sh CIB SPEED_BIN [N] [WORKDIR]
# CIB needs the render, measure and adjust subcommands (ADJUST_CIB may name another binary for adjust).
set -euo pipefail
CIB=$1; SPEED=$2; N=${3:-10}; WORK=${4:-/tmp/cib-measure-bench}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$WORK"
echo "== end to end, noise 2 grey, blur 0.5 px, seeds 1..$N"
for s in $(seq 1 "$N"); do
  "$HERE/e2e.sh" "$CIB" "$WORK/e2e-$s" "$s" 2 0.5 >/dev/null
done
python3 "$HERE/summarize.py" "$WORK"/e2e-*
echo "== end to end, mixed scene (18 uncoded/retro targets, guided procedure), seeds 1..3"
for s in 1 2 3; do
  SCENE="$HERE/../../scenes/experiment1-mixed.json" "$HERE/e2e.sh" "$CIB" "$WORK/mixed-$s" "$s" 2 0.5 >/dev/null
done
python3 "$HERE/summarize.py" "$WORK"/mixed-*
echo "== measurement at other conditions (seed 1)"
for cond in "0 0.5" "4 0.5" "2 1.0" "2 1.5"; do
  set -- $cond
  d="$WORK/cond-n$1-b$2"
  "$CIB" render "$HERE/../../scenes/experiment1.json" --out "$d" --seed 1 --noise "$1" --blur "$2" >/dev/null
  "$CIB" measure "$d" --out "$d/project.json" >/dev/null
  echo "noise $1 blur $2:"; python3 "$HERE/compare.py" "$d/truth.json" "$d/project.json" | sed 's/^/  /'
done
echo "== speed (one core)"
"$SPEED" 9
