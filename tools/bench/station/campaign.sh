#!/usr/bin/env bash
# The station's fault campaign as a benchmark: complete sessions against the emulator with the
# synthetic camera, clean and with each fault, and the counts of their reports (stops, frames,
# re-shoots, flagged, orphans, resets), the block times against their physical limit and the
# latency from a block's last frame to its solution.
#   tools/bench/station/campaign.sh [BUILD_DIR]     (default build/dev)
set -euo pipefail
build=${1:-build/dev}
cib="$build/host/cli/cib"
out=$(mktemp -d)
run() {
  local name=$1; shift
  "$cib" run --emulator --yes --no-progress --output "$out" --session "$name" "$@" > "$out/$name.stdout" 2>&1 || true
  echo "### $name"
  echo '```'
  sed -n '3,40p' "$out/$name/report.txt"
  echo '```'
}
run clean --emulator-arg=--speed=4
run link-errors --emulator-arg=--speed=4 --emulator-arg=--rx-corrupt=0.001 --emulator-arg=--tx-corrupt=0.001 \
    --emulator-arg=--rx-drop=0.001 --emulator-arg=--tx-drop=0.001
run camera-drops --emulator-arg=--speed=4 --camera-drop-rate 0.05
run reset-mid-block --emulator-arg=--speed=4 --emulator-arg=--reset-at-us=45000000
run stuck-switch --emulator-arg=--speed=4 --emulator-arg=--switch-stuck=1
echo "(sessions in $out)"
