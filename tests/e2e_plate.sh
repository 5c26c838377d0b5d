#!/usr/bin/env bash
# umbra-plate and the compositor's path end to end: a render with sky.model: map, the plate made
# for it, lensed by its stmap.R/G with oiiotool --st_warp (an STMap from outside the project),
# against the render's own sky; the equatorial plate is the map rolled by half a turn; errors.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_PLATE:?}"
command -v oiiotool > /dev/null || { echo "oiiotool not found (openimageio-tools)"; exit 1; }

# A tinted 12-degree checker: flat squares, so wherever the frame, the turn and the exposure are
# right the lensed plate equals the render to float precision, and a wrong one shows everywhere.
oiiotool --pattern checker:width=18:height=18:color1=1,1,1:color2=0.4,0.4,0.4 540x270 3 \
  --pattern constant:color=0.3,0.4,1 540x270 3 --fill:color=1,0.3,0.25 270x270+135+0 --mul \
  -d float -o "$T/world.exr" || fail "oiiotool world map"

# Sky turned by sky.rotation and by drift x time; the plate must follow both.
cat > "$T/map.yaml" <<YAML
camera: {model: pinhole, distance: 40, fov: 60, inclination: 70}
image: {width: 160, height: 90, samples: 1}
disk: {outer: 14}
sky: {model: map, map: $T/world.exr, rotation: 30, drift: 0.07, exposure: 22}
animation: {time: 3}
output: {path: $T/render.exr, aovs: [stmap, hit]}
YAML
"$UMBRA_RENDER" "$T/map.yaml" --quiet 2> "$T/err" || fail "render: $(cat "$T/err")"
"$UMBRA_PLATE" "$T/world.exr" --for "$T/render.exr" --exposed --size 1080x540 -o "$T/plate.exr" \
  2> "$T/err" && pass "plate for the render" || fail "umbra-plate: $(cat "$T/err")"
"$UMBRA_EXRCHECK" "$T/plate.exr" --attr umbra:plate | grep -q "inclination 70 deg, sky turned 30 deg + 0.07 rad/s x 3 s" \
  && pass "umbra:plate says what it is" || fail "umbra:plate: $("$UMBRA_EXRCHECK" "$T/plate.exr" --attr umbra:plate)"

# |beauty - lensed| / lensed on sky pixels (physics.hit = 0): prints "N SAME WORST", SAME the
# pixels within 1e-5. Args: render, plate, tag.
compare() {
  oiiotool "$2" "$1" --ch stmap.R,stmap.G --st_warp:filter=triangle:flip_t=1 \
    --cut 160x90+0+0 -o "$T/lensed-$3.exr" || return 1
  oiiotool "$1" --ch R,G,B "$T/lensed-$3.exr" --absdiff "$T/lensed-$3.exr" --div \
    --maxchan "$1" --ch physics.hit --chappend -d float -o "$T/rel-$3.exr" || return 1
  oiiotool --dumpdata "$T/rel-$3.exr" | awk '/Pixel/ && $NF == 0 {n++; v = $(NF - 1);
    if (v <= 1e-5) same++; if (v > worst) worst = v} END {print n, same + 0, worst + 0}'
}
read -r n same worst < <(compare "$T/render.exr" "$T/plate.exr" good)
echo "sky pixels $n, within 1e-5: $same, worst $worst"
[ "${n:-0}" -gt 5000 ] && pass "$n sky pixels" || fail "only '${n:-}' sky pixels"
# The rest (14 % here) sit on the checker's edges, where the plate, a second bilinear
# resampling, rounds the corners of the map's one-texel ramps: by at most 1/8 of the contrast
# for a plate twice as fine as the map.
awk -v n="$n" -v s="$same" 'BEGIN {exit !(s >= 0.8 * n)}' \
  && pass "the lensed plate is the render on $same of $n sky pixels" \
  || fail "the lensed plate is the render on only $same of $n sky pixels"
awk -v w="$worst" 'BEGIN {exit !(w < 0.25)}' && pass "worst $worst (edges)" || fail "worst $worst"

