#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this and nothing else):
#   1. install the Debian packages (tools/setup-debian.sh, idempotent);
#   2. build the Cortex-M firmware images (preset arm), so the QEMU tests can run them;
#   3. build everything with warnings as errors and run every test (preset ci);
#   4. build the host's document readers, the renderer, the measurement, the link and the bus, the
#      firmware core and the framing library with ASan + UBSan, and run their tests and
#      two 60-second libFuzzer runs, the frame decoder's and the documents' (preset asan);
#   5. build the link and the bus with ThreadSanitizer and run the tests of their threads (preset tsan).
# Exit status 0 only if every step passes.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./tools/setup-debian.sh

step() { printf '\n=== %s ===\n' "$*"; }

# What the sanitizer steps leave out or pick (docs/benchmarks.md, "Sanitizers", gives their time).
# ASan + UBSan: every test that does not need the Ceres adjustment (whose build alone would double
# the step); TSan: the link's and the bus's threads (the station and the daemon link the adjustment).
# The tests of the executables not built are skipped (ctest names them *_NOT_BUILT).
ASAN_TARGETS="fw_unit_tests fw_scenario_tests frame_test link_stack_test roundtrip_test fuzz_link fuzz_documents
  json_fields_test scene_io_test frame_renderer_test session_meta_test circle_fit_test lsq_match_test
  session_measurer_test link_port_test link_clock_sync_test link_test link_sim_test bus_command_check_test
  bus_bridge_test bus_link_status_test bus_command_auth_test"
TSAN_TARGETS="link_test link_sim_test bus_bridge_test bus_link_status_test"
# The clock-sync accuracy tests bound a fit on a loaded machine: not a thread test, and TSan's pace
# is not theirs. One at a time: TSan slows the link's threads several times over.
# Tests that are not gtest executables (scripts and whole-program runs: the command line's programs,
# the browser and load tests, the drive's e2e suite) need targets the sanitizer steps do not build.
NOT_SANITIZED='^cli_programs$|^web[.]|^DriveLearningE2e$'
ASAN_SKIP="_NOT_BUILT\$|$NOT_SANITIZED"
TSAN_SKIP="_NOT_BUILT\$|ClockSync|$NOT_SANITIZED"

step "firmware images (arm-none-eabi)"
cmake --preset arm >/dev/null
cmake --build --preset arm -j "$jobs"

step "host build and tests (warnings are errors)"
cmake --preset ci -DCIB_ARM_IMAGE_DIR="$PWD/build/arm" >/dev/null
cmake --build --preset ci -j "$jobs"
ctest --preset ci -j "$jobs" --timeout 900

step "the host's parsers, measurement, link and bus, the firmware core and the framing under ASan + UBSan, fuzzing"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs" --target $ASAN_TARGETS
ctest --preset asan -j "$jobs" --timeout 900 -E "$ASAN_SKIP"

step "the link and the bus under ThreadSanitizer"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target $TSAN_TARGETS
ctest --preset tsan -j 1 --timeout 900 -E "$TSAN_SKIP"

step "all test steps passed"
