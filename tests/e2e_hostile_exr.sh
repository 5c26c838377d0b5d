#!/usr/bin/env bash
# Crafted EXR files (tests/hostile_exr.h) given to every program that reads one: umbra-render as
# its sky.map, umbra-tonemap as its input, umbra-plate as its world map and as its render. Each
# must refuse with exactly one line on stderr, a plain non-zero exit (no signal: the audit's file
# aborted all three with free(): invalid pointer), and no output file, temporary included.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_TONEMAP:?}" "${UMBRA_PLATE:?}" "${UMBRA_HOSTILE_EXR:?}"

for k in wide big escape escape-lib; do
  "$UMBRA_HOSTILE_EXR" "$k" "$T/$k.exr" || fail "umbra-hostile-exr $k"
done
# A real render for umbra-plate's --for (its frame), and a real map for its world.
small_scene
"$UMBRA_RENDER" "$T/small.yaml" --quiet 2> "$T/err" || fail "render: $(cat "$T/err")"

# refused NAME CMD...: runs CMD in an empty output directory; checks rc, stderr, leftovers.
refused() {
  local name=$1; shift
  rm -rf "$T/out" && mkdir "$T/out"
  "$@" > "$T/stdout" 2> "$T/stderr"
  local rc=$? lines
  lines=$(wc -l < "$T/stderr")
  if ((rc == 0 || rc >= 128)); then fail "$name: rc $rc (want 1..127): $(head -c 300 "$T/stderr")"
  elif [[ $lines != 1 ]]; then fail "$name: $lines lines on stderr: $(head -c 600 "$T/stderr")"
  elif [[ -n $(ls -A "$T/out") ]]; then fail "$name: left $(ls -A "$T/out")"
  else pass "$name: rc $rc, one line"; fi
}
# expect NAME TEXT: the last refusal's message contains TEXT (fixed string).
expect() {
  grep -qF -- "$2" "$T/stderr" && pass "$1 says '$2'" || fail "$1: no '$2' in: $(cat "$T/stderr")"
}
no_control() {
  if LC_ALL=C grep -q $'[\x01-\x08\x0b-\x1f\x7f]' "$T/stderr"; then
    fail "$1: raw control bytes in: $(cat -v "$T/stderr")"
  else pass "$1: no control bytes"; fi
}

scene() {  # scene FILE.exr: a small render with FILE.exr as its sky map
  cat > "$T/map.yaml" <<YAML
camera: {model: pinhole, distance: 40, fov: 45, inclination: 80}
image: {width: 16, height: 9, samples: 1}
disk: {outer: 20}
sky: {model: map, map: $1}
output: {path: $T/out/r.exr}
YAML
}

for k in wide escape escape-lib; do
  scene "$T/$k.exr"
  refused "render sky.map $k" "$UMBRA_RENDER" "$T/map.yaml" --quiet
  [[ $k == wide ]] && expect "render $k" "536870913 x 2 pixels"
  [[ $k == escape* ]] && { no_control "render $k"; expect "render $k" '\x1b]0;PWNED\x07'; }
  refused "tonemap $k" "$UMBRA_TONEMAP" "$T/$k.exr" -o "$T/out/t.png"
  # umbra-tonemap sizes its whole pipeline from the header first, so it refuses by memory
  [[ $k == wide ]] && expect "tonemap $k" "536870913x2 image with 3 channels needs"
  if [[ $k == wide ]]; then   # past its own estimate, the reader still refuses the width
    refused "tonemap $k (1T)" env UMBRA_MEMORY_LIMIT=1T "$UMBRA_TONEMAP" "$T/$k.exr" \
      -o "$T/out/t.png"
    expect "tonemap $k (1T)" "at most 178956970 pixels wide"
  fi
  [[ $k == escape* ]] && { no_control "tonemap $k"; expect "tonemap $k" '\x1b]0;PWNED\x07'; }
  refused "plate world $k" "$UMBRA_PLATE" "$T/$k.exr" --for "$T/small.exr" --size 64x32 \
    -o "$T/out/p.exr"
  [[ $k == escape* ]] && no_control "plate world $k"
  refused "plate --for $k" "$UMBRA_PLATE" "$T/$k.exr" --for "$T/$k.exr" --size 64x32 \
    -o "$T/out/p.exr"
  [[ $k == escape* ]] && no_control "plate --for $k"
done

# 16384 x 8192 of three half channels: 1.5 GiB as floats, refused under a 1 GiB limit.
export UMBRA_MEMORY_LIMIT=1G
scene "$T/big.exr"
refused "render sky.map big (1G)" "$UMBRA_RENDER" "$T/map.yaml" --quiet
expect "render big" "big.exr: reading 3 channels of 16384x8192 needs 1.5 GiB of memory"
refused "tonemap big (1G)" "$UMBRA_TONEMAP" "$T/big.exr" -o "$T/out/t.png"
expect "tonemap big" "big.exr: tone-mapping of its 16384x8192 image with 3 channels needs"
refused "plate world big (1G)" "$UMBRA_PLATE" "$T/big.exr" --for "$T/small.exr" --size 64x32 \
  -o "$T/out/p.exr"
expect "plate big" "needs 1.5 GiB of memory"
unset UMBRA_MEMORY_LIMIT
finish
