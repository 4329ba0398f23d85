#!/usr/bin/env bash
# The complete 2 x 30-stop session against the firmware's Cortex-M image (mps2-an385) under QEMU, in
# real time, with the default station configuration (gear 90, 30 deg/s, 500 ms settle) and the
# synthetic camera: its wall time and its report (good stops, clock-sync residual, block times against
# their physical limit, adjustments and their latency).
#   tools/bench/station/qemu_session.sh [BUILD_DIR] [IMAGE]
#     BUILD_DIR: the host build (default build/dev); IMAGE: default build/arm's cibfw-mps2.elf
set -euo pipefail
build=${1:-build/dev}
image=${2:-build/arm/firmware/ports/mps2-an385/cibfw-mps2.elf}
cib="$build/host/cli/cib"
out=$(mktemp -d)
start=$(date +%s.%N)
rc=0
"$cib" run --qemu --qemu-image "$image" --yes --no-progress --no-bus --output "$out" --session qemu \
  --emulator-arg=--start-position=12000 > "$out/qemu.stdout" 2>&1 || rc=$?
end=$(date +%s.%N)
echo "### QEMU mps2-an385, 2 x 30 stops: exit $rc, $(echo "$end - $start" | bc) s wall"
echo '```'
sed -n '3,40p' "$out/qemu/report.txt"
echo '```'
tail -n 3 "$out/qemu.stdout"
echo "(session in $out)"
