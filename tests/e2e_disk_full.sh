#!/usr/bin/env bash
# A full disk or a file size limit: umbra-render and umbra-plate exit 1 with one line naming the
# file and the reason, and leave nothing (no temporary, no partial file); a failed --stats
# write publishes neither the stats nor the EXR. The full disk is a 1 MiB tmpfs (needs root, as
# CI runs; skipped with a message otherwise); the size limit is ulimit -f.
source "$(dirname "$0")/lib_e2e.sh"
# A write error must not hang a program (the library's lock once did): each run is bounded,
# status 124 from timeout is a hang.
: "${UMBRA_PLATE:?}"
small_scene
S="$T/small.yaml"

one_line_fail() { # one_line_fail WHAT EXPECTED-TEXT RC
  local lines
  lines=$(wc -l < "$T/err")
  if [ "$3" -eq 1 ] && [ "$lines" -eq 1 ] && grep -qF -- "$2" "$T/err"; then
    pass "$1: rc 1, one line: $(cat "$T/err")"
  else
    fail "$1: rc $3, stderr: $(cat "$T/err")"
  fi
}

# ulimit -f: the file size limit, with SIGXFSZ at its default action (it would kill the program
# and leave its temporary) and ignored by the parent
mkdir "$T/lim"
(ulimit -f 4; exec timeout 60 "$UMBRA_RENDER" "$S" -o "$T/lim/a.exr" --quiet) 2> "$T/err"
one_line_fail "ulimit -f 4, SIGXFSZ default" "a.exr: cannot write: File too large" $?
(trap '' XFSZ; ulimit -f 4; exec timeout 60 "$UMBRA_RENDER" "$S" -o "$T/lim/a.exr" --quiet) 2> "$T/err"
one_line_fail "ulimit -f 4, SIGXFSZ ignored" "a.exr: cannot write: File too large" $?
timeout 60 "$UMBRA_RENDER" "$S" -o "$T/world.exr" --set image.width=128 --set image.height=64 --quiet 2> "$T/err" \
  || fail "world map: $(cat "$T/err")"
(ulimit -f 4; exec timeout 60 "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/lim/p.exr") 2> "$T/err"
one_line_fail "plate, ulimit -f 4" "p.exr: cannot write: File too large" $?
[ -z "$(ls -A "$T/lim")" ] && pass "nothing left under the size limit" || fail "left: $(ls -A "$T/lim")"

M="$T/full"
mkdir "$M"
if ! mount -t tmpfs -o size=1m tmpfs "$M" 2> "$T/mount.err"; then
  echo "skipping the full-disk checks: cannot mount a tmpfs ($(cat "$T/mount.err"))"
  finish
fi
trap 'umount "$M" 2> /dev/null' EXIT

# a render bigger than the disk (about 2.5 MB uncompressed)
timeout 60 "$UMBRA_RENDER" "$S" -o "$M/big.exr" --set output.compression=none --set image.width=192 \
  --set image.height=108 --quiet 2> "$T/err"
one_line_fail "render on a 1 MiB tmpfs" "big.exr: cannot write: No space left on device" $?
[ -z "$(ls -A "$M")" ] && pass "nothing left on the full disk" || fail "left: $(ls -A "$M")"

# a full disk where only the stats go: the EXR (on another disk) is not published either
dd if=/dev/zero of="$M/fill" bs=64k 2> /dev/null
timeout 60 "$UMBRA_RENDER" "$S" -o "$T/st.exr" --stats "$M/st.json" --quiet 2> "$T/err"
one_line_fail "--stats on a full disk" "st.json: cannot write: No space left on device" $?
[ ! -e "$T/st.exr" ] && pass "the EXR is not published when the stats fail" || fail "st.exr published without its stats"
[ "$(ls -A "$M")" = fill ] && ! ls -A "$T" | grep -q '\.tmp\.' && pass "no temporary left" \
  || fail "left: $(ls -A "$M") $(ls -A "$T" | grep '\.tmp\.')"

# the EXR itself on the full disk, and the plate
timeout 60 "$UMBRA_RENDER" "$S" -o "$M/s.exr" --quiet 2> "$T/err"
one_line_fail "render on a full disk" "s.exr: cannot write: No space left on device" $?
timeout 60 "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$M/p.exr" 2> "$T/err"
one_line_fail "plate on a full disk" "p.exr: cannot write: No space left on device" $?
[ "$(ls -A "$M")" = fill ] && pass "nothing left by the render or the plate" || fail "left: $(ls -A "$M")"

umount "$M" && trap - EXIT
finish
