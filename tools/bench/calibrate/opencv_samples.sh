#!/usr/bin/env bash
# Debian's opencv-doc photographs of a 9 x 6 chessboard (OpenCV's stereo sample: left01..14 and
# right01..14, 640 x 480, two cameras; 10 is not shipped), used where the package installs them
# (tools/setup-debian.sh), never copied: one calibration folder per camera under WORKDIR, then
# ours side by side with OpenCV's own calibration (opencv_compare), docs/benchmarks.md.
#   tools/bench/calibrate/opencv_samples.sh OPENCV_COMPARE_BIN [WORKDIR]
set -euo pipefail
BIN=$1; WORK=${2:-/tmp/cib-opencv-samples}
DATA=/usr/share/doc/opencv-doc/examples/data
[ -f "$DATA/left01.jpg" ] || { echo "opencv_samples: $DATA/left01.jpg missing: install opencv-doc (tools/setup-debian.sh)" >&2; exit 2; }
for cam in left right; do
  mkdir -p "$WORK/$cam"
  {
    printf '{"format": "cib-calibration/1", "kind": "board",\n "camera": {"width": 640, "height": 480, "c": 540},\n'
    printf ' "board": {"pattern": "chessboard", "inner_corners": [9, 6], "square": 0.025},\n "images": ['
    sep=""
    for f in "$DATA/$cam"[0-9][0-9].jpg; do
      id=$(basename "$f" .jpg)
      printf '%s\n  {"id": "%s", "file": "%s"}' "$sep" "$id" "$f"
      sep=","
    done
    printf '\n ]}\n'
  } > "$WORK/$cam/calibration.json"
done
"$BIN" "$WORK/left" "$WORK/right"