# The same plate against the render at t = 0, whose sky the drift has not turned by 12
# degrees (one checker square) yet, or a plate without the exposure and blueshift, match
# nowhere.
"$UMBRA_RENDER" "$T/map.yaml" -o "$T/t0.exr" --set animation.time=0 --quiet 2> "$T/err" \
  || fail "render at t = 0: $(cat "$T/err")"
read -r n1 same1 worst1 < <(compare "$T/t0.exr" "$T/plate.exr" t0)
awk -v n="$n1" -v s="$same1" 'BEGIN {exit !(s < 0.05 * n)}' \
  && pass "a plate for another time matches on $same1 of $n1 only" \
  || fail "a plate for another time matches on $same1 of $n1"
"$UMBRA_PLATE" "$T/world.exr" --inclination 70 --turn 30 --size 1080x540 -o "$T/raw.exr" \
  || fail "umbra-plate --inclination"
read -r n2 same2 worst2 < <(compare "$T/render.exr" "$T/raw.exr" raw)
awk -v n="$n2" -v s="$same2" 'BEGIN {exit !(s < 0.01 * n)}' \
  && pass "an unexposed plate does not match ($same2 of $n2)" || fail "unexposed plate matches on $same2 of $n2"

# Equatorial camera at the map's size: the plate is the map rolled by half its width, exactly,
# on rows within 45 degrees of the equator (rows 68..201 of 270; beyond 48 degrees the lookup
# spreads along the narrowing rows).
"$UMBRA_PLATE" "$T/world.exr" --inclination 90 -o "$T/eq.exr" || fail "umbra-plate equatorial"
d1=$(oiiotool "$T/eq.exr" --cut 270x134+0+68 "$T/world.exr" --cut 270x134+270+68 --absdiff \
  --maxchan --printstats | awk '/Stats Max/ {print $3}')
d2=$(oiiotool "$T/eq.exr" --cut 270x134+270+68 "$T/world.exr" --cut 270x134+0+68 --absdiff \
  --maxchan --printstats | awk '/Stats Max/ {print $3}')
awk -v a="${d1:-1}" -v b="${d2:-1}" 'BEGIN {exit !(a < 1e-6 && b < 1e-6)}' \
  && pass "equatorial plate = the map rolled by half (max $d1, $d2)" || fail "equatorial roll: '$d1' '$d2'"

# Errors: one line each, exit 1 or 2.
"$UMBRA_PLATE" "$T/world.exr" --inclination 70 --exposed -o "$T/x.exr" 2> "$T/err"
[ $? -eq 2 ] && grep -q -- "--exposed needs --for" "$T/err" && pass "--exposed needs a render" \
  || fail "--exposed without --for: $(cat "$T/err")"
"$UMBRA_PLATE" "$T/world.exr" --for "$T/world.exr" -o "$T/x.exr" 2> "$T/err"
[ $? -eq 1 ] && grep -q "no umbra:scene" "$T/err" && pass "not a render: $(cat "$T/err")" \
  || fail "not a render: $(cat "$T/err")"
{ cat "$T/map.yaml"; echo "spacetime: {spin: 0.5}"; } > "$T/kerr.yaml"
"$UMBRA_RENDER" "$T/kerr.yaml" -o "$T/kerr.exr" --set image.width=16 --set image.height=9 --quiet \
  2> "$T/err" || fail "Kerr render: $(cat "$T/err")"
"$UMBRA_PLATE" "$T/world.exr" --for "$T/kerr.exr" --exposed -o "$T/x.exr" 2> "$T/err"
[ $? -eq 1 ] && grep -q "Kerr pinhole" "$T/err" && pass "Kerr pinhole --exposed refused" \
  || fail "Kerr --exposed: $(cat "$T/err")"
"$UMBRA_PLATE" "$T/world.exr" --inclination 70 --size 100x100 -o "$T/x.exr" 2> "$T/err"
[ $? -eq 2 ] && grep -q "W = 2 H" "$T/err" && pass "--size must be 2:1" || fail "--size: $(cat "$T/err")"
[ ! -e "$T/x.exr" ] && pass "no output on errors" || fail "an output was written on an error"
finish
