#!/usr/bin/env bash
# End to end on the default scene: render 2 x 30 frames, measure, adjust, compare with the truth.
#   tools/bench/measure/e2e.sh CIB OUTDIR [SEED] [NOISE] [BLUR]
# SCENE may name another scene file (default tools/scenes/experiment1.json).
# CIB is the `cib` binary (with the render, measure and adjust subcommands); ADJUST_CIB may name
# another binary for `cib adjust`.
set -euo pipefail
CIB=$1; OUT=$2; SEED=${3:-1}; NOISE=${4:-2}; BLUR=${5:-0.5}
ADJ=${ADJUST_CIB:-$CIB}
HERE=$(cd "$(dirname "$0")" && pwd)
SCENE=${SCENE:-$HERE/../../scenes/experiment1.json}
"$CIB" render "$SCENE" --out "$OUT" --seed "$SEED" --noise "$NOISE" --blur "$BLUR" >/dev/null
"$CIB" measure "$OUT" --out "$OUT/project.json"
python3 "$HERE/compare.py" "$OUT/truth.json" "$OUT/project.json" --json "$OUT/measure_check.json"
"$ADJ" adjust "$OUT/project.json" --out "$OUT/result.json" 2>/dev/null || true
python3 "$HERE/check_adjust.py" "$OUT/truth.json" "$OUT/result.json" --json "$OUT/adjust_check.json"
