#!/usr/bin/env bash
# make_stmap_figure.sh - the compositor's path of docs/sky.md: a plate lensed by a render's
# stmap.R/G channels, next to umbra's own sky.model: map render of the same sky.
#
#   bash docs/make_stmap_figure.sh       # uses build/umbra-render, build/umbra-plate, build/umbra-tonemap
#   UMBRA_RENDER=... UMBRA_PLATE=... UMBRA_TONEMAP=... bash docs/make_stmap_figure.sh
#
# 1. A labelled world map (oiiotool): a 10-degree checker, tinted by the axis each quarter of
#    the sky faces (+x red, +y green, -x blue, -y yellow), labels on the equator, N and S at
#    +-40 degrees; 2304 x 1152, linear, no chromaticities (so taken as ACEScg).
# 2. umbra renders config/scenes/default.yaml with sky.model: map on it (sky.rotation 180, so
#    the camera looks at the +x label; sky.exposure 23 against the disk's automatic exposure),
#    480 x 270, image.samples 1 (each pixel's beauty ray is its stmap ray), disk.outer 14.
# 3. umbra-plate turns the world map into the view-centred plate (4608 x 2304, twice the map,
#    exposed like the beauty: 2^(exposure + sky.exposure) nu^4).
# 4. oiiotool --st_warp lenses the plate with stmap.R/G (bilinear, flip_t: v runs up) and the
#    disk is put over it: comp = beauty A + lensed (1 - A) (A is 0 or 1 at one sample).
# 5. The difference |beauty - comp| (largest channel) over the map's white (the plate's
#    maximum), on sky pixels (physics.hit = 0), is printed and shown in false colour; also by
#    the length of each pixel's beam on the world map, estimated from the stmap (as
#    tests/e2e_plate.sh does): the renderer filters the map over that beam, the STMap does not.
# Writes docs/images/stmap-plate.png (the plate) and stmap-lensed.png (umbra's map render | the
# STMapped plate | their difference);
# the EXRs go to a temporary directory that is removed on exit. About 25 s on 2 cores.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
plate="${UMBRA_PLATE:-$root/build/umbra-plate}"
tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
font=/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf   # fonts-dejavu-core
img="$root/docs/images"

