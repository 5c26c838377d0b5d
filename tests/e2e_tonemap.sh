#!/usr/bin/env bash
# The look stage: the OCIO config passes ociocheck; umbra-tonemap matches an independent path
# (oiiotool with the same config) within one code value; 0.18 ACEScg grey is code 91 on sRGB;
# exposure is scene-linear; colormaps give known colours; AOV pictures, the contact sheet and
# their provenance; every bad input is refused with one line, a non-zero exit and no file.
#
# Every program linked with Debian's OpenImageIO spends ~0.3 s loading its ~260 libraries, so
# the script makes its inputs in two oiiotool calls, runs all umbra-tonemap cases at once in the
# background, and reads all the pictures back with a single iinfo call.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_TONEMAP:?}"
TM="$UMBRA_TONEMAP"
CFG="$UMBRA_SOURCE_DIR/ocio/config.ocio"
AP1="0.713,0.293,0.165,0.830,0.128,0.044,0.32168,0.33767"
AP0="0.7347,0.2653,0,1,0.0001,-0.077,0.32168,0.33767"
SDR=(--display "sRGB - Display" --view "ACES 1.0 - SDR Video")
PQ=(--display "Rec.2100-PQ - Display" --view "ACES 1.1 - HDR Video (1000 nits & P3 lim)")

for tool in ociocheck oiiotool iinfo; do
  command -v "$tool" > /dev/null || { fail "$tool not installed (tools/install-deps.sh)"; finish; }
done

# --- the config ---
if ociocheck --iconfig "$CFG" > "$T/ociocheck.txt" 2>&1 && grep -q '^passed' "$T/ociocheck.txt" \
   && ! grep -Eq 'ERROR|WARNING' "$T/ociocheck.txt"; then
  pass "ociocheck passes with no errors or warnings"
else
  fail "ociocheck: $(grep -E 'ERROR|WARNING' "$T/ociocheck.txt" | head -3)"
fi
for d in "sRGB - Display" "Rec.1886 Rec.709 - Display" "P3-D65 - Display" "Rec.2100-PQ - Display"; do
  grep -qF "($d, Raw)" "$T/ociocheck.txt" && grep -qF "($d, Un-tone-mapped)" "$T/ociocheck.txt" \
    || fail "display $d lacks Raw or Un-tone-mapped"
done
grep -qF "(Rec.2100-PQ - Display, ACES 1.1 - HDR Video (1000 nits & P3 lim))" "$T/ociocheck.txt" \
  && grep -qF "(sRGB - Display, ACES 1.0 - SDR Video)" "$T/ociocheck.txt" \
  && grep -qF "ACES 1.3 Reference Gamut Compression" "$T/ociocheck.txt" \
  && pass "displays, views and the gamut-compression look" || fail "views: $(cat "$T/ociocheck.txt")"

if ldd "$UMBRA_RENDER" | grep -Eiq 'OpenColorIO|OpenImageIO'; then
  fail "umbra-render links OCIO or OIIO"
else
  pass "umbra-render links neither OCIO nor OIIO"
fi

# --- inputs ---
small_scene
"$UMBRA_RENDER" "$T/small.yaml" --quiet || fail "render failed"
# constant 4x2 EXRs: greys with AP1, AP0 and no chromaticities; a data-only file
k() { echo --pattern "constant:color=$1,$1,$1" 4x2 3; }
chroma() { echo --attrib:type=float[8] chromaticities "$1"; }
oiiotool $(k 0.18) $(chroma "$AP1") -d float -o "$T/grey.exr" \
         $(k 0.09) $(chroma "$AP1") -d float -o "$T/grey09.exr" \
         $(k 0.18) $(chroma "$AP0") -d float -o "$T/grey0.exr" \
         $(k 0.18) -d float -o "$T/plain.exr" \
         --pattern constant:color=5 4x2 1 --chnames data.v -d float -o "$T/v5.exr" \
         --pattern constant:color=0.5,0.5,0.5 4x2 3 -d uint8 -o "$T/picture.png" \
  || fail "making the constant inputs"
