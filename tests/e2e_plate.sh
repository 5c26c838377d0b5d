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

# The renderer draws each escaped ray over its own lensed beam and filters the map over it
# (docs/sky.md); an STMap looks the plate up with a fixed filter. The beam is known from the
# stmap itself: its screen derivatives (central differences of the directions the neighbours'
# stmap names, one-sided next to non-sky pixels) are the image-to-sky Jacobian J, and one sample
# per pixel stands for the beam J / sqrt(pi). Taken to the world map's (lon, lat) plane (east
# over cos lat), where its texels are square, its axes decide the renderer's filter: below half
# a texel across and 3/4 of a texel along, the lookup is one bilinear fetch of the map's own
# texels (mip level log2(2 sigma_min h / pi) <= 0, round(2 sigma_max / texel) = 1 tap), as the
# plate's. (This estimate is within 2.5 % of the renderer's own beam where that is below a
# texel, 5 % below two: measured.) Near the shadow the beam is tens of texels long, and there the
# renderer's value is the map averaged along it, the STMap's the map at a point.
#
# beam_awk: per sky pixel of a --dumpdata of c0..c8 = lensed R, G, B, beauty R, G, B, stmap.R,
# stmap.G, physics.hit: d = |beauty - lensed| / lensed (largest channel), whether its beam is
# below the renderer's filter (above), and whether the beauty lies within the plate's range
# lo..hi per channel (a filtered lookup is a weighted mean of the map's texels). Prints
# "N SAME WORST NU SAMEU WORSTU OUT": SAME the pixels within 1e-5; NU, SAMEU, WORSTU the same
# over the unfiltered pixels; OUT the pixels outside the plate's range (1e-5 slack).
beam_awk='
BEGIN { pi = atan2(0, -1); t = inc * pi / 180; tex = pi / mh
        er[0] = sin(t); er[1] = 0; er[2] = cos(t); et[0] = cos(t); et[1] = 0; et[2] = -sin(t)
        split(lo, l, ","); split(hi, h, ",") }
/Pixel/ { gsub(/[(),:]/, " "); x = $2; y = $3; if (x >= W) W = x + 1; if (y >= H) H = y + 1
  sky[x, y] = $12 == 0; e = 0; out = 0
  for (c = 0; c < 3; c++) { a = $(4 + c); b = $(7 + c); v = (b > a ? b - a : a - b) / a
    if (v > e) e = v; if (b < l[c + 1] * (1 - 1e-5) || b > h[c + 1] * (1 + 1e-5)) out = 1 }
  diff[x, y] = e; outside[x, y] = out
  lon = 2 * pi * ($10 - 0.5); lat = pi * ($11 - 0.5)
  for (k = 0; k < 3; k++)
    d[x, y, k] = -cos(lat) * cos(lon) * er[k] + (k == 1) * cos(lat) * sin(lon) - sin(lat) * et[k] }
function jac(x, y, dx, dy, j,   k, a, b) {
  a = sky[x + dx, y + dy]; b = sky[x - dx, y - dy]
  if (!a && !b) return 0
  for (k = 0; k < 3; k++)
    j[k] = a && b ? (d[x + dx, y + dy, k] - d[x - dx, y - dy, k]) / 2 : \
           a ? d[x + dx, y + dy, k] - d[x, y, k] : d[x, y, k] - d[x - dx, y - dy, k]
  return 1 }
function unfiltered(x, y,   lon, cl, sl, e0, e1, n0, n1, ue, un, ve, vn, a, b, c, l1, l2) {
  if (!jac(x, y, 1, 0, jx) || !jac(x, y, 0, 1, jy)) return 0
  lon = atan2(d[x, y, 1], d[x, y, 0]); cl = sqrt(d[x, y, 0] ^ 2 + d[x, y, 1] ^ 2); sl = d[x, y, 2]
  e0 = -sin(lon); e1 = cos(lon); n0 = -sl * cos(lon); n1 = -sl * sin(lon)
  ue = (jx[0] * e0 + jx[1] * e1) / cl; un = jx[0] * n0 + jx[1] * n1 + jx[2] * cl
  ve = (jy[0] * e0 + jy[1] * e1) / cl; vn = jy[0] * n0 + jy[1] * n1 + jy[2] * cl
  a = (ue * ue + ve * ve) / pi; b = (ue * un + ve * vn) / pi; c = (un * un + vn * vn) / pi
  l1 = (a + c) / 2 + sqrt(((a - c) / 2) ^ 2 + b * b); l2 = l1 > 0 ? (a * c - b * b) / l1 : 0
  return sqrt(l1) < 0.75 * tex && sqrt(l2 > 0 ? l2 : 0) < 0.5 * tex }
