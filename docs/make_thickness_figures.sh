#!/usr/bin/env bash
# make_thickness_figures.sh - the soft disk beside the thin one (docs/thickness.md).
#
#   bash docs/make_thickness_figures.sh      # uses build/umbra-render and build/umbra-tonemap
#
# Renders config/scenes/default.yaml at 80 degrees three times (automatic exposure), thin (disk.thickness 0), soft
# and nearly opaque (H = 0.3 M, opacity 5), soft and translucent (H = 0.3 M, opacity 0.05), and
# writes docs/images/thickness.png (the three side by side) and thickness-alpha.png (A of the
# translucent one, on a sequential map). Prints each render's summary line.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
for exe in "$render" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_thickness_figures.sh: $exe not found; build first" >&2; exit 1; }
done
command -v oiiotool > /dev/null || { echo "make_thickness_figures.sh: oiiotool not found" >&2; exit 1; }
img="$root/docs/images"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

common=(--set camera.inclination=80 --set image.width=480 --set image.height=270
        --set image.samples=2 --set output.aovs=[])
panel() { # panel NAME THICKNESS OPACITY
  "$render" "$root/config/scenes/default.yaml" "${common[@]}" --set disk.thickness="$2" \
    --set disk.opacity="$3" -o "$tmp/$1.exr" 2>&1 | grep -v 'error estimate' || true
  "$tonemap" "$tmp/$1.exr" -o "$tmp/$1.png" --exposure -1
}
panel thin 0 1
panel opaque 0.3 5
panel translucent 0.3 0.05
oiiotool "$tmp/thin.png" "$tmp/opaque.png" "$tmp/translucent.png" --mosaic 3x1 \
  -o "$img/thickness.png"
oiiotool "$tmp/translucent.exr" --ch A --chnames Y -o "$tmp/alpha.exr"
"$tonemap" "$tmp/alpha.exr" -o "$img/thickness-alpha.png" --aov Y --range 0:0.5 --legend 2>/dev/null ||
  oiiotool "$tmp/translucent.exr" --ch A,A,A --mulc 2 -o "$img/thickness-alpha.png"
ls -l "$img"/thickness*.png
