#!/usr/bin/env bash
# Acceptance of the measurement on frames like real photographs (issue 12, docs/benchmarks.md):
# the default scene rendered with each effect of the scene's "imaging" object alone and with all
# of them together (host/render/imaging_effects.h), measured, compared with the truth (compare.py:
# visible targets found, wrong identities, centre error, error / sigma, frames set aside).
#   tools/bench/measure/realism.sh CIB [WORKDIR] [SEED]
set -euo pipefail
CIB=$1; WORK=${2:-/tmp/cib-realism}; SEED=${3:-1}
HERE=$(cd "$(dirname "$0")" && pwd)
SCENE=$HERE/../../scenes/experiment1.json
mkdir -p "$WORK"
run() {  # name, JSON of imaging options
  local name=$1 imaging=$2 d="$WORK/$1"
  python3 - "$SCENE" "$d.scene.json" "$imaging" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene.setdefault("imaging", {}).update(json.loads(sys.argv[3]))
json.dump(scene, open(sys.argv[2], "w"), indent=1)
PY
  "$CIB" render "$d.scene.json" --out "$d" --seed "$SEED" >/dev/null
  "$CIB" measure "$d" --out "$d/project.json" >/dev/null
  python3 "$HERE/compare.py" "$d/truth.json" "$d/project.json" --json "$d/check.json" >/dev/null
  python3 - "$name" "$imaging" "$d/check.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[3]))
print(f"| {sys.argv[1]} | `{sys.argv[2]}` | {c['found']}/{c['visible']} ({100 * c['found_fraction']:.1f} %) | "
      f"{c['wrong_identities']} | {c['rms_px']:.4f} | {c['error_over_sigma_rms']:.2f} | {len(c['frames_set_aside'])} |")
PY
}
echo "| condition | imaging | visible targets found | wrong identities | centre error RMS (px) | error / sigma | frames set aside |"
echo "|---|---|---:|---:|---:|---:|---:|"
run baseline '{}'
run jpeg-90 '{"jpeg_quality": 90}'
run jpeg-70 '{"jpeg_quality": 70}'
run jpeg-40 '{"jpeg_quality": 40}'
run vignetting-0.5 '{"vignetting": 0.5}'
run overexposed-1.6 '{"exposure": 1.6}'
run overexposed-2.5 '{"exposure": 2.5}'
run shot-noise-0.5 '{"shot_noise": 0.5}'
run bar-motion-0.1deg '{"motion_blur_deg": 0.1}'
run bar-motion-0.3deg '{"motion_blur_deg": 0.3}'
run all-moderate '{"jpeg_quality": 85, "vignetting": 0.35, "exposure": 1.3, "shot_noise": 0.3, "motion_blur_deg": 0.1}'
run all-hard '{"jpeg_quality": 60, "vignetting": 0.5, "exposure": 1.8, "shot_noise": 0.6, "motion_blur_deg": 0.25}'
