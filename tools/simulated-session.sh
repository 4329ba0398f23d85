#!/usr/bin/env bash
# The main job: installs what is needed, builds, and runs a complete simulated station session —
# the firmware emulator (cibfw-sim) steps, homes and triggers; the synthetic camera renders each
# exposure; the host pairs, stores and measures every frame, re-shoots bad stops, adjusts block I,
# then blocks I and II together — and prints the adjustment summary and where the report is.
# It runs under cibd, which prints the address of the operator's page first: open it to watch the
# session and pause, continue or abort it (docs/daemon.md).
#   ./tools/simulated-session.sh [extra cibd options, e.g. --http 127.0.0.1:8081]
# Sessions go to ./sessions (or $CIB_SESSIONS).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./tools/setup-debian.sh
cmake --preset dev >/dev/null
cmake --build --preset dev -j "$jobs" --target cib cibd cibfw-sim

exec ./build/dev/host/cli/cibd --emulator --session --output "${CIB_SESSIONS:-sessions}" \
  --emulator-arg=--speed=4 "$@"
