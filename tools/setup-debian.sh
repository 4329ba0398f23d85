#!/usr/bin/env bash
# Installs exactly the Debian 12 packages CIB Station needs to build, test and run.
# Idempotent: packages already present are left alone; apt-get update runs only when
# something is missing. The one list of packages is DEBIAN_PACKAGES below.
set -euo pipefail

DEBIAN_PACKAGES=(
  # build
  cmake ninja-build g++ pkg-config git
  # adjustment and geometry
  libceres-dev libeigen3-dev
  # image capture, rendering and measurement (aruco lives in contrib); opencv-doc ships OpenCV's
  # real chessboard photographs (examples/data/left01..14.jpg), used in place by the calibration
  # test and benchmark against OpenCV (tools/bench/calibrate/opencv_samples.sh)
  libopencv-dev libopencv-contrib-dev opencv-doc
  # tethered cameras; dpkg-dev, make and patch build libgphoto2's virtual camera from Debian's
  # own source package for the tests (tools/vcamera/build.sh)
  libgphoto2-dev dpkg-dev make patch
  # GenICam cameras (GigE Vision, USB3 Vision) through Aravis; aravis.pc needs libusb's; aravis-tools
  # has arv-fake-gv-camera, Aravis's fake GigE camera the tests run on 127.0.0.1
  libaravis-dev libusb-1.0-0-dev aravis-tools
  # EXIF and maker notes of the cameras' files; RAW files decoded for measurement
  libexiv2-dev libraw-dev
  # serial ports and host GPIO lines
  libserialport-dev libgpiod-dev
  # the protocol and the bus (lcm.pc needs glib's pkg-config file)
  liblcm-dev liblcm-bin libglib2.0-dev
  # who may command the station: HMAC-SHA256 of the bus commands
  libssl-dev
  # report plots: PLplot with its cairo devices (PNG, PDF; SVG is PLplot's own)
  libplplot-dev plplot-driver-cairo
  # the operator's page: HTTP server, the charting library it serves; its browser test
  libcpp-httplib-dev libjs-dygraphs chromium chromium-driver python3-selenium
  # command line, configuration, JSON, logging
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libspdlog-dev
  # tests: unit tests, the libFuzzer harness with sanitizers
  libgtest-dev clang libclang-rt-14-dev
  # firmware images and hardware-in-the-loop
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  # python tools (scripted acquisition, plots, benchmarks)
  python3 python3-venv python3-pip
)

missing=()
for p in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all ${#DEBIAN_PACKAGES[@]} Debian packages present"
fi

# The Python tools' PyPI packages (tools/requirements.txt) in a virtualenv at .venv/ of the tree
# (Debian 12's pip refuses system-wide installs, PEP 668); tests/daemon runs tools/scripts/acquire.py
# with .venv/bin/python, tests/daemon/export_test the colmap_*.py scripts. Idempotent: nothing is
# installed when the packages import already. A pip that cannot reach PyPI is a warning, not a
# failure: the tests that need `lcm` or `pycolmap` then skip, saying so.
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
if "$venv/bin/python" -c 'import lcm, pycolmap' 2>/dev/null; then
  echo "setup: Python packages present in $venv"
elif "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/tools/requirements.txt"; then
  echo "setup: Python packages installed in $venv ($(grep -v '^#' "$root/tools/requirements.txt" | cut -d'#' -f1 | xargs))"
else
  echo "setup: warning: pip could not install tools/requirements.txt into $venv (no PyPI?); the acquire.py and pycolmap tests will skip"
fi

# libgphoto2's virtual camera (the vusb port driver), which Debian's binary packages lack, built from
# Debian's source package into build/vcamera for the tests of the gphoto2 source (cached: a second run
# does nothing; the tests say so and skip where it was never built).
"$root/tools/vcamera/build.sh"
