#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this and nothing else):
#   1. install the Debian packages (tools/setup-debian.sh, idempotent);
#   2. build the Cortex-M firmware images (preset arm), so the QEMU tests can run them;
#   3. build everything with warnings as errors and run every test (preset ci);
#   4. build the host, the firmware core and the framing library with ASan + UBSan and run the
#      host's tests and two 60-second libFuzzer runs, the frame decoder's and the documents'
#      (preset asan; the long tests that only repeat what the ci step ran are left out there);
#   5. build the link, the bus, the station and the daemon with ThreadSanitizer and run the tests
#      that exercise their threads (preset tsan).
# Exit status 0 only if every step passes.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./tools/setup-debian.sh

step() { printf '\n=== %s ===\n' "$*"; }

# What the sanitizer steps leave out or pick (docs/benchmarks.md, "Sanitizers", gives their time).
ASAN_SKIP='StationSession|qemu|Qemu|Calibrate.*Field|FreeNetwork|Okamoto|Tank|Housing|Heikkinen'
TSAN_TARGETS="link_test link_sim_test bus_bridge_test bus_link_status_test session_control_test daemon_test"
TSAN_TESTS='^(Link|LinkSim|Bridge|LinkStatus|SessionControl|Daemon)'


step "firmware images (arm-none-eabi)"
cmake --preset arm >/dev/null
cmake --build --preset arm -j "$jobs"

step "host build and tests (warnings are errors)"
cmake --preset ci -DCIB_ARM_IMAGE_DIR="$PWD/build/arm" >/dev/null
cmake --build --preset ci -j "$jobs"
ctest --preset ci -j "$jobs" --timeout 900

step "the host, the firmware core and the framing under ASan + UBSan, fuzzing"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
# Left out under ASan: the end-to-end sessions, the QEMU runs and the calibration and refraction
# acceptance runs (minutes each, the same code paths as the unit tests, already run by the ci step).
ctest --preset asan -j "$jobs" --timeout 900 -E "$ASAN_SKIP"

step "link, bus, station and daemon under ThreadSanitizer"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target $TSAN_TARGETS
ctest --preset tsan -j "$jobs" --timeout 900 -R "$TSAN_TESTS"

step "all test steps passed"
