#!/usr/bin/env bash
# umbra-tonemap against what can go wrong around a run: outputs that are devices, FIFOs, links,
# directories, unwritable places, the input or the OCIO config (refused before any work, left as
# they were); a full disk for every format (non-zero exit, one line, nothing left); TERM during
# the write (no temporary left, and it was hidden), an inherited SIG_IGN for HUP kept; a tiny EXR
# declaring a huge picture (refused from its header with the size, under UMBRA_MEMORY_LIMIT and
# under ulimit -v); a channel name holding a terminal escape (escaped in the message).
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_TONEMAP:?}" "${UMBRA_TONEMAP_FIXTURE:?}"
TM="$UMBRA_TONEMAP"
FX="$UMBRA_TONEMAP_FIXTURE"
CHROMA=(--attrib:type=float[8] chromaticities "0.713,0.293,0.165,0.830,0.128,0.044,0.32168,0.33767")
root=0; [ "$(id -u)" = 0 ] && root=1

command -v oiiotool > /dev/null || { fail "oiiotool not installed (tools/install-deps.sh)"; finish; }
# grey: small; noise: encodes to more than the 256 KiB "disk" in every format (JPEG ~330 KiB,
# PNG ~630 KiB, EXR ~1 MiB, TIFF ~1.5 MiB); big: a 16-bit TIFF that takes a while to encode,
# time for a signal to arrive.
oiiotool --pattern constant:color=0.18,0.18,0.18 64x32 3 "${CHROMA[@]}" -d float -o "$T/grey.exr" \
         --pattern noise:type=uniform 512x512 3 "${CHROMA[@]}" -d half -o "$T/noise.exr" \
         --pattern noise:type=uniform 2048x2048 3 "${CHROMA[@]}" -d half -o "$T/big.exr" \
  || fail "making the inputs"
"$FX" zeros "$T/huge.exr" 16384 8192 || fail "making huge.exr"
"$FX" channel "$T/hostile.exr" $'\e]0;PWNED\a' || fail "making hostile.exr"
[ "$(stat -c %s "$T/huge.exr")" -lt 1000000 ] && pass "huge.exr: 16384x8192 in $(stat -c %s "$T/huge.exr") bytes" \
  || fail "huge.exr is $(stat -c %s "$T/huge.exr") bytes"

# start NAME CMD...: runs CMD in the background (at most nproc at once) -> $T/NAME.{rc,err}
maxjobs=$(nproc 2> /dev/null || echo 2)
start() {
  local name="$1"; shift
  while [ "$(jobs -rp | wc -l)" -ge "$maxjobs" ]; do wait -n; done
  ( "$@" > /dev/null 2> "$T/$name.err"; echo $? > "$T/$name.rc" ) &
}
# refused NAME PATTERN: exit non-zero, one line matching PATTERN, no raw escape byte
refused() {
  local name="$1" pat="$2" rc msg; rc=$(cat "$T/$name.rc"); msg=$(cat "$T/$name.err")
  [ "$rc" != 0 ] || { fail "$name: exit 0"; return 1; }
  [ "$(wc -l < "$T/$name.err")" -eq 1 ] || { fail "$name: not one line: $msg"; return 1; }
  grep -q -- "$pat" "$T/$name.err" || { fail "$name: message lacks '$pat': $msg"; return 1; }
  ! grep -q $'\e' "$T/$name.err" || { fail "$name: raw escape byte in the message"; return 1; }
  pass "$name: rc $rc: $msg"
}
# run_refused NAME PATTERN CMD...: both at once, for runs that must come one after the other
run_refused() { local n="$1" p="$2"; shift 2; start "$n" "$@"; wait; refused "$n" "$p"; }