END { for (y = 0; y < H; y++) for (x = 0; x < W; x++) { if (!sky[x, y]) continue
    v = diff[x, y]; n++; same += v <= 1e-5; if (v > worst) worst = v; nout += outside[x, y]
    if (unfiltered(x, y)) { nu++; sameu += v <= 1e-5; if (v > worstu) worstu = v } }
  print n + 0, same + 0, worst + 0, nu + 0, sameu + 0, worstu + 0, nout + 0 }'

# Args: render, plate, tag; prints beam_awk's line.
compare() {
  oiiotool "$2" "$1" --ch stmap.R,stmap.G --st_warp:filter=triangle:flip_t=1 \
    --cut 160x90+0+0 "$1" --ch R,G,B,stmap.R,stmap.G,physics.hit --chappend \
    --chnames c0,c1,c2,c3,c4,c5,c6,c7,c8 -d float -o "$T/both-$3.exr" || return 1
  local lo hi # the plate's range per channel, once per plate
  [ -s "$2.range" ] || oiiotool --dumpdata "$2" | awk '/Pixel/ {gsub(/[(),:]/, " "); n++
    for (c = 0; c < 3; c++) {v = $(4 + c); if (n == 1 || v < l[c]) l[c] = v
                             if (n == 1 || v > h[c]) h[c] = v}}
    END {print l[0] "," l[1] "," l[2], h[0] "," h[1] "," h[2]}' > "$2.range"
  read -r lo hi < "$2.range"
  oiiotool --dumpdata "$T/both-$3.exr" | awk -v inc=70 -v mh=270 -v lo="$lo" -v hi="$hi" "$beam_awk"
}
read -r n same worst nu sameu worstu out < <(compare "$T/render.exr" "$T/plate.exr" good)
echo "sky pixels $n, within 1e-5: $same, worst $worst; beams below the renderer's filter: $nu," \
  "within 1e-5: $sameu, worst $worstu; outside the plate's range: $out"
[ "${n:-0}" -gt 5000 ] && pass "$n sky pixels" || fail "only '${n:-}' sky pixels"
awk -v n="$n" -v u="$nu" 'BEGIN {exit !(u >= 0.5 * n)}' \
  && pass "$nu of $n sky pixels have beams the renderer does not filter" \
  || fail "only '${nu:-}' of $n sky pixels have beams the renderer does not filter"
# Where the renderer does not filter: the rest (15 % here) sit on the checker's edges, where the
# plate, a second bilinear resampling, rounds the corners of the map's one-texel ramps: by at
# most 1/8 of the contrast for a plate twice as fine as the map.
awk -v n="$nu" -v s="$sameu" 'BEGIN {exit !(s >= 0.8 * n)}' \
  && pass "the lensed plate is the render on $sameu of those $nu" \
  || fail "the lensed plate is the render on only $sameu of those $nu"
awk -v w="$worstu" 'BEGIN {exit !(w < 0.25)}' && pass "there worst $worstu (edges)" \
  || fail "worst $worstu where the renderer does not filter"
# Elsewhere the beam crosses the checker's edges and the two differ by up to its contrast; the
# render is still a mean of the map's texels, exposed as the plate is.
[ "${out:-1}" -eq 0 ] && pass "every sky pixel within the plate's range (worst anywhere $worst)" \
  || fail "$out sky pixels outside the plate's range"

# The same plate against the render at t = 0, whose sky the drift has not turned by 12
# degrees (one checker square) yet, or a plate without the exposure and blueshift, match
# nowhere.
"$UMBRA_RENDER" "$T/map.yaml" -o "$T/t0.exr" --set animation.time=0 --quiet 2> "$T/err" \
  || fail "render at t = 0: $(cat "$T/err")"
read -r n1 same1 _ < <(compare "$T/t0.exr" "$T/plate.exr" t0)
awk -v n="$n1" -v s="$same1" 'BEGIN {exit !(s < 0.05 * n)}' \
  && pass "a plate for another time matches on $same1 of $n1 only" \
  || fail "a plate for another time matches on $same1 of $n1"
"$UMBRA_PLATE" "$T/world.exr" --inclination 70 --turn 30 --size 1080x540 -o "$T/raw.exr" \
  || fail "umbra-plate --inclination"
read -r n2 same2 _ _ _ _ out2 < <(compare "$T/render.exr" "$T/raw.exr" raw)
awk -v n="$n2" -v s="$same2" 'BEGIN {exit !(s < 0.01 * n)}' \
  && pass "an unexposed plate does not match ($same2 of $n2)" || fail "unexposed plate matches on $same2 of $n2"
awk -v n="$n2" -v o="$out2" 'BEGIN {exit !(o > 0.99 * n)}' \
  && pass "the render is outside the unexposed plate's range ($out2 of $n2)" \
  || fail "the render is within the unexposed plate's range on $((n2 - out2)) of $n2"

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
