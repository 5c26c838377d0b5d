#!/usr/bin/env bash
# make_flyby.sh - docs/flyby.gif: config/scenes/flyby.yaml's 48 frames (4 s at 12 fps; the
# camera orbits 120 degrees, dips toward the disk and closes in), for docs/scene.md.
#
#   bash docs/make_flyby.sh          # uses build/umbra-render and build/umbra-tonemap
#   UMBRA_RENDER=... UMBRA_TONEMAP=... bash docs/make_flyby.sh
#
# 240 x 136, 1 sample per pixel, beauty only; each frame tone-mapped (ACES 1.0 SDR video,
# --exposure -1, as docs/images/seed.gif), then assembled by ffmpeg at 12 frames per second with
# one palette for the whole clip, looping (oiiotool's GIF writer when ffmpeg is absent). The
# renderer does not use ffmpeg; only this script does. The EXRs and PNGs go to a temporary
# directory removed on exit. Measured on the 2-core AMD EPYC VM: 66 s of CPU, 3.5 min of wall
# time while the machine was shared; the GIF is 1.0 MB.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
render="${UMBRA_RENDER:-$root/build/umbra-render}"
tonemap="${UMBRA_TONEMAP:-$root/build/umbra-tonemap}"
out="$root/docs/flyby.gif"

for exe in "$render" "$tonemap"; do
  [ -x "$exe" ] || { echo "make_flyby.sh: $exe not found; build first (cmake -S . -B build && cmake --build build -j2)" >&2; exit 1; }
done

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

"$render" "$root/config/scenes/flyby.yaml" -o "$tmp/f.####.exr" --frames 0-47 --quiet \
  --set image.width=240 --set image.height=136 --set 'output.aovs=[]'
for f in "$tmp"/f.*.exr; do
  "$tonemap" "$f" -o "${f%.exr}.png" --exposure -1
done
if command -v ffmpeg > /dev/null; then
  ffmpeg -loglevel error -y -framerate 12 -i "$tmp/f.%04d.png" \
    -vf "split[a][b];[a]palettegen=max_colors=128:stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=4" \
    -loop 0 "$out"
elif command -v oiiotool > /dev/null; then
  oiiotool "$tmp"/f.*.png --siappendall --attrib:type=rational FramesPerSecond 12/1 -o "$out"
else
  echo "make_flyby.sh: neither ffmpeg nor oiiotool found; the PNG frames were in $tmp" >&2
  exit 1
fi
ls -l "$out"