# --- the runs that need no order, all at once ---
mkfifo "$T/fifo.png"
echo keep > "$T/target.png"
ln -s target.png "$T/link.png"
mkdir "$T/dir.png" "$T/fsize" "$T/tmpfs" "$T/sig"
cp "$T/grey.exr" "$T/grey_copy.exr"
ln "$T/grey.exr" "$T/hardlink.png"
cp "$UMBRA_SOURCE_DIR/ocio/config.ocio" "$T/config.png"
cp "$T/config.png" "$T/config_copy"
have_tmpfs=0
if ((root)) && mount -t tmpfs -o size=256k tmpfs "$T/tmpfs" 2> /dev/null; then
  have_tmpfs=1
  trap 'umount "$T/tmpfs" 2> /dev/null' EXIT
else
  echo "note: no small tmpfs (needs root and mount); a file-size limit stands in for it"
fi
limited() { (trap '' XFSZ; ulimit -f 256; exec "$@"); } # 256 KiB per file: EFBIG past it
# ulimit -v KiB, except under sanitizers (their runtimes reserve terabytes of address space)
vlimit() { local kib="$1"; shift; (((sanitized)) || ulimit -v "$kib"; exec "$@"); }

start fifo "$TM" "$T/grey.exr" -o "$T/fifo.png"
start symlink "$TM" "$T/grey.exr" -o "$T/link.png"
# a missing input: the output is refused first, so the message is about the output
start directory "$TM" "$T/none.exr" -o "$T/dir.png"
start slash "$TM" "$T/none.exr" -o "$T/x.png/"
start proc "$TM" "$T/none.exr" -o /proc/x.png
start hard_link "$TM" "$T/grey.exr" -o "$T/hardlink.png"
start config "$TM" "$T/grey.exr" --config "$T/config.png" -o "$T/config.png"
for e in png jpg tif exr; do
  if ((have_tmpfs)); then
    start "tmpfs_$e" "$TM" "$T/noise.exr" -o "$T/tmpfs/t.$e"
  else
    start "fsize_$e" limited "$TM" "$T/noise.exr" -o "$T/fsize/t.$e"
  fi
done
# the header's 16384x8192 is refused before allocating, naming the file and the size
# (ulimit -v 4 GiB bounds these runs whatever happens: the unfixed program took 9.6 GB)
UMBRA_MEMORY_LIMIT=1G start memory_env vlimit 4194304 "$TM" "$T/huge.exr" -o "$T/huge.png"
UMBRA_MEMORY_LIMIT=1G start memory_sheet vlimit 4194304 "$TM" "$T/huge.exr" -o "$T/huge.png" --contact-sheet
if ((!sanitized)); then
  env -u UMBRA_MEMORY_LIMIT bash -c 'ulimit -v 3145728; exec "$@"' - "$TM" "$T/huge.exr" \
    -o "$T/huge.png" 2> "$T/memory_rlimit.err"; echo $? > "$T/memory_rlimit.rc"
fi
start hostile_channel "$TM" "$T/hostile.exr" -o "$T/hostile.png"
wait
if ((have_tmpfs)); then
  for e in png jpg tif exr; do refused "tmpfs_$e" "t.$e: cannot write: No space left on device"; done
  [ -z "$(ls -A "$T/tmpfs")" ] && pass "full tmpfs: nothing left" \
    || fail "full tmpfs: left $(ls -A "$T/tmpfs" | tr '\n' ' ')"
  umount "$T/tmpfs"; trap - EXIT
else
  for e in png jpg tif exr; do refused "fsize_$e" "t.$e: cannot write: File too large"; done
  [ -z "$(ls -A "$T/fsize")" ] && pass "file-size limit: nothing left" \
    || fail "file-size limit: left $(ls -A "$T/fsize" | tr '\n' ' ')"
fi

refused fifo "fifo.png: cannot write: it is a FIFO"
[ -p "$T/fifo.png" ] && pass "the FIFO is still a FIFO" || fail "FIFO replaced"
refused symlink "link.png: cannot write: it is a symbolic link"
[ -L "$T/link.png" ] && [ "$(cat "$T/target.png")" = keep ] && pass "link and target untouched" \
  || fail "symlink or its target changed"
