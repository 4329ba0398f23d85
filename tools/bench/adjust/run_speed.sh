#!/usr/bin/env bash
# Speed of the adjustment against pycolmap 4.x (PyPI) on the same observations, for five sizes of the
# heikkinen scene, plus the same observations as free blocks in our engine.
# Usage: tools/bench/adjust/run_speed.sh [CIB_BINARY] [BENCH_BINARY] [OUT_DIR]
set -euo pipefail
CIB=${1:-build/dev/host/cli/cib}
BENCH=${2:-build/dev/tools/bench/adjust/bench_adjust}
OUT=${3:-/tmp/cib-bench-adjust-speed}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$OUT"
# images per block : points
for size in ${SIZES:-30:200 60:500 120:1000 240:2500 360:5000}; do
  ipb=${size%%:*}; pts=${size##*:}
  dir="$OUT/s${ipb}_${pts}"
  "$CIB" simulate heikkinen --images-per-block "$ipb" --points "$pts" --noise 0.2 --write-project "$dir" > /dev/null
  rep=3; [ "$ipb" -ge 240 ] && rep=1
  "$BENCH" "$dir/project.json" "$dir/truth.json" --repeat $rep > "$dir/ours.json"
  python3 "$HERE/pycolmap_compare.py" "$dir/project.json" "$dir/truth.json" --repeat $rep > "$dir/pycolmap.json" 2>/dev/null
  echo "$ipb $pts $(cat "$dir/ours.json") $(cat "$dir/pycolmap.json")"
done | tee "$OUT/speed.txt"
