#!/usr/bin/env bash
# Renders a small scene and reads the EXR back: channels, header, values, stats.
source "$(dirname "$0")/lib_e2e.sh"
small_scene
out="$T/small.exr"
"$UMBRA_RENDER" "$T/small.yaml" --stats "$T/stats.json" --threads 2 2> "$T/stderr" \
  && pass "render exits 0" || fail "render failed: $(cat "$T/stderr")"
[ -f "$out" ] && pass "EXR written" || fail "no EXR"
grep -q "rays in .* Mrays/s" "$T/stderr" && pass "summary line" || fail "no summary: $(cat "$T/stderr")"
ls -a "$T" | grep -q tmp && fail "temporary file left behind" || pass "no temporary files"

want="A B G R impact.X impact.Y physics.doppler physics.hit physics.order physics.redshift physics.rhit physics.rmin physics.time stmap.G stmap.R"
got=$("$UMBRA_EXRCHECK" "$out" --channels | awk '{print $1}' | sort | tr '\n' ' ' | sed 's/ $//')
want_sorted=$(echo $want | tr ' ' '\n' | sort | tr '\n' ' ' | sed 's/ $//')
[ "$got" = "$want_sorted" ] && pass "channel names" || fail "channels: got '$got'"
"$UMBRA_EXRCHECK" "$out" --channels | grep -v float && fail "a channel is not float32" || pass "all float32"
"$UMBRA_EXRCHECK" "$out" | grep -q "compression: zip$" && pass "ZIP compression" || fail "compression"

attrs=$("$UMBRA_EXRCHECK" "$out" --attrs)
for a in chromaticities umbra:scene umbra:version umbra:integrator umbra:tolerance umbra:exposure \
         umbra:renderSeconds software capDate umbra:ch:physics.rmin; do
  echo "$attrs" | grep -q "^$a	" && pass "attribute $a" || fail "attribute $a missing"
done
echo "$attrs" | grep "^chromaticities" | grep -q "0.713 0.293 0.165 0.83 0.128 0.044 0.32168 0.33767" \
  && pass "ACEScg chromaticities" || fail "chromaticities: $(echo "$attrs" | grep ^chromaticities)"
# integrator.method auto: the closed form for a thin disk
[ "$("$UMBRA_EXRCHECK" "$out" --attr umbra:integrator)" = analytic ] && pass "integrator attr" || fail "integrator attr"
# the resolved scene in the header reproduces the render's keys
"$UMBRA_EXRCHECK" "$out" --attr umbra:scene | sed 's/\\n/\n/g' > "$T/resolved.yaml"
grep -q "inclination: 80" "$T/resolved.yaml" && grep -q "inner: isco" "$T/resolved.yaml" \
  && pass "resolved scene in header" || fail "resolved scene: $(head -c 300 "$T/resolved.yaml")"
# exposure: auto gives -log2 Y(8000 K), a finite number
exp=$("$UMBRA_EXRCHECK" "$out" --attr umbra:exposure)
awk -v e="$exp" 'BEGIN{exit !(e > -100 && e < 100)}' && pass "exposure $exp" || fail "exposure '$exp'"

# no NaN or Inf anywhere
for c in $want; do
  s=$("$UMBRA_EXRCHECK" "$out" --stats "$c")
  echo "$s" | grep -q "nan=0 inf=0" || fail "$c has NaN/Inf: $s"
done
pass "no NaN/Inf in any channel"
# hit values are classes; A is 1 exactly on disk and horizon
n=$((48 * 27))
c0=$("$UMBRA_EXRCHECK" "$out" --count physics.hit 0); c1=$("$UMBRA_EXRCHECK" "$out" --count physics.hit 1)
c2=$("$UMBRA_EXRCHECK" "$out" --count physics.hit 2)
[ $((c0 + c1 + c2)) -eq $n ] && pass "hit classes cover the image ($c0 sky, $c1 disk, $c2 horizon)" || fail "hit classes $c0 $c1 $c2"
[ "$c1" -gt 50 ] && [ "$c2" -gt 10 ] && pass "disk and shadow visible" || fail "disk $c1 horizon $c2"
# the top row has beta > 0 (row 0 is the top of the picture)
y=$("$UMBRA_EXRCHECK" "$out" --pixel 24 0 | grep '^impact.Y=' | cut -d= -f2)
awk -v y="$y" 'BEGIN{exit !(y > 0)}' && pass "row 0 is the top (impact.Y=$y)" || fail "row 0 impact.Y=$y"

