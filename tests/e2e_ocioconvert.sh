#!/usr/bin/env bash
# docs/tonemap.md's ocioconvert recipe runs as pasted: OpenColorIO's ocioconvert refuses umbra's
# EXR (data channels beside RGBA), and after the documented oiiotool --ch R,G,B extraction it
# converts the beauty to "sRGB - Texture" (equal to oiiotool --colorconvert) and views it
# through "sRGB - Display" / "ACES 1.0 - SDR Video" (equal to umbra-tonemap at --exposure 0).
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_TONEMAP:?}"
for tool in ocioconvert oiiotool; do
  command -v "$tool" > /dev/null || { fail "$tool not installed (tools/install-deps.sh)"; finish; }
done
small_scene
mkdir -p "$T/w/out"
ln -s "$UMBRA_SOURCE_DIR/ocio" "$T/w/ocio"
"$UMBRA_RENDER" "$T/small.yaml" -o "$T/w/out/default.exr" --quiet || fail "render failed"
block=$(sed -n '/BEGIN ocioconvert/,/END ocioconvert/p' "$UMBRA_SOURCE_DIR/docs/tonemap.md" \
  | sed '1,2d;$d' | sed '$d')
[ -n "$block" ] || { fail "docs/tonemap.md has no ocioconvert block"; finish; }
cd "$T/w" || exit 1
OCIO=ocio/config.ocio ocioconvert out/default.exr ACEScg out/direct.exr "sRGB - Texture" \
  > direct.log 2>&1 && fail "ocioconvert now reads the AOV EXR: drop the recipe" \
  || { grep -q "Unsupported channel ordering" direct.log && pass "ocioconvert refuses the AOV EXR as documented" \
       || fail "ocioconvert's refusal changed: $(tail -1 direct.log)"; }
bash -euo pipefail -c "$block" > block.log 2>&1 && pass "the documented commands run" \
  || fail "the documented commands: $(tail -3 block.log)"
oiiotool --colorconfig ocio/config.ocio out/default.exr --ch R,G,B --colorconvert ACEScg "sRGB - Texture" \
  -d float -o out/ref-texture.exr || fail "oiiotool --colorconvert"
d=$(oiiotool out/default-srgb-texture.exr out/ref-texture.exr --absdiff --printstats 2>&1 \
    | awk '/Stats Max:/{m = 0; for (i = 3; i <= 5; i++) if ($i > m) m = $i; print m}')
awk -v d="$d" 'BEGIN { exit !(d != "" && d < 1e-6) }' \
  && pass "ocioconvert's sRGB - Texture equals oiiotool's (max difference $d)" || fail "texture differs by '$d'"
"$UMBRA_TONEMAP" out/default.exr -o out/tm.png --exposure 0 || fail "umbra-tonemap"
c=$(oiiotool out/default-view.png out/tm.png --absdiff --printstats 2>&1 \
    | awk '/Stats Max:/{m = 0; for (i = 3; i <= 5; i++) if ($i > m) m = $i; printf "%d\n", m * 255 + 0.5}')
[ -n "$c" ] && [ "$c" -le 1 ] && pass "ocioconvert --view equals umbra-tonemap --exposure 0 ($c codes)" \
  || fail "ocioconvert --view differs from umbra-tonemap by '$c' codes"
finish