oiiotool --colorconfig "$CFG" "$T/small.exr" --ch R,G,B --iscolorspace ACEScg \
  --ociodisplay "sRGB - Display" "ACES 1.0 - SDR Video" -d uint8 -o "$T/ref.png" \
  || fail "oiiotool reference"
echo "not an image" > "$T/text.exr"
cp "$T/grey.exr" "$T/same.exr"

# --- all umbra-tonemap runs, in parallel: run NAME ARGS -> $T/run/NAME.{rc,err} ---
mkdir -p "$T/run"
maxjobs=$(( $(nproc 2>/dev/null || echo 2) * 2 ))
run() {
  local name="$1"; shift
  while [ "$(jobs -rp | wc -l)" -ge "$maxjobs" ]; do wait -n; done
  ( "$TM" "$@" > "$T/run/$name.out" 2> "$T/run/$name.err"; echo $? > "$T/run/$name.rc" ) &
}
o() { echo "$T/run/$1"; } # output path of a case

# the reference values are at exposure 0; the default, -1, is checked on its own ("default")
run beauty "$T/small.exr" -o "$(o beauty.png)" --exposure 0
run grey "$T/grey.exr" -o "$(o grey.png)" "${SDR[@]}" --exposure 0
run default "$T/grey.exr" -o "$(o default.png)"
run ev "$T/grey09.exr" -o "$(o ev.png)" --exposure 1
run ap0 "$T/grey0.exr" -o "$(o ap0.png)" --exposure 0
run tif "$T/grey.exr" -o "$(o grey.tif)" --exposure 0
run pq "$T/grey.exr" -o "$(o pq.exr)" "${PQ[@]}"
run from "$T/plain.exr" -o "$(o from.png)" --from ACEScg --exposure 0
run vir0 "$T/v5.exr" -o "$(o vir0.png)" --aov data.v --colormap viridis --range 5:6
run cwmid "$T/v5.exr" -o "$(o cwmid.png)" --aov data.v --colormap coolwarm --range 4:6
run cwr0 "$T/v5.exr" -o "$(o cwr0.png)" --aov data.v --colormap coolwarm_r --range 5:7
run redshift "$T/small.exr" -o "$(o redshift.png)" --aov physics.redshift --legend
run sheet "$T/small.exr" -o "$(o sheet.png)" --contact-sheet
# refusals: NAME then the arguments; each writes (or rather must not write) $T/run/NAME.png
run no_exr "$T/text.exr" -o "$(o no_exr.png)"
run missing "$T/nonexistent.exr" -o "$(o missing.png)"
run no_rgb "$T/v5.exr" -o "$(o no_rgb.png)"
run bad_display "$T/small.exr" -o "$(o bad_display.png)" --display sRGB
run bad_view "$T/small.exr" -o "$(o bad_view.png)" --view ACES
run no_chroma "$T/plain.exr" -o "$(o no_chroma.png)"
UMBRA_OCIO="$T/text.exr" run bad_config "$T/small.exr" -o "$(o bad_config.png)"
run pq8 "$T/grey.exr" -o "$(o pq8.png)" "${PQ[@]}"
run bad_aov "$T/small.exr" -o "$(o bad_aov.png)" --aov physics.bogus
run no_dir "$T/small.exr" -o "$T/run/no/such/dir/no_dir.png"
run same "$T/same.exr" -o "$T/same.exr"
wait

ok_run() { # ok_run NAME: exit 0 and a quiet stderr
  [ "$(cat "$T/run/$1.rc")" = 0 ] && [ ! -s "$T/run/$1.err" ] && return 0
  fail "$1: exit $(cat "$T/run/$1.rc"): $(cat "$T/run/$1.err")"; return 1
}
for c in beauty grey default ev ap0 tif pq from vir0 cwmid cwr0 redshift sheet; do
  ok_run "$c" || true
