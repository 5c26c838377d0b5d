#!/usr/bin/env bash
# ocio/config.ocio offers the names of the Academy's ACES 1.3 CG config
# (cg-config-v1.0.0_aces-v1.3_ocio-v2.1), so a studio config drops in: every colour space, display,
# view, look and named transform of it is here, and the spaces convert as their definitions say.
# The expected values are computed here from first principles (primaries and white points ->
# RGB-to-XYZ matrices, Bradford adaptation, the transfer functions), not taken from OCIO.
source "$(dirname "$0")/lib_e2e.sh"
CFG="$UMBRA_SOURCE_DIR/ocio/config.ocio"
for tool in ociocheck oiiotool; do
  command -v "$tool" > /dev/null || { fail "$tool not installed (tools/install-deps.sh)"; finish; }
done

ociocheck --iconfig "$CFG" > "$T/ociocheck.txt" 2>&1 || fail "ociocheck: $(tail -3 "$T/ociocheck.txt")"
grep -Eq 'ERROR|WARNING' "$T/ociocheck.txt" && fail "ociocheck: $(grep -E 'ERROR|WARNING' "$T/ociocheck.txt" | head -3)"
spaces=$(sed -n '/^\*\* ColorSpaces \*\*/,/^$/p' "$T/ociocheck.txt")
missing=""
while IFS= read -r name; do
  grep -qxF "$name" <<< "$spaces" || missing="$missing [$name]"
done <<'NAMES'
ACES2065-1
ACEScc
ACEScct
ACEScg
Linear P3-D65
Linear Rec.2020
Linear Rec.709 (sRGB)
Gamma 1.8 Rec.709 - Texture
Gamma 2.2 AP1 - Texture
Gamma 2.2 Rec.709 - Texture
Gamma 2.4 Rec.709 - Texture
sRGB Encoded AP1 - Texture
sRGB - Texture
Raw
CIE-XYZ-D65
sRGB - Display
Rec.1886 Rec.709 - Display
Rec.2100-PQ - Display
ST2084-P3-D65 - Display
P3-D65 - Display
NAMES
[ -z "$missing" ] && pass "the CG config's colour spaces" || fail "colour spaces missing:$missing"
missing=""
while IFS= read -r pair; do
  grep -qF "($pair)" "$T/ociocheck.txt" || missing="$missing [$pair]"
done <<'PAIRS'
sRGB - Display, ACES 1.0 - SDR Video
sRGB - Display, Un-tone-mapped
sRGB - Display, Raw
Rec.1886 Rec.709 - Display, ACES 1.0 - SDR Video
Rec.1886 Rec.709 - Display, Un-tone-mapped
Rec.1886 Rec.709 - Display, Raw
Rec.2100-PQ - Display, ACES 1.1 - HDR Video (1000 nits & Rec.2020 lim)
Rec.2100-PQ - Display, Un-tone-mapped
Rec.2100-PQ - Display, Raw
ST2084-P3-D65 - Display, ACES 1.1 - HDR Video (1000 nits & P3 lim)
ST2084-P3-D65 - Display, Un-tone-mapped
ST2084-P3-D65 - Display, Raw
P3-D65 - Display, ACES 1.0 - SDR Cinema
P3-D65 - Display, Un-tone-mapped
P3-D65 - Display, Raw
PAIRS
[ -z "$missing" ] && pass "the CG config's displays and views" || fail "display/view pairs missing:$missing"
grep -qxF "ACES 1.3 Reference Gamut Compression" "$T/ociocheck.txt" || fail "look missing"
for nt in "sRGB - Curve" "Rec.1886 - Curve"; do
  grep -qF "name: $nt" "$CFG" || fail "named transform $nt missing"
done
# aliases a studio pipeline types (Nuke, Houdini and MaterialX use the short ones)
for alias in srgb_tx srgb_texture "Utility - sRGB - Texture" g22_rec709_tx srgb_encoded_ap1_tx \
             acescc_ap1 lin_p3d65 lin_rec2020 st2084_p3d65_display; do
  grep -Eq "aliases: \[(.*, )?$alias(, .*)?\]" "$CFG" || fail "alias $alias missing"
