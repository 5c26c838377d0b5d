#!/usr/bin/env bash
# output.half: R,G,B,A stored as half, within half's rounding of the float file, the AOVs float32
# and bit-identical; values beyond 65504 saturate (counted) instead of becoming Inf.
# The spectral channels: by default in part 0 beside RGBA and the AOVs, with their
# spectralLayoutVersion and emissiveUnits, so a reader that opens part 0 only (our reader at
# part 0, OpenImageIO's subimage 0) sees them; output.spectral.part: separate keeps the two-part
# layout, with equal values.
source "$(dirname "$0")/lib_e2e.sh"
small_scene
X="$UMBRA_EXRCHECK"
cd "$T" || exit 1
"$UMBRA_RENDER" small.yaml -o f.exr --quiet || fail "float render"
"$UMBRA_RENDER" small.yaml -o h.exr --set output.half=true --stats h.json --quiet || fail "half render"
types=$("$X" h.exr --channels | awk '{printf "%s=%s ", $1, $2}')
for c in R G B A; do
  grep -q " $c=half\|^$c=half" <<< " $types" && pass "$c is half" || fail "$c not half: $types"
done
aovs=$("$X" h.exr --channels | awk '$1 ~ /\./')
[ -n "$aovs" ] && ! grep -q half <<< "$aovs" && pass "the AOVs stay float32" || fail "AOV types: $aovs"
for c in $(awk '{print $1}' <<< "$aovs"); do
  [ "$("$X" h.exr --stats "$c")" = "$("$X" f.exr --stats "$c")" ] || fail "AOV $c changed"
done
pass "the AOVs' values are unchanged"
# half keeps 11 significant bits: |half - float| <= 2^-11 |float| (round to nearest) where the
# value is a normal half (>= 2^-14); below that the absolute step is 2^-25
for c in R G B A; do
  "$X" f.exr --pixel 20 13 --pixel 5 5 --pixel 30 10 | grep "^$c=" | cut -d= -f2 > fv
  "$X" h.exr --pixel 20 13 --pixel 5 5 --pixel 30 10 | grep "^$c=" | cut -d= -f2 > hv
  paste fv hv | awk -v c=$c '{d = $1 - $2; d = d < 0 ? -d : d; a = $1 < 0 ? -$1 : $1;
    if (d > a / 2048 + 2 ^ -25) {print c, $1, $2; bad = 1}} END {exit bad}' \
    || fail "$c beyond half's rounding of the float value"
done
pass "half values within half's rounding of the float file (3 pixels, 4 channels)"
f=$(stat -c %s f.exr); h=$(stat -c %s h.exr)
[ "$h" -lt "$f" ] && pass "half file smaller ($h < $f bytes)" || fail "half file not smaller ($h vs $f)"
# +30 stops puts the disk far beyond 65504: saturated at 65504, counted, never Inf
"$UMBRA_RENDER" small.yaml -o sat.exr --set output.half=true --set output.exposure=30 \
  --stats sat.json --quiet 2> sat.err || fail "saturating render"
st=$("$X" sat.exr --stats R)
grep -q "inf=0" <<< "$st" && grep -q "max=65504 " <<< "$st" && pass "saturated at 65504, no Inf: $st" \
  || fail "half saturation: $st"
n=$(sed -n 's/.*"beauty_saturated": \([0-9]*\).*/\1/p' sat.json)
[ "${n:-0}" -gt 0 ] && pass "$n saturated values counted" || fail "saturation not counted"
grep -q '"beauty_saturated": 0' h.json && pass "nothing counted at the normal exposure" || fail "h.json"

# the spectral channels in part 0 by default
"$UMBRA_RENDER" small.yaml -o s1.exr --set output.spectral.bins=4 --quiet || fail "spectral render"
"$UMBRA_RENDER" small.yaml -o s2.exr --set output.spectral.bins=4 --set output.spectral.part=separate \
  --quiet || fail "separate spectral render"
"$X" s1.exr | grep -q "parts: 1" && pass "one part by default" || fail "parts: $("$X" s1.exr | sed -n 2p)"
got=$("$X" s1.exr --part 0 --channels | awk '/^S0/ {print $1}' | tr '\n' ' ')
[ "$got" = "S0.430nm S0.530nm S0.630nm S0.730nm " ] && pass "part 0 holds the spectral channels" \
  || fail "part 0 spectral channels '$got'"
"$X" s1.exr --channels | grep -q "^physics.rmin" && "$X" s1.exr --channels | grep -q "^R" \
  && pass "beside RGBA and the AOVs" || fail "part 0 lost RGBA or the AOVs"
[ "$("$X" s1.exr --attr spectralLayoutVersion)" = "1.0" ] && [ "$("$X" s1.exr --attr emissiveUnits)" = "W.m^-2.sr^-1" ] \
  && pass "part 0 has spectralLayoutVersion and emissiveUnits" || fail "part 0 spectral attributes"
"$X" s2.exr | grep -q "parts: 2" && [ "$("$X" s2.exr --part 1 --attr name)" = spectral ] \
  && pass "output.spectral.part: separate keeps the spectral part" || fail "separate layout"
"$X" s2.exr --part 0 --channels | grep -q "^S0" && fail "separate: spectral channel in part 0"
for c in S0.430nm S0.530nm S0.630nm S0.730nm; do
  [ "$("$X" s1.exr --stats $c)" = "$("$X" s2.exr --part 1 --stats $c)" ] || fail "$c differs between layouts"
done
[ "$("$X" s1.exr --stats R)" = "$("$X" s2.exr --part 0 --stats R)" ] || fail "R differs between layouts"
pass "both layouts hold equal values"
if command -v oiiotool > /dev/null; then
  info=$(oiiotool --info -v -i:subimage=0 s1.exr 2>&1)
  grep -q "S0.530nm" <<< "$info" && grep -q 'spectralLayoutVersion: "1.0"' <<< "$info" \
    && grep -q 'emissiveUnits: "W.m^-2.sr^-1"' <<< "$info" \
    && pass "OpenImageIO's subimage 0 has the spectral channels and attributes" \
    || fail "OpenImageIO subimage 0: $(head -c 600 <<< "$info")"
  oiiotool s1.exr --ch S0.530nm -o s530.exr > /dev/null 2>&1 \
    && [ "$("$X" s530.exr --stats S0.530nm)" = "$("$X" s2.exr --part 1 --stats S0.530nm)" ] \
    && pass "OpenImageIO reads S0.530nm from subimage 0, values equal" || fail "oiiotool --ch S0.530nm"
else
  fail "oiiotool not installed (tools/install-deps.sh)"
fi
finish
