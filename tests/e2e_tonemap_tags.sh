#!/usr/bin/env bash
# umbra-tonemap's outputs say which display their pixels are for: PNG carries the sRGB chunk
# (with its gAMA/cHRM fallback) for sRGB - Display, gAMA + cHRM for the pure-power displays
# (Rec.1886 2.4, P3-D65 2.6), nothing for the Raw view; EXR carries the display's primaries as
# chromaticities (Rec.2020 for Rec.2100-PQ), not the AP1 of the scene-linear input.
# The PNG chunks are read here byte by byte (od), independently of the writer.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_TONEMAP:?}"
TM="$UMBRA_TONEMAP"
command -v oiiotool > /dev/null || { fail "oiiotool not installed (tools/install-deps.sh)"; finish; }
AP1="0.713,0.293,0.165,0.830,0.128,0.044,0.32168,0.33767"
oiiotool --pattern constant:color=0.18,0.18,0.18 8x4 3 --attrib:type=float[8] chromaticities "$AP1" \
  -d float -o "$T/grey.exr" --chnames physics.rmin --ch physics.rmin -o "$T/data.exr" \
  || fail "making the inputs"

# chunks FILE: "TYPE HEXDATA" for each chunk before IDAT (a walk by the chunk lengths)
chunks() {
  od -An -v -tu1 "$1" | awk '{ for (k = 1; k <= NF; k++) b[++n] = $k }
  END {
    sig = ""; for (k = 1; k <= 8; k++) sig = sig sprintf("%02x", b[k])
    if (sig != "89504e470d0a1a0a") { print "NOT-PNG"; exit }
    i = 9
    while (i + 8 <= n) {
      len = 0; for (k = 0; k < 4; k++) len = len * 256 + b[i + k]
      type = ""; for (k = 4; k < 8; k++) type = type sprintf("%c", b[i + k])
      if (type == "IDAT") exit
      data = ""; for (k = 0; k < len && k < 64; k++) data = data sprintf("%02x", b[i + 8 + k])
      print type, data
      i += 12 + len
    }
  }'
}
# the expected cHRM data: white, red, green, blue x,y times 100000, 4 bytes each
chrm() { for v in "$@"; do printf '%08x' "$v"; done; }
REC709=$(chrm 31270 32900 64000 33000 30000 60000 15000 6000)
P3=$(chrm 31270 32900 68000 32000 26500 69000 15000 6000)

# the runs in parallel (each spends ~0.3 s loading OpenImageIO): NAME then the arguments
tm() { local name="$1"; shift; ( "$TM" "$@" > "$T/$name.log" 2>&1 || echo "$name" >> "$T/failed" ) & }
tm srgb "$T/grey.exr" -o "$T/srgb.png"
tm tv "$T/grey.exr" -o "$T/tv.png" --display "Rec.1886 Rec.709 - Display"
tm p3 "$T/grey.exr" -o "$T/p3.png" --display "P3-D65 - Display"
tm raw "$T/grey.exr" -o "$T/raw.png" --view Raw
tm aov "$T/data.exr" -o "$T/aov.png" --aov physics.rmin
tm pq "$T/grey.exr" -o "$T/pq.exr" --display "Rec.2100-PQ - Display" \
  --view "ACES 1.1 - HDR Video (1000 nits & P3 lim)"
tm pqp3 "$T/grey.exr" -o "$T/pqp3.exr" --display "ST2084-P3-D65 - Display" \
  --view "ACES 1.1 - HDR Video (1000 nits & P3 lim)"
tm sdr "$T/grey.exr" -o "$T/sdr.exr"
wait
[ -e "$T/failed" ] && fail "umbra-tonemap failed: $(cat "$T/failed")"

for f in srgb aov; do
  c=$(chunks "$T/$f.png")
  grep -qx "sRGB 00" <<< "$c" && grep -qx "gAMA 0000b18f" <<< "$c" && grep -qx "cHRM $REC709" <<< "$c" \
    && pass "$f.png: sRGB chunk, gAMA 45455, cHRM BT.709/D65" || fail "$f.png chunks: $c"
done
c=$(chunks "$T/tv.png")
grep -qx "gAMA $(printf '%08x' 41667)" <<< "$c" && grep -qx "cHRM $REC709" <<< "$c" && ! grep -q '^sRGB' <<< "$c" \
  && pass "Rec.1886 PNG: gAMA 1/2.4, cHRM BT.709, no sRGB chunk" || fail "tv.png chunks: $c"
c=$(chunks "$T/p3.png")
grep -qx "gAMA $(printf '%08x' 38462)" <<< "$c" && grep -qx "cHRM $P3" <<< "$c" && ! grep -q '^sRGB' <<< "$c" \
  && pass "P3-D65 PNG: gAMA 1/2.6, cHRM P3-D65" || fail "p3.png chunks: $c"
c=$(chunks "$T/raw.png")
grep -Eq '^(sRGB|gAMA|cHRM|iCCP|cICP) ' <<< "$c" && fail "the Raw view is tagged: $c" \
  || pass "the Raw view's PNG has no colour chunk"
# the chunks are well formed: OpenImageIO reads the pictures back
iinfo "$T/srgb.png" "$T/tv.png" "$T/p3.png" > /dev/null 2>&1 && pass "the tagged PNGs read back" \
  || fail "a tagged PNG does not read back: $(iinfo "$T/srgb.png" "$T/tv.png" "$T/p3.png" 2>&1 | tail -2)"

iinfo -v "$T/pq.exr" "$T/pqp3.exr" "$T/sdr.exr" > "$T/exr.txt" 2>&1
chroma() { awk -v f="$1" '$1 ~ "^"f {on = 1} on && /chromaticities:/ {sub(/.*chromaticities: /, ""); print; exit}' "$T/exr.txt"; }
[ "$(chroma "$T/pq.exr")" = "0.708, 0.292, 0.17, 0.797, 0.131, 0.046, 0.3127, 0.329" ] \
  && pass "Rec.2100-PQ EXR: Rec.2020 primaries, D65" || fail "pq.exr chromaticities: $(chroma "$T/pq.exr")"
[ "$(chroma "$T/pqp3.exr")" = "0.68, 0.32, 0.265, 0.69, 0.15, 0.06, 0.3127, 0.329" ] \
  && pass "ST2084-P3-D65 EXR: P3-D65 primaries" || fail "pqp3.exr chromaticities: $(chroma "$T/pqp3.exr")"
[ "$(chroma "$T/sdr.exr")" = "0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329" ] \
  && pass "sRGB EXR: BT.709 primaries" || fail "sdr.exr chromaticities: $(chroma "$T/sdr.exr")"
grep -q 'umbra:colorSpace: "Rec.2100-PQ - Display"' "$T/exr.txt" || fail "pq.exr lacks umbra:colorSpace"
finish
