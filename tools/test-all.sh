#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this and nothing else):
#   1. install the Debian packages (tools/setup-debian.sh, idempotent);
#   2. build the Cortex-M firmware images (preset arm), so the QEMU tests can run them;
#   3. build everything with warnings as errors and run every test (preset ci);
#   4. build the firmware core and the framing library with ASan + UBSan and run their tests and a
#      60-second libFuzzer run (preset asan).
# Exit status 0 only if every step passes.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./tools/setup-debian.sh

step() { printf '\n=== %s ===\n' "$*"; }

step "firmware images (arm-none-eabi)"
cmake --preset arm >/dev/null
cmake --build --preset arm -j "$jobs"

step "host build and tests (warnings are errors)"
cmake --preset ci -DCIB_ARM_IMAGE_DIR="$PWD/build/arm" >/dev/null
cmake --build --preset ci -j "$jobs"
ctest --preset ci -j "$jobs" --timeout 900

step "firmware core and framing under ASan + UBSan, fuzzing"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan -j "$jobs" --timeout 900

step "all test steps passed"
