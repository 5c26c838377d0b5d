#!/usr/bin/env bash
# e2e_sequence.sh - a sequence through the trace cache (docs/sequences.md): the frames shaded
# from it hold the same values as each frame rendered alone, the stats and stderr say how each
# frame was made, and a budget too small falls back to tracing every frame, saying so once.
source "$(dirname "$0")/lib_e2e.sh"

cat > "$T/seq.yaml" <<YAML
camera: {model: pinhole, distance: 46, fov: 42, inclination: 80}
image: {width: 12, height: 8, samples: 2}
disk: {inner: 3.85, outer: 14, temperature: 9000, profile: shakura-sunyaev, turbulence: true,
       thickness: 0.15, opacity: 3}
sky: {model: starfield, density: 20000, drift: 0.024, exposure: 40}
output: {path: $T/seq.####.exr, aovs: all}
YAML

# Every channel of every pixel (headers differ: they carry timings).
dump() {
  local args=()
  for y in 0 1 2 3 4 5 6 7; do for x in 0 1 2 3 4 5 6 7 8 9 10 11; do args+=(--pixel "$x" "$y"); done; done
  "$UMBRA_EXRCHECK" "$1" "${args[@]}"
}

for f in 0 1 2; do
  "$UMBRA_RENDER" "$T/seq.yaml" --frames "$f" -o "$T/alone.####.exr" -q || fail "frame $f alone"
done

if "$UMBRA_RENDER" "$T/seq.yaml" --frames 0-2 --stats "$T/seq.####.json" 2> "$T/seq.err"; then
  pass "a 3-frame sequence renders"
else
  fail "a 3-frame sequence: $(cat "$T/seq.err")"
fi
for f in 0 1 2; do
  if [ "$(dump "$T/seq.000$f.exr")" = "$(dump "$T/alone.000$f.exr")" ] && [ -n "$(dump "$T/seq.000$f.exr")" ]; then
    pass "frame $f of the sequence equals the frame alone, every channel"
  else
    fail "frame $f of the sequence differs from the frame alone"
  fi
done
[ "$(dump "$T/seq.0000.exr")" != "$(dump "$T/seq.0002.exr")" ] && pass "the frames move" ||
  fail "frames 0 and 2 are the same: the comparison says little"
grep -q '"cache": {"used": true, "frame": "recorded", "bytes": [1-9]' "$T/seq.0000.json" &&
  grep -q '"cache": {"used": true, "frame": "shaded"' "$T/seq.0002.json" &&
  pass "stats: frame 0 recorded, frame 2 shaded, with the cache's size" ||
  fail "stats cache lines: $(grep cache "$T"/seq.000*.json)"
grep -q 'trace cache: .* recorded for the next frames' "$T/seq.err" &&
  [ "$(grep -c 'shaded from the .* cache' "$T/seq.err")" = 2 ] &&
  pass "stderr reports the cache and its size" || fail "stderr: $(cat "$T/seq.err")"

# A budget too small: every frame traced, said once, the same values.
if "$UMBRA_RENDER" "$T/seq.yaml" --frames 0-1 --cache-memory 1K -o "$T/tiny.####.exr" \
     --stats "$T/tiny.####.json" 2> "$T/tiny.err"; then
  [ "$(grep -c 'trace cache not used (it needs at least .* more than --cache-memory 1.0 KiB)' "$T/tiny.err")" = 1 ] &&
    pass "a tiny --cache-memory is reported once on stderr" || fail "tiny budget stderr: $(cat "$T/tiny.err")"
  grep -q '"cache": {"used": false, "frame": "traced", "bytes": [0-9]*, "reason": "it needs at least' "$T/tiny.0001.json" &&
    pass "stats say why the cache was not used" || fail "tiny budget stats: $(grep cache "$T"/tiny.0001.json)"
  [ "$(dump "$T/tiny.0001.exr")" = "$(dump "$T/alone.0001.exr")" ] &&
    pass "traced per frame, the values are the same" || fail "tiny budget changes the values"
else
  fail "a tiny --cache-memory fails the render: $(cat "$T/tiny.err")"
fi

# A single image has no cache line; a bad budget is refused before anything is rendered.
"$UMBRA_RENDER" "$T/seq.yaml" -o "$T/single.exr" --stats "$T/single.json" -q &&
  ! grep -q '"cache"' "$T/single.json" && pass "a single image has no cache entry" ||
  fail "single image stats: $(grep cache "$T/single.json")"
"$UMBRA_RENDER" "$T/seq.yaml" --frames 0-1 --cache-memory 12Q -o "$T/bad.####.exr" 2> "$T/bad.err"
rc=$?
[ "$rc" = 2 ] && grep -q "cache-memory: '12Q' is not allowed" "$T/bad.err" && [ ! -e "$T/bad.0000.exr" ] &&
  pass "--cache-memory 12Q is refused (exit 2)" || fail "--cache-memory 12Q: rc $rc, $(cat "$T/bad.err")"
finish
