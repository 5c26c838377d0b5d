#!/usr/bin/env bash
# A keyframed sequence end to end: config/scenes/flyby.yaml renders, each frame's header carries
# its number, scene time, frame rate (framesPerSecond, timeCode) and the keyframed values, which
# move between frames as the curves say; --frames takes compositor lists and refuses bad ones;
# stats files follow the EXR's # padding.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_EXRSTDATTR:?}"
S="$UMBRA_SOURCE_DIR/config/scenes/flyby.yaml"
small=(--set image.width=32 --set image.height=18 --quiet)
"$UMBRA_RENDER" "$S" "${small[@]}" -o "$T/f.##.exr" --stats "$T/s.json" --frames 0-12x12,47 \
  2> "$T/err" && pass "flyby renders 3 frames" || fail "flyby: $(cat "$T/err")"
names=$(cd "$T" && ls f.* s.* | tr '\n' ' ')
[ "$names" = "f.00.exr f.12.exr f.47.exr s.00.json s.12.json s.47.json " ] \
  && pass "0-12x12,47: frames 0 12 47, stats padded like the EXR's ##" || fail "files: $names"
# equal as numbers (umbra-exrcheck prints the shortest form: 3e+01)
is() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 == b + 0) }'; }
attr() { "$UMBRA_EXRCHECK" "$T/f.$1.exr" --attr "$2"; }
is "$(attr 12 umbra:frame)" 12 && is "$(attr 12 umbra:time)" 1 \
  && pass "frame 12 at 12 fps: umbra:frame 12, umbra:time 1 s" || fail "frame/time: $(attr 12 umbra:frame) $(attr 12 umbra:time)"
is "$(attr 47 umbra:time)" 3.9166666666666665 && pass "frame 47: 47/12 s" || fail "time 47: $(attr 47 umbra:time)"
std=$("$UMBRA_EXRSTDATTR" "$T/f.47.exr" | tr '\n' ' ')
[ "$std" = "framesPerSecond=12/1 timeCode=00:00:03:11 " ] \
  && pass "framesPerSecond 12/1, timeCode 00:00:03:11 (47 = 3 s 11 frames)" || fail "std attrs: $std"
# the keyframed values: azimuth is linear 0 -> 120 over 4 s; inclination starts on its key 80
is "$(attr 12 umbra:anim:camera.azimuth)" 30 && is "$(attr 47 umbra:anim:camera.azimuth)" 117.5 \
  && is "$(attr 00 umbra:anim:camera.inclination)" 80 \
  && pass "umbra:anim:camera.azimuth 30 at 1 s, 117.5 at 47/12 s; inclination 80 at its key" \
  || fail "anim: $(attr 12 umbra:anim:camera.azimuth) $(attr 47 umbra:anim:camera.azimuth) $(attr 00 umbra:anim:camera.inclination)"
"$UMBRA_EXRCHECK" "$T/f.00.exr" --attrs | grep -c "^umbra:anim:" | grep -qx 3 \
  && pass "three animated keys recorded" || fail "anim attrs: $("$UMBRA_EXRCHECK" "$T/f.00.exr" --attrs | grep anim)"
attr 12 umbra:scene | grep -q "azimuth: {keys: \[\[0, 0\], \[4, 120\]\], interpolation: linear}" \
  && attr 12 umbra:scene | grep -q "time: 1$" \
  && pass "umbra:scene keeps the curves and the frame's time" || fail "scene yaml"
# a single render of the animated scene at animation.time: the values there, no frame number
"$UMBRA_RENDER" "$S" "${small[@]}" -o "$T/one.exr" --set animation.time=2 \
  && is "$("$UMBRA_EXRCHECK" "$T/one.exr" --attr umbra:anim:camera.azimuth)" 60 \
  && ! "$UMBRA_EXRCHECK" "$T/one.exr" --attr umbra:frame > /dev/null 2>&1 \
  && pass "a single render evaluates the curves at animation.time" || fail "single render"
# frame-range syntax
mkdir "$T/bad"
for bad in 1- 5-2 1-9x0 x 1,,2 1-3,2 1-100000000 -3; do
  "$UMBRA_RENDER" "$S" "${small[@]}" -o "$T/bad/b.exr" --frames "$bad" 2> "$T/bad.err"
  rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l < "$T/bad.err")" = 1 ] && grep -q "^umbra-render: --frames: '$bad' .*N-MxSTEP" "$T/bad.err" \
    && pass "--frames $bad refused in one line" || fail "--frames $bad: rc $rc $(cat "$T/bad.err")"
done
[ -n "$(ls "$T/bad")" ] && fail "a refused --frames wrote a file" || pass "refused lists write nothing"
# a keyframe the range check refuses, from --set, names the key
"$UMBRA_RENDER" "$S" "${small[@]}" --set 'camera.inclination={keys: [[0, 60], [1, 200]]}' 2> "$T/k.err"
grep -q "camera.inclination.keys\[1\]: the curve reaches 200 at t = 1 s (allowed: 0 to 180 degrees)" "$T/k.err" \
  && pass "--set keyframes are range-checked" || fail "keys --set: $(cat "$T/k.err")"
"$UMBRA_RENDER" --keys | grep -q '^| `camera.azimuth` | float .*(keyframes)\* |$' \
  && ! "$UMBRA_RENDER" --keys | grep -q '^| `image.width` .*keyframes' \
  && pass "--keys marks the keys that take keyframes" || fail "--keys"
finish
