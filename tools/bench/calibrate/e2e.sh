#!/usr/bin/env bash
# End-to-end effect of the calibration (issue 8): a board session and the default station scene
# rendered with the same camera (tools/bench/calibrate/bench_camera.json: every parameter of the
# model present); the board calibrated by `cib calibrate board` (ours) and by OpenCV's
# calibrateCamera (5 parameters, converted into our model by the least-squares fit of
# host/calibrate/opencv_model.h); the station session measured and adjusted with the true camera,
# with ours and with OpenCV's; point errors against the truth (tools/bench/measure/check_adjust.py).
#   tools/bench/calibrate/e2e.sh CIB OUTDIR [POSES] [SEED]
# METHOD=field calibrates on the 3D test field instead (POSES images, datum from its control
# points); OpenCV's variant is then skipped (it needs the board).
set -euo pipefail
CIB=$1; OUT=$2; POSES=${3:-16}; SEED=${4:-1}; METHOD=${METHOD:-board}
HERE=$(cd "$(dirname "$0")" && pwd)
CAMERA=$HERE/bench_camera.json
mkdir -p "$OUT"
"$CIB" render --calibration "$METHOD" --camera "$CAMERA" --poses "$POSES" --seed "$SEED" --out "$OUT/$METHOD" >/dev/null
"$CIB" calibrate "$METHOD" "$OUT/$METHOD" --quiet
# The station scene with the bench camera.
python3 - "$HERE/../../scenes/experiment1.json" "$CAMERA" "$OUT/scene.json" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1])); cam = json.load(open(sys.argv[2]))["camera"]
scene["camera"].update(cam)
json.dump(scene, open(sys.argv[3], "w"), indent=1)
PY
"$CIB" render "$OUT/scene.json" --out "$OUT/station" --seed "$SEED" >/dev/null
cp "$OUT/station/session.json" "$OUT/session.true.json"
VARIANTS="true ours"; [ "$METHOD" = board ] && VARIANTS="true ours opencv"
for which in $VARIANTS; do
  python3 - "$OUT/session.true.json" "$OUT/$METHOD/calibration/camera.json" "$which" "$OUT/station/session.json" <<'PY'
import json, sys
session = json.load(open(sys.argv[1])); cal = json.load(open(sys.argv[2])); which = sys.argv[3]
if which == "ours":
    session["camera"].update(cal["camera"])
elif which == "opencv":
    session["camera"].update(cal["opencv_in_our_model"])
json.dump(session, open(sys.argv[4], "w"), indent=1)
PY
  "$CIB" measure "$OUT/station" --out "$OUT/project.$which.json" >/dev/null
  "$CIB" adjust "$OUT/project.$which.json" --out "$OUT/result.$which.json" >/dev/null 2>&1 || true
  echo "== camera: $which"
  python3 "$HERE/../measure/check_adjust.py" "$OUT/station/truth.json" "$OUT/result.$which.json" --json "$OUT/check.$which.json" \
    | grep -E "converged|sigma0|points|point_error_rms_mm|error_over_sigma_rms"
done
cp "$OUT/session.true.json" "$OUT/station/session.json"
