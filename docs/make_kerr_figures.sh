#!/usr/bin/env bash
# make_kerr_figures.sh - renders the three Kerr scenes and writes the PNGs of docs/kerr.md.
#
#   bash docs/make_kerr_figures.sh       # uses build/umbra-render and build/umbra-tonemap
#   UMBRA_RENDER=... UMBRA_TONEMAP=... bash docs/make_kerr_figures.sh
#
# The scenes are config/scenes/{gargantua,m87,retrograde}.yaml at reduced size (640 x 360,
# m87 480 x 480) with 2 samples per pixel; everything else is the scene file's. Writes
# docs/images/{gargantua,m87,retrograde,gargantua-redshift}.png; the EXRs go to a temporary
# directory that is removed on exit. About 15 s of rendering on 2 cores.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
scenes="$root/config/scenes"
img="$root/docs/images"

for exe in "$render" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_kerr_figures.sh: $exe not found; build first (cmake -S . -B build && cmake --build build -j2)" >&2; exit 1; }
done

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$img"

wide=(--set image.width=640 --set image.height=360 --set image.samples=2)
square=(--set image.width=480 --set image.height=480 --set image.samples=2)

"$render" "$scenes/gargantua.yaml" "${wide[@]}" -o "$tmp/gargantua.exr" --stats "$tmp/gargantua.json"
"$render" "$scenes/m87.yaml" "${square[@]}" -o "$tmp/m87.exr" --stats "$tmp/m87.json"
"$render" "$scenes/retrograde.yaml" "${wide[@]}" -o "$tmp/retrograde.exr" --stats "$tmp/retrograde.json"

# Beauty: ACES 1.0 SDR video on the sRGB display; Gargantua three stops up, as its scene file says.
"$tonemap" "$tmp/gargantua.exr" -o "$img/gargantua.png" --exposure 3
"$tonemap" "$tmp/m87.exr" -o "$img/m87.png" --exposure 0
"$tonemap" "$tmp/retrograde.exr" -o "$img/retrograde.png" --exposure 0
# g on the diverging map centred on 1, wide enough for the near-extremal disk.
"$tonemap" "$tmp/gargantua.exr" -o "$img/gargantua-redshift.png" --aov physics.redshift \
  --range 0.2:1.8 --legend

ls -l "$img"/gargantua.png "$img"/m87.png "$img"/retrograde.png "$img"/gargantua-redshift.png
