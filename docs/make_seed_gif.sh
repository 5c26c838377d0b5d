#!/usr/bin/env bash
# make_seed_gif.sh - a short loop of config/scenes/seed.yaml for docs/turbulence.md, and the
# strip of four of its frames (t = 0, 4, 8, 12 s) beside it.
#
#   bash docs/make_seed_gif.sh       # uses build/umbra-render and build/umbra-tonemap
#   UMBRA_RENDER=... UMBRA_TONEMAP=... bash docs/make_seed_gif.sh
#
# 24 frames 1 s of scene time apart (animation.fps 1: the inner disk turns by Omega = r^-3/2 =
# 0.13 rad/s, the starfield drifts 0.024 rad/s), 320 x 180, the scene's 2 samples per pixel,
# beauty only; each tone-mapped like the strip (ACES 1.0 SDR video, --exposure -1), then
# assembled by oiiotool into docs/images/seed.gif at 10 frames per second, looping. The EXRs
# and PNGs go to a temporary directory that is removed on exit. About 40 s on 2 cores.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
img="$root/docs/images"

for exe in "$render" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_seed_gif.sh: $exe not found; build first (cmake -S . -B build && cmake --build build -j2)" >&2; exit 1; }
done
command -v oiiotool > /dev/null || { echo "make_seed_gif.sh: oiiotool not found (openimageio-tools)" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$img"

"$render" "$root/config/scenes/seed.yaml" -o "$tmp/seed.exr" --frames 0-23 --quiet \
  --set animation.fps=1 --set image.width=320 --set image.height=180 --set 'output.aovs=[]'
for f in "$tmp"/seed.*.exr; do
  "$tonemap" "$f" -o "${f%.exr}.png" --exposure -1
done
oiiotool "$tmp"/seed.*.png --siappendall --attrib:type=rational FramesPerSecond 10/1 \
  -o "$img/seed.gif"
oiiotool "$tmp/seed.0000.png" "$tmp/seed.0004.png" "$tmp/seed.0008.png" "$tmp/seed.0012.png" \
  --mosaic 4x1 -o "$img/seed-strip.png"
ls -l "$img/seed.gif" "$img/seed-strip.png"