for exe in "$render" "$plate" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_stmap_figure.sh: $exe not found; build first (cmake -S . -B build && cmake --build build -j2)" >&2; exit 1; }
done
command -v oiiotool > /dev/null || { echo "make_stmap_figure.sh: oiiotool not found (openimageio-tools)" >&2; exit 1; }
[ -f "$font" ] || { echo "make_stmap_figure.sh: $font not found (fonts-dejavu-core)" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$img"
W=480 H=270

# 1. The world map. Columns: s = (i + 1/2)/2304, longitude 2 pi (1/2 - s): +x in the middle,
#    +y a quarter to the left, -y a quarter to the right, -x at both edges.
t="--text:size=110:color=0.08,0.08,0.08:font=$font:xalign=center:yalign=center"
oiiotool --pattern checker:width=64:height=64:color1=1,1,1:color2=0.45,0.45,0.45 2304x1152 3 \
  --pattern constant:color=0.3,0.4,1 2304x1152 3 \
  --fill:color=0.3,1,0.35 576x1152+288+0 --fill:color=1,0.3,0.25 576x1152+864+0 \
  --fill:color=1,0.85,0.2 576x1152+1440+0 --mul \
  $t:x=576:y=576 "+y" $t:x=1152:y=576 "+x" $t:x=1728:y=576 "-y" \
  $t:x=144:y=576 "-x" $t:x=2160:y=576 "-x" \
  $t:x=576:y=320 N $t:x=1152:y=320 N $t:x=1728:y=320 N $t:x=54:y=320 N $t:x=2250:y=320 N \
  $t:x=576:y=832 S $t:x=1152:y=832 S $t:x=1728:y=832 S $t:x=54:y=832 S $t:x=2250:y=832 S \
  -d float -o "$tmp/world.exr"

# 2. umbra's own render of that sky.
"$render" "$root/config/scenes/default.yaml" -o "$tmp/render.exr" --quiet \
  --set sky.model=map --set sky.map="$tmp/world.exr" --set sky.rotation=180 \
  --set sky.exposure=23 --set disk.outer=14 --set image.width=$W --set image.height=$H \
  --set image.samples=1 --set 'output.aovs=[stmap,hit]'

# 3. The view-centred plate of the same sky, in the render's frame and exposure.
"$plate" "$tmp/world.exr" --for "$tmp/render.exr" --exposed --size 4608x2304 -o "$tmp/plate.exr"

# 4. The compositor's path: STMap the plate, put the disk over it. st_warp's output has the
#    plate's size with the render's pixels in its corner: cut them out.
oiiotool "$tmp/plate.exr" "$tmp/render.exr" --ch stmap.R,stmap.G \
  --st_warp:filter=triangle:flip_t=1 --cut ${W}x${H}+0+0 -o "$tmp/lensed.exr"
oiiotool "$tmp/render.exr" --ch A,A,A --chnames R,G,B -o "$tmp/alpha.exr"
oiiotool "$tmp/render.exr" --ch R,G,B "$tmp/alpha.exr" --mul \
  "$tmp/lensed.exr" "$tmp/alpha.exr" --subc 1 --mulc -1 --mul --add -o "$tmp/comp.exr"

# 5. The difference over the map's white, and a sky mask (1 where physics.hit = 0).
white=$(oiiotool "$tmp/plate.exr" --printstats | awk '/Stats Max/ {m = $3; for (i = 4; i <= 5; i++) if ($i > m) m = $i; print m}')
oiiotool "$tmp/render.exr" --ch R,G,B "$tmp/comp.exr" --absdiff --maxchan --divc "$white" \
  "$tmp/render.exr" --ch physics.hit --clamp:min=0:max=1 --subc 1 --mulc -1 --mul \
  --chnames diff -d float -o "$tmp/diff.exr"
oiiotool "$tmp/diff.exr" "$tmp/render.exr" --ch physics.hit --chappend -o "$tmp/diffhit.exr"
oiiotool --dumpdata "$tmp/diffhit.exr" | awk '/Pixel/ && $NF == 0 {print $(NF - 1)}' | sort -g \
  > "$tmp/sky.txt"
awk '{v[NR] = $1; if ($1 <= 1e-6) same++}
     END {n = NR
          printf "sky pixels: %d; |umbra - STMapped plate| / white: median %.1e, 99th percentile %.1e, 99.9th %.1e, max %.1e; %.1f %% within 1e-6\n",
                 n, v[int((n + 1) / 2)], v[int(0.99 * n)], v[int(0.999 * n)], v[n], 100 * same / n}' \
  "$tmp/sky.txt"

# The same by beam. The stmap's screen derivatives (central differences of the directions the
# neighbours' stmap names, one-sided next to non-sky pixels) are the image-to-sky Jacobian J;
# one sample per pixel stands for the beam J / sqrt(pi). In the world map's (lon, lat) plane
# (east over cos lat), where its texels are pi / 1152 square, its axes decide the renderer's
# filter (docs/sky.md): below half a texel across and 3/4 of a texel along, one bilinear fetch
# of the map's own texels, as the plate's; longer, the map averaged along the beam.
oiiotool "$tmp/diff.exr" "$tmp/render.exr" --ch stmap.R,stmap.G,physics.hit --chappend \
  --chnames c0,c1,c2,c3 -d float -o "$tmp/diffst.exr"
inc=$(oiiotool --info -v "$tmp/render.exr" | awk '$1 == "inclination:" {print $2; exit}')
oiiotool --dumpdata "$tmp/diffst.exr" | awk -v inc="$inc" -v mh=1152 '
BEGIN { pi = atan2(0, -1); t = inc * pi / 180; tex = pi / mh
        er[0] = sin(t); er[1] = 0; er[2] = cos(t); et[0] = cos(t); et[1] = 0; et[2] = -sin(t) }
/Pixel/ { gsub(/[(),:]/, " "); x = $2; y = $3; if (x >= W) W = x + 1; if (y >= H) H = y + 1
  sky[x, y] = $7 == 0; diff[x, y] = $4; lon = 2 * pi * ($5 - 0.5); lat = pi * ($6 - 0.5)
  for (k = 0; k < 3; k++)
    d[x, y, k] = -cos(lat) * cos(lon) * er[k] + (k == 1) * cos(lat) * sin(lon) - sin(lat) * et[k] }
function jac(x, y, dx, dy, j,   k, a, b) {
  a = sky[x + dx, y + dy]; b = sky[x - dx, y - dy]
  if (!a && !b) return 0
  for (k = 0; k < 3; k++)
    j[k] = a && b ? (d[x + dx, y + dy, k] - d[x - dx, y - dy, k]) / 2 : \
           a ? d[x + dx, y + dy, k] - d[x, y, k] : d[x, y, k] - d[x - dx, y - dy, k]
  return 1 }
function class(x, y,   lon, cl, sl, e0, e1, n0, n1, ue, un, ve, vn, a, b, c, l1, l2) {
  if (!jac(x, y, 1, 0, jx) || !jac(x, y, 0, 1, jy)) return 3
  lon = atan2(d[x, y, 1], d[x, y, 0]); cl = sqrt(d[x, y, 0] ^ 2 + d[x, y, 1] ^ 2); sl = d[x, y, 2]
  e0 = -sin(lon); e1 = cos(lon); n0 = -sl * cos(lon); n1 = -sl * sin(lon)
  ue = (jx[0] * e0 + jx[1] * e1) / cl; un = jx[0] * n0 + jx[1] * n1 + jx[2] * cl
  ve = (jy[0] * e0 + jy[1] * e1) / cl; vn = jy[0] * n0 + jy[1] * n1 + jy[2] * cl
  a = (ue * ue + ve * ve) / pi; b = (ue * un + ve * vn) / pi; c = (un * un + vn * vn) / pi
  l1 = (a + c) / 2 + sqrt(((a - c) / 2) ^ 2 + b * b); l2 = l1 > 0 ? (a * c - b * b) / l1 : 0
  l1 = sqrt(l1) / tex; l2 = sqrt(l2 > 0 ? l2 : 0) / tex
  return l1 < 0.75 && l2 < 0.5 ? 0 : l1 < 2 ? 1 : l1 < 10 ? 2 : 3 }
END { for (y = 0; y < H; y++) for (x = 0; x < W; x++)
        if (sky[x, y]) print class(x, y), diff[x, y] }' | sort -k1,1n -k2,2g |
  awk 'BEGIN {name[0] = "beam below the renderer'"'"'s filter"; name[1] = "beam 3/4 to 2 texels"
              name[2] = "beam 2 to 10 texels"; name[3] = "beam 10 texels or more (or unknown)"}
       {if (NR > 1 && $1 != c) out(); c = $1; v[++n] = $2; same += $2 <= 1e-6}
       function at(p) {return v[int(p * n) > 0 ? int(p * n) : 1]}
       function out() {
         printf "  %s: %d pixels; median %.1e, 99th %.1e, 99.9th %.1e, max %.1e; %.1f %% within 1e-6\n",
                name[c], n, at(0.5), at(0.99), at(0.999), v[n], 100 * same / n; n = same = 0}
       END {out()}'

