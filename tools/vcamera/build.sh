#!/usr/bin/env bash
# libgphoto2's virtual camera, for testing the station's gphoto2 source against the real library
# without a camera (docs/capture.md). Debian's binary packages lack it; its own source package
# builds it. Under OUT (default build/vcamera):
#
#   iolibs/vusb.so    the vusb port driver: a PTP camera (a Nikon D750 to libgphoto2) in-process,
#                     whose pictures are the JPEG files of $VCAMERA_DIR/DCIM; load with IOLIBS=OUT/iolibs
#   camlibs/ptp2.so   Debian's own ptp2 camlib (the same release, so not built again), alone in its
#                     folder so that libgphoto2 loads no other; load with CAMLIBS=OUT/camlibs
#
# Built from `apt-get source libgphoto2` (the installed version, through a private deb-src list and
# apt state under OUT: the machine's apt configuration is not touched), with the test switches of
# vusb-test-switches.patch (what each does is in the patch), configured with --enable-vusb in
# libgphoto2_port alone and linked against Debian's libgphoto2_port. Cached: a second run with the
# same version and patch does nothing. Prints the seconds it took (docs/benchmarks.md).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/build/vcamera}
version=$(dpkg-query -W -f='${Version}' libgphoto2-dev)
key=$(cat "$here/vusb-test-switches.patch" "$0" | sha256sum | cut -c1-12)
stamp="$out/stamp-$version-$key"
if [ -f "$stamp" ] && [ -f "$out/iolibs/vusb.so" ]; then
  echo "setup: libgphoto2 virtual camera present in $out"
  exit 0
fi
start=$(date +%s.%N)
rm -rf "$out"
mkdir -p "$out/apt/lists/partial" "$out/apt/cache/archives/partial" "$out/apt/sources.list.d" "$out/src"
log="$out/build.log"
trap 'echo "setup: building the virtual camera failed; its log: $log" >&2; tail -n 30 "$log" >&2' ERR

# The machine's Debian sources, as deb-src (deb822 files and one-line lists alike).
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  grep -q 'debian' "$f" || continue
  sed 's/^Types:.*/Types: deb-src/' "$f" >"$out/apt/sources.list.d/$(basename "$f")"
done
if [ -f /etc/apt/sources.list ]; then
  sed -n 's/^deb \(.*debian.*\)/deb-src \1/p' /etc/apt/sources.list >"$out/apt/sources.list"
else
  : >"$out/apt/sources.list"
fi
apt=(apt-get -q -o "Dir::Etc::SourceList=$out/apt/sources.list" -o "Dir::Etc::SourceParts=$out/apt/sources.list.d"
     -o "Dir::State::Lists=$out/apt/lists" -o "Dir::Cache=$out/apt/cache")
{
  "${apt[@]}" update
  cd "$out/src"
  "${apt[@]}" source --download-only "libgphoto2=$version"
  dpkg-source -x libgphoto2_*.dsc libgphoto2
  cd libgphoto2
  patch -p1 <"$here/vusb-test-switches.patch"
  cd libgphoto2_port
  ./configure --enable-vusb --disable-nls --disable-serial --disable-disk --disable-ptpip \
              --with-libusb-1.0=no --with-libusb=no --with-libexif=no
  # The driver alone, against Debian's libgphoto2_port (not the one of this tree).
  make vusb.la iolib_libadd=-lgphoto2_port iolib_dependencies=
} >"$log" 2>&1

mkdir -p "$out/iolibs" "$out/camlibs"
cp "$out/src/libgphoto2/libgphoto2_port/.libs/vusb.so" "$out/iolibs/"
ln -s "$(pkg-config --variable=driverdir libgphoto2)/ptp2.so" "$out/camlibs/ptp2.so"
rm -rf "$out/src" "$out/apt"
touch "$stamp"
awk -v out="$out" -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "setup: libgphoto2 virtual camera built in %s (%.0f s)\n", out, e - s }'