done

# --- conversions, against the formulas ---
# One ACEScg colour inside every target gamut (no negative channel after any matrix).
IN="0.3,0.2,0.1"
targets=("sRGB - Texture" "Gamma 2.2 Rec.709 - Texture" "Gamma 1.8 Rec.709 - Texture"
         "Gamma 2.4 Rec.709 - Texture" "sRGB Encoded AP1 - Texture" "Gamma 2.2 AP1 - Texture"
         "ACEScc" "Linear P3-D65" "Linear Rec.2020" "Linear Rec.709 (sRGB)" "srgb_tx")
args=()
for t in "${targets[@]}"; do args+=(--dup --colorconvert ACEScg "$t" --echo "to $t" --printstats --pop); done
oiiotool --colorconfig "$CFG" --pattern "constant:color=$IN" 1x1 3 -d float "${args[@]}" \
  > "$T/conv.txt" 2>&1 || fail "oiiotool --colorconvert: $(tail -2 "$T/conv.txt")"
got() { awk -v t="to $1" '$0 == t {f = 1; next} f && /Stats Avg:/ {print $3, $4, $5; exit}' "$T/conv.txt"; }
# expected VALUE for each target: awk computes M = XYZ->target * Bradford(D60->dst white) * AP1->XYZ
expect() {
  awk -v target="$1" -v rgb="$IN" '
  function npm(rx, ry, gx, gy, bx, by, wx, wy, M,   P, Pi, S, i, j) {
    P[0,0] = rx / ry; P[0,1] = gx / gy; P[0,2] = bx / by
    P[1,0] = 1; P[1,1] = 1; P[1,2] = 1
    P[2,0] = (1 - rx - ry) / ry; P[2,1] = (1 - gx - gy) / gy; P[2,2] = (1 - bx - by) / by
    inv(P, Pi)
    for (i = 0; i < 3; i++) S[i] = Pi[i,0] * wx / wy + Pi[i,1] + Pi[i,2] * (1 - wx - wy) / wy
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) M[i,j] = P[i,j] * S[j]
  }
  function inv(A, B,   d) {
    d = A[0,0] * (A[1,1] * A[2,2] - A[1,2] * A[2,1]) - A[0,1] * (A[1,0] * A[2,2] - A[1,2] * A[2,0]) \
      + A[0,2] * (A[1,0] * A[2,1] - A[1,1] * A[2,0])
    B[0,0] = (A[1,1] * A[2,2] - A[1,2] * A[2,1]) / d; B[0,1] = (A[0,2] * A[2,1] - A[0,1] * A[2,2]) / d
    B[0,2] = (A[0,1] * A[1,2] - A[0,2] * A[1,1]) / d; B[1,0] = (A[1,2] * A[2,0] - A[1,0] * A[2,2]) / d
    B[1,1] = (A[0,0] * A[2,2] - A[0,2] * A[2,0]) / d; B[1,2] = (A[0,2] * A[1,0] - A[0,0] * A[1,2]) / d
    B[2,0] = (A[1,0] * A[2,1] - A[1,1] * A[2,0]) / d; B[2,1] = (A[0,1] * A[2,0] - A[0,0] * A[2,1]) / d
    B[2,2] = (A[0,0] * A[1,1] - A[0,1] * A[1,0]) / d
  }
  function mul(A, B, C,   i, j, k) {
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
      C[i,j] = 0; for (k = 0; k < 3; k++) C[i,j] += A[i,k] * B[k,j]
    }
  }
  # von Kries in the Bradford cone space (Lam 1985; the matrix as in ACES and OCIO)
  function bradford(sx, sy, dx, dy, M,   K, Ki, s, d, D, T, i, j) {
    K[0,0] = 0.8951; K[0,1] = 0.2664; K[0,2] = -0.1614
    K[1,0] = -0.7502; K[1,1] = 1.7135; K[1,2] = 0.0367
    K[2,0] = 0.0389; K[2,1] = -0.0685; K[2,2] = 1.0296
    inv(K, Ki)
    for (i = 0; i < 3; i++) {
      s[i] = K[i,0] * sx / sy + K[i,1] + K[i,2] * (1 - sx - sy) / sy
      d[i] = K[i,0] * dx / dy + K[i,1] + K[i,2] * (1 - dx - dy) / dy
    }
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) D[i,j] = (i == j) ? d[i] / s[i] : 0
    mul(D, K, T); mul(Ki, T, M)
  }
  function srgb(x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * x ^ (1 / 2.4) - 0.055 }  # IEC 61966-2-1
  function log2(x) { return log(x) / log(2) }
  BEGIN {
    split(rgb, v, ",")
    wx = 0.32168; wy = 0.33767                                    # ACES white (S-2014-004)
    npm(0.713, 0.293, 0.165, 0.830, 0.128, 0.044, wx, wy, AP1)    # AP1 (S-2014-004)
    if (target ~ /Rec\.709/ || target == "sRGB - Texture" || target == "srgb_tx")
      { px = "0.64 0.33 0.30 0.60 0.15 0.06" }                    # ITU-R BT.709
    else if (target ~ /P3-D65/) px = "0.680 0.320 0.265 0.690 0.150 0.060"  # SMPTE EG 432-1
    else if (target ~ /Rec\.2020/) px = "0.708 0.292 0.170 0.797 0.131 0.046" # ITU-R BT.2020
    else px = ""
    if (px != "") {
      split(px, p, " ")
      npm(p[1], p[2], p[3], p[4], p[5], p[6], 0.3127, 0.3290, DST)  # D65
      inv(DST, DSTi); bradford(wx, wy, 0.3127, 0.3290, B)
      mul(B, AP1, T1); mul(DSTi, T1, M)
    } else {
      for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) M[i,j] = (i == j)
    }
    for (i = 0; i < 3; i++) lin[i] = M[i,0] * v[1] + M[i,1] * v[2] + M[i,2] * v[3]
    for (i = 0; i < 3; i++) {
      x = lin[i]
      if (target ~ /^sRGB/ || target == "srgb_tx") y = srgb(x)
      else if (target ~ /Gamma 1\.8/) y = x ^ (1 / 1.8)
      else if (target ~ /Gamma 2\.2/) y = x ^ (1 / 2.2)
      else if (target ~ /Gamma 2\.4/) y = x ^ (1 / 2.4)
      else if (target == "ACEScc") y = (log2(x) + 9.72) / 17.52   # S-2014-003, x >= 2^-15
      else y = x
      printf "%s%.7f", i ? " " : "", y
    }
  }'
}
worst=0 before=$fails
for t in "${targets[@]}"; do
  g=$(got "$t"); e=$(expect "$t")
  d=$(awk -v g="$g" -v e="$e" 'BEGIN { split(g, a, " "); split(e, b, " "); m = (length(a) == 3) ? 0 : 9
       for (i = 1; i <= 3; i++) { x = a[i] - b[i]; if (x < 0) x = -x; if (x > m) m = x }; print m }')
  # tolerance: float32 processing and the 6 decimals oiiotool prints (5e-7), with margin for the
  # published matrices' rounding in the configs (~1e-6)
  if awk -v d="$d" 'BEGIN { exit !(d < 2e-5) }'; then
    worst=$(awk -v a="$worst" -v b="$d" 'BEGIN { print (b > a) ? b : a }')
  else
    fail "ACEScg $IN -> $t: got [$g], the formula gives [$e]"
  fi
done
((fails == before)) && pass "ACEScg $IN into ${#targets[@]} spaces matches the formulas (largest difference $worst)"

# --- the command a compositor types, on a real render ---
small_scene
"$UMBRA_RENDER" "$T/small.yaml" --quiet || fail "render failed"
oiiotool --colorconfig "$CFG" "$T/small.exr" --ch R,G,B --colorconvert ACEScg "sRGB - Texture" \
  -o "$T/x.png" > "$T/oiio.txt" 2>&1 && [ -s "$T/x.png" ] \
  && pass "oiiotool --colorconvert ACEScg \"sRGB - Texture\" on a render" \
  || fail "oiiotool on a render: $(cat "$T/oiio.txt")"
finish