# The panels: ACES 1.0 SDR video, one stop down like docs/images/default.png; the plate at the
# mosaic's width; the difference on magma from 0 to 5 % of white.
oiiotool "$tmp/plate.exr" --resize $((2 * H))x${H} -o "$tmp/plate-small.exr"
"$tonemap" "$tmp/plate-small.exr" -o "$tmp/p0.png" --exposure -1
"$tonemap" "$tmp/render.exr" -o "$tmp/p1.png" --exposure -1
"$tonemap" "$tmp/comp.exr" -o "$tmp/p2.png" --exposure -1
"$tonemap" "$tmp/diff.exr" -o "$tmp/p3.png" --aov diff --range 0:0.05 --colormap magma --legend
# Captions under the two pictures, as tall as the difference's colour bar.
cap="--text:size=18:color=0.85,0.85,0.85:font=$font:x=$((W / 2)):y=$((H + 24)):xalign=center"
strip="--pattern constant:color=0.07,0.07,0.07 ${W}x$((H + 36)) 3"
oiiotool "$tmp/p1.png" $strip $cap "umbra, sky.model: map" --paste +0+0 -o "$tmp/c1.png"
oiiotool "$tmp/p2.png" $strip $cap "the plate, STMapped by stmap.R/G" --paste +0+0 -o "$tmp/c2.png"
oiiotool "$tmp/c1.png" "$tmp/c2.png" "$tmp/p3.png" --mosaic:pad=6 3x1 -o "$tmp/row.png"
oiiotool "$tmp/p0.png" -o "$img/stmap-plate.png"
oiiotool "$tmp/row.png" -o "$img/stmap-lensed.png"
ls -l "$img/stmap-plate.png" "$img/stmap-lensed.png"