done
ls -a "$T/run" | grep -q '\.tmp' && fail "temporary file left" || pass "no temporary files"

# --- read every picture back at once ---
pics=()
for f in "$T"/run/*.png "$T"/run/*.tif "$T"/run/*.exr; do [ -f "$f" ] && pics+=("$f"); done
iinfo -v --stats "${pics[@]}" > "$T/info.txt" 2>&1
info() { # info FILE: its section of the iinfo output
  awk -v f="$1" 'index($0, f " ") == 1 || index($0, f ":") == 1 {on = 1; print; next}
                 /^[^ ]/ {on = 0} on' "$T/info.txt"
}
codes() { info "$1" | awk '/Stats Min:/{a=$3} /Stats Max:/{b=$3} END{print a, b}'; }
rgb() { info "$1" | awk '/Stats Max:/{print $3, $4, $5}'; }
has() { info "$1" | grep -qF -- "$2"; }

# the beauty against oiiotool
d=$(oiiotool "$(o beauty.png)" "$T/ref.png" --absdiff --printstats 2>&1 \
    | awk '/Stats Max:/{m=0; for(i=3;i<=5;i++) if($i>m) m=$i; printf "%d\n", m*255+0.5}')
[ -n "$d" ] && [ "$d" -le 1 ] && pass "matches oiiotool --ociodisplay (max code difference $d)" \
  || fail "differs from oiiotool by '$d' codes"
b="$(o beauty.png)"
has "$b" "48 x   27, 3 channel, uint8 png" && pass "8-bit RGB PNG" || fail "$(info "$b" | head -1)"
for kv in 'oiio:ColorSpace: "sRGB - Display"' 'Software: "umbra-tonemap ' 'umbra:source: "' \
          'umbra:display: "sRGB - Display"' 'umbra:view: "ACES 1.0 - SDR Video"' \
          'umbra:fromSpace: "ACEScg"' 'umbra:exposure: "+0"' 'ImageDescription: "umbra-tonemap'; do
  has "$b" "$kv" || fail "PNG metadata lacks $kv"
done
pass "PNG carries its colour space and provenance"

# reference greys (0.35595 on sRGB; Rec.1886, Un-tone-mapped, looks: tonemap_units.c)
[ "$(codes "$(o grey.png)")" = "91 91" ] && pass "0.18 ACEScg -> sRGB code 91" \
  || fail "0.18 grey gives $(codes "$(o grey.png)")"
[ "$(codes "$(o ev.png)")" = "91 91" ] && pass "--exposure +1 on 0.09 gives the 0.18 code" \
  || fail "exposure: $(codes "$(o ev.png)")"
# the default grade is one stop down: 0.18 -> the code of 0.09 (display 0.2092, docs/tonemap.md)
[ "$(codes "$(o default.png)")" = "53 53" ] && has "$(o default.png)" 'umbra:exposure: "-1"' \
  && pass "no --exposure: -1 EV, 0.18 -> code 53" \
  || fail "default exposure: $(codes "$(o default.png)") $(info "$(o default.png)" | grep exposure)"
[ "$(codes "$(o ap0.png)")" = "91 91" ] && has "$(o ap0.png)" 'umbra:fromSpace: "ACES2065-1"' \
  && pass "AP0 chromaticities read as ACES2065-1" || fail "AP0: $(codes "$(o ap0.png)")"
[ "$(codes "$(o from.png)")" = "91 91" ] && pass "--from ACEScg" || fail "--from: $(codes "$(o from.png)")"
t="$(o grey.tif)"  # 0.35595 * 65535 = 23327
has "$t" "uint16 tiff" && awk -v v="$(codes "$t" | cut -d' ' -f1)" 'BEGIN{exit !(v >= 23325 && v <= 23329)}' \
  && pass "16-bit TIFF" || fail "TIFF: $(info "$t" | head -1) $(codes "$t")"
p="$(o pq.exr)"
has "$p" "half openexr" && has "$p" 'umbra:colorSpace: "Rec.2100-PQ - Display"' \
  && pass "PQ: half EXR tagged Rec.2100-PQ - Display" || fail "PQ EXR: $(info "$p")"

# colormap round trips: known value -> known colour (every table entry: tonemap_units.c)
want_rgb() { [ "$(rgb "$(o "$1.png")")" = "$2" ] && pass "$3: $2" || fail "$3: got '$(rgb "$(o "$1.png")")', want '$2'"; }
want_rgb vir0 "68 1 84" "viridis bottom #440154"
want_rgb cwmid "221 221 221" "coolwarm centre"
want_rgb cwr0 "180 4 38" "coolwarm_r bottom = coolwarm top"
c="$(o cwr0.png)"
has "$c" 'umbra:range: "5:7"' && has "$c" 'umbra:channel: "data.v"' && has "$c" 'umbra:colormap: "coolwarm_r"' \
  && has "$c" 'oiio:ColorSpace: "sRGB - Display"' && pass "AOV picture records channel, range, colormap" \
  || fail "AOV metadata: $(info "$c")"
z="$(o redshift.png)"
has "$z" "48 x   63" && pass "--legend adds a colour bar" || fail "legend size: $(info "$z" | head -1)"
r=$(info "$z" | sed -n 's/.*umbra:range: "\(.*\)"/\1/p')
awk -v r="$r" 'BEGIN{split(r, a, ":"); m = (a[1] + a[2]) / 2; exit !(a[1] < 1 && a[2] > 1 && m > 0.9999 && m < 1.0001)}' \
  && pass "redshift range $r is centred on 1" || fail "redshift range '$r'"
has "$z" 'umbra:noValue: "physics.hit != 1"' && pass "no-value rule recorded" || fail "noValue"
s="$(o sheet.png)"
has "$s" "uint8 png" && info "$s" | grep -q 'umbra:ranges: .*physics.redshift=.*stmap.G=' \
  && pass "contact sheet lists every channel's range" || fail "sheet: $(info "$s")"

# --- refusals: one line naming the problem, non-zero exit, no output (the argument checks and
# the other OCIO names are covered by tonemap_units.c) ---
refused() { # refused NAME PATTERN [OUTPUT]
  local name="$1" pat="$2" out="${3:-$T/run/$1.png}" msg; msg=$(cat "$T/run/$name.err")
  [ "$(cat "$T/run/$name.rc")" != 0 ] || { fail "$name: exit 0"; return; }
  grep -q -- "$pat" "$T/run/$name.err" || { fail "$name: message lacks '$pat': $msg"; return; }
  [ "$(wc -l < "$T/run/$name.err")" -eq 1 ] || { fail "$name: not one line: $msg"; return; }
  [ -e "$out" ] && { fail "$name: wrote $out"; return; }
  pass "$name: $msg"
}
refused no_exr "text.exr: not an OpenEXR file"
refused missing "nonexistent.exr: cannot open: No such file"
refused no_rgb "v5.exr: no beauty.*lacks R, G or B"
refused bad_display 'no display "sRGB".*"sRGB - Display"'
refused bad_view 'has no view "ACES"'
refused no_chroma "plain.exr: no chromaticities.*--from"
refused bad_config "text.exr: cannot load the OCIO config"
refused pq8 "HDR display"
refused bad_aov 'no channel "physics.bogus"'
refused no_dir "cannot write" "$T/run/no/such/dir/no_dir.png"
if [ "$(cat "$T/run/same.rc")" != 0 ] && grep -q "cannot write: it is the input" "$T/run/same.err" \
   && cmp -s "$T/same.exr" "$T/grey.exr"; then
  pass "output = input refused, input intact"
else
  fail "output = input: $(cat "$T/run/same.err")"
fi
finish