# stats JSON keys
for k in rays seconds rays_per_second threads integrator steps_mean unresolved; do
  grep -q "\"$k\":" "$T/stats.json" && pass "stats $k" || fail "stats $k missing"
done
grep -q '"threads": 2' "$T/stats.json" && pass "--threads 2 used" || fail "threads: $(grep threads "$T/stats.json")"

# only the requested AOVs are written
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/two.exr" --set 'output.aovs=[rmin,hit]' --quiet 2> "$T/err2" \
  || fail "render with two AOVs: $(cat "$T/err2")"
got=$("$UMBRA_EXRCHECK" "$T/two.exr" --channels | awk '{print $1}' | sort | tr '\n' ' ')
[ "$got" = "A B G R physics.hit physics.rmin " ] && pass "output.aovs=[rmin,hit]" || fail "two AOVs: '$got'"
[ -s "$T/err2" ] && fail "--quiet printed: $(cat "$T/err2")" || pass "--quiet is quiet"
# and --set reaches any key
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/rk4.exr" --set integrator.method=rk4 --set image.width=8 \
  --set image.height=8 --quiet || fail "rk4 render"
[ "$("$UMBRA_EXRCHECK" "$T/rk4.exr" --attr umbra:integrator)" = rk4 ] && pass "--set integrator.method" || fail "rk4 attr"
"$UMBRA_EXRCHECK" "$T/rk4.exr" | grep -q "size: 8x8" && pass "--set image size" || fail "size"
# the two-part spectral layout (output.spectral.part: separate): JCGT 2021 names (decimal comma) and attributes
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/spec.exr" --set 'output.spectral={bins: 4, min: 380, max: 780, part: separate}' \
  --quiet || fail "spectral render"
"$UMBRA_EXRCHECK" "$T/spec.exr" | grep -q "parts: 2" && pass "two parts" || fail "parts: $("$UMBRA_EXRCHECK" "$T/spec.exr" | head -3)"
[ "$("$UMBRA_EXRCHECK" "$T/spec.exr" --part 0 --attr name)" = rgba ] && pass "part 0 is rgba" || fail "part 0 name"
[ "$("$UMBRA_EXRCHECK" "$T/spec.exr" --part 1 --attr name)" = spectral ] && pass "part 1 is spectral" || fail "part 1 name"
got=$("$UMBRA_EXRCHECK" "$T/spec.exr" --part 1 --channels | awk '{print $1}' | tr '\n' ' ')
[ "$got" = "S0.430nm S0.530nm S0.630nm S0.730nm " ] && pass "spectral channel names" || fail "spectral names '$got'"
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/spec2.exr" --set output.spectral.bins=16 --set output.spectral.part=separate --quiet || fail "16 bins"
"$UMBRA_EXRCHECK" "$T/spec2.exr" --part 1 --channels | grep -q "^S0.392,5nm" && pass "decimal comma" || fail "no S0.392,5nm"
[ "$("$UMBRA_EXRCHECK" "$T/spec.exr" --part 1 --attr spectralLayoutVersion)" = "1.0" ] && pass "spectralLayoutVersion" || fail "spectralLayoutVersion"
[ "$("$UMBRA_EXRCHECK" "$T/spec.exr" --part 1 --attr emissiveUnits)" = "W.m^-2.sr^-1" ] && pass "emissiveUnits" || fail "emissiveUnits"
"$UMBRA_EXRCHECK" "$T/spec.exr" --part 0 --channels | grep -q "^S0" && fail "spectral channel in part 0" || pass "part 0 has no spectral channels"
"$UMBRA_EXRCHECK" "$out" | grep -q "parts: 1" && pass "no spectral part unless asked" || fail "spectral part written by default"
# --frames: one file per frame, numbered, each at its own scene time
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/seq.exr" --frames 2-3 --set image.width=8 --set image.height=8 \
  --quiet || fail "--frames render"
[ -f "$T/seq.0002.exr" ] && [ -f "$T/seq.0003.exr" ] && [ ! -e "$T/seq.exr" ] \
  && pass "--frames 2-3 writes seq.0002.exr and seq.0003.exr" || fail "frames: $(ls "$T" | grep seq)"
"$UMBRA_EXRCHECK" "$T/seq.0003.exr" --attr umbra:scene | grep -q 'time: 0.125' \
  && pass "frame 3 at 24 fps is scene time 0.125 s" || fail "frame time"
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/h.##.exr" --frames 5 --set image.width=8 --set image.height=8 --quiet \
  && [ -f "$T/h.05.exr" ] && pass "#-pattern frame names" || fail "h.05.exr missing"
finish