refused directory "dir.png: cannot write: it is a directory"
refused slash "x.png/: cannot write: the path ends in '/'"
refused proc "/proc/x.png: cannot write"
refused hard_link "hardlink.png: cannot write: it is the input"
cmp -s "$T/grey.exr" "$T/grey_copy.exr" && pass "the input is intact" || fail "input changed"
refused config "config.png: cannot write: it is the input"
cmp -s "$T/config.png" "$T/config_copy" && pass "the OCIO config is intact" || fail "config changed"
refused memory_env "huge.exr: tone-mapping of its 16384x8192 image with 3 channels needs 3.4 GiB of memory, more than the 1.0 GiB available"
refused memory_sheet "huge.exr: a contact sheet of its 16384x8192 image with 3 channels needs .* GiB of memory, more than the 1.0 GiB available"
((sanitized)) || refused memory_rlimit "huge.exr: tone-mapping of its 16384x8192 image with 3 channels needs 3.4 GiB of memory, more than the .* available"
[ ! -e "$T/huge.png" ] && pass "no picture from the refused runs" || fail "huge.png written"
refused hostile_channel 'lacks R, G or B (channels: \\x1b\]0;PWNED\\x07)'

# --- devices: a private node first; /dev/null only once that one was refused, so that a
# writer that replaces devices never gets the system's ---
if ((root)) && mknod "$T/dev.png" c 1 3 2> /dev/null; then
  run_refused device "dev.png: cannot write: it is a character device" "$TM" "$T/grey.exr" -o "$T/dev.png" \
    && [ -c "$T/dev.png" ] && pass "the device node is still a device node" \
    && run_refused dev_null "/dev/null: cannot write: it is a character device" "$TM" "$T/grey.exr" -o /dev/null
else
  run_refused dev_null "/dev/null: cannot write" "$TM" "$T/grey.exr" -o /dev/null
fi
[ -c /dev/null ] && pass "/dev/null is still a character device" || fail "/dev/null is no longer a device"

# --- signals: TERM removes the temporary (which is hidden); a HUP ignored by the parent stays
# ignored (the run lives on) ---
wait_temp() { # wait_temp DIR: until a temporary appears there (at most ~30 s)
  for _ in $(seq 600); do
    ls -A "$1" | grep -q 'tmp' && return 0
    sleep 0.05
  done
  return 1
}
"$TM" "$T/big.exr" -o "$T/sig/t.tif" 2> "$T/sig_term.err" &
pid=$!
if wait_temp "$T/sig"; then
  tmp=$(ls -A "$T/sig")
  kill -TERM "$pid"; wait "$pid"; rc=$?
  case "$tmp" in .t.tif.tmp.*) pass "the temporary is hidden: $tmp" ;;
                 *) fail "temporary name '$tmp' (want .t.tif.tmp.<pid>.<n>)" ;; esac
  [ "$rc" = 143 ] && [ -z "$(ls -A "$T/sig")" ] && pass "TERM during the write: rc 143, nothing left" \
    || fail "TERM: rc $rc, left: $(ls -A "$T/sig" | tr '\n' ' ')"
else
  kill "$pid" 2> /dev/null; wait "$pid"; fail "no temporary appeared during the write"
fi
(trap '' HUP; exec "$TM" "$T/big.exr" -o "$T/sig/h.tif") 2> "$T/sig_hup.err" &
pid=$!
if wait_temp "$T/sig"; then
  # the run must finish as if nothing happened, however fast the machine encodes
  kill -HUP "$pid"; wait "$pid"; rc=$?
  [ "$rc" = 0 ] && [ -f "$T/sig/h.tif" ] && [ "$(ls -A "$T/sig")" = h.tif ] \
    && pass "a HUP ignored by the parent stays ignored: rc 0, h.tif published" \
    || fail "ignored HUP: rc $rc, $(ls -A "$T/sig" | tr '\n' ' ') $(cat "$T/sig_hup.err")"
  rm -f "$T/sig/h.tif"
else
  kill "$pid" 2> /dev/null; wait "$pid"; fail "no temporary appeared during the HUP run"
fi
[ -z "$(ls -A "$T" | grep -E '^\..*tmp')" ] && pass "no temporary left in $T" || fail "temporaries left"
finish
