#!/usr/bin/env bash
# The EXR names its colour space (oiio:ColorSpace = ACEScg, beside the AP1 chromaticities), so
# the documented oiiotool display transform runs as written, with no --iscolorspace, and gives
# the picture the explicit --iscolorspace ACEScg gives.
source "$(dirname "$0")/lib_e2e.sh"
command -v oiiotool > /dev/null || { fail "oiiotool not installed (tools/install-deps.sh)"; finish; }
small_scene
mkdir -p "$T/w/out"
ln -s "$UMBRA_SOURCE_DIR/ocio" "$T/w/ocio"
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/w/out/default.exr" --quiet || fail "render failed"
cd "$T/w" || exit 1
info=$(oiiotool --info -v out/default.exr 2>&1)
grep -q 'oiio:ColorSpace: "ACEScg"' <<< "$info" && pass "OpenImageIO reads oiio:ColorSpace ACEScg" \
  || fail "no oiio:ColorSpace ACEScg: $(grep -i colorspace <<< "$info")"
grep -q 'chromaticities' <<< "$info" && pass "the chromaticities are kept" || fail "no chromaticities"
oiiotool --colorconfig ocio/config.ocio out/default.exr --ch R,G,B --ociodisplay "sRGB - Display" "ACES 1.0 - SDR Video" -o x.png \
  > plain.log 2>&1 && pass "the display transform runs with no --iscolorspace" \
  || fail "the display transform without --iscolorspace: $(tail -1 plain.log)"
oiiotool --colorconfig ocio/config.ocio out/default.exr --ch R,G,B --iscolorspace ACEScg \
  --ociodisplay "sRGB - Display" "ACES 1.0 - SDR Video" -o ref.png > ref.log 2>&1 || fail "reference transform"
d=$(oiiotool x.png ref.png --absdiff --printstats 2>&1 | awk '/Stats Max:/ {for (i = 3; i <= 5; i++) if ($i + 0 > m) m = $i + 0} END {print m + 0}')
[ "$d" = 0 ] && pass "equal to --iscolorspace ACEScg" || fail "differs from --iscolorspace ACEScg by $d"
finish
