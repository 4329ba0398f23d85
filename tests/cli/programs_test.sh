#!/usr/bin/env bash
# `cib` and its programs (host/cli/commands.def): each command answers --help through the dispatcher,
# an unknown or missing command is exit 2, and the light programs load no OpenCV (ldd: every shared
# library the loader maps). Usage: programs_test.sh CLI_DIR [LIBRARY_FREE_EXE...]
set -u
dir=$1; shift
fail=0
no() { echo "FAIL: $*"; fail=1; }

opencv_free() {  # exe: loads no OpenCV (and, with a second argument, no Ceres dependency either)
  local libs; libs=$(ldd "$1") || { no "ldd $1"; return; }
  grep -q libopencv <<<"$libs" && no "$(basename "$1") loads OpenCV"
  [ $# -gt 1 ] && grep -q libglog <<<"$libs" && no "$(basename "$1") loads Ceres' libglog"
  echo "$(basename "$1"): $(grep -c '=>\|^\s*/' <<<"$libs") shared libraries"
}
opencv_free "$dir/cib" bare
for p in adjust bus; do [ -x "$dir/cib-$p" ] && opencv_free "$dir/cib-$p"; done
for exe in "$@"; do opencv_free "$exe" bare; done

# Every command of the table whose program is built answers --help (exit 0, its summary in the text).
while IFS='"' read -r _ name _ program _ summary _; do
  [ -x "$dir/cib-$program" ] || continue
  out=$("$dir/cib" "$name" --help 2>&1) || no "cib $name --help: exit $?"
  grep -qF "$summary" <<<"$out" || no "cib $name --help does not show its summary"
  grep -q "Usage: cib $name" <<<"$out" || no "cib $name --help: usage does not read 'cib $name': $(head -2 <<<"$out")"
done < <(grep -E '^CIB_COMMAND\(' "$(dirname "$0")/../../host/cli/commands.def")
"$dir/cib" --help | grep -q "^  adjust " || no "cib --help does not list adjust"

"$dir/cib" frobnicate > /dev/null 2> /tmp/cib-programs-test.$$; rc=$?
[ $rc -eq 2 ] || no "unknown command: exit $rc, not 2"
grep -q 'unknown command "frobnicate"' /tmp/cib-programs-test.$$ || no "unknown command not named"
"$dir/cib" > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || no "no command: exit $rc, not 2"
rm -f /tmp/cib-programs-test.$$
[ $fail -eq 0 ] && echo "cib programs: ok"
exit $fail
