#!/usr/bin/env bash
# make_figures.sh - renders config/scenes/default.yaml (and, with a starfield, seed.yaml) and
# writes the PNGs in docs/images/.
#
#   bash docs/make_figures.sh            # uses build/umbra-render
#   UMBRA_RENDER=/path/to/umbra-render bash docs/make_figures.sh
#
# Uses the project's own look stage, umbra-tonemap (ACES 1.3 through OpenColorIO), for the
# beauty and for the false-colour AOVs. Writes docs/images/{default,redshift,hit,rhit}.png and
# the sky's pictures {starfield,seed}.png (docs/sky.md, README.md); the EXRs go to a temporary
# directory that is removed on exit.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
scene="$root/config/scenes/default.yaml"
img="$root/docs/images"

tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
for exe in "$render" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_figures.sh: $exe not found; build first (cmake -S . -B build && cmake --build build -j2)" >&2; exit 1; }
done

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$img"

"$render" "$scene" -o "$tmp/default.exr" --stats "$tmp/default.json" --quiet
exr="$tmp/default.exr"

# Beauty: ACES 1.0 SDR video on the sRGB display, one stop down from the automatic exposure.
"$tonemap" "$exr" -o "$img/default.png" --exposure -1
# Data channels in false colour with a legend: redshift on the diverging map centred on 1,
# hit classes and the disk-hit radius on sequential maps.
"$tonemap" "$exr" -o "$img/redshift.png" --aov physics.redshift --range 0.5:1.5 --legend
"$tonemap" "$exr" -o "$img/hit.png" --aov physics.hit --range 0:3 --legend
"$tonemap" "$exr" -o "$img/rhit.png" --aov physics.rhit --range 6:20 --legend

# The lensed starfield over the default scene (docs/sky.md) and the seed scene (README.md), one
# stop down as the beauty above.
"$render" "$scene" -o "$tmp/starfield.exr" --quiet --set sky.model=starfield \
  --set sky.density=20000 --set sky.exposure=40
"$tonemap" "$tmp/starfield.exr" -o "$img/starfield.png" --exposure -1
"$render" "$root/config/scenes/seed.yaml" -o "$tmp/seed.exr" --quiet
"$tonemap" "$tmp/seed.exr" -o "$img/seed.png" --exposure -1

cat "$tmp/default.json"
ls -l "$img"/*.png
