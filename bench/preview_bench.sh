#!/usr/bin/env bash
# preview_bench.sh UMBRA_PREVIEW SOURCE_DIR - the live preview's speed in headless chromium:
# ms per 1280x720 display frame and RK4 steps per pixel for the default scene and a Kerr one.
# SwiftShader rasterises on the CPU, so these figures are a floor, not what a GPU gives
# (docs/preview.md turns the steps per pixel into a GPU estimate).
set -eu
preview=$1 src=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for scene in default gargantua; do
  "$preview" "$src/config/scenes/$scene.yaml" -o "$T/$scene.html" --no-open > /dev/null
  out=$(timeout 600 "${UMBRA_CHROMIUM:-chromium}" --headless=new --no-sandbox \
    --use-angle=swiftshader --enable-unsafe-swiftshader --user-data-dir="$T/profile" \
    --disable-gpu-watchdog --dump-dom "file://$T/$scene.html#bench" 2> /dev/null)
  res=$(sed -n 's/.*<pre id="umbra-bench" class="data">\([^<]*\)<\/pre>.*/\1/p' <<< "$out")
  echo "$scene: ${res:-no result: see the umbra-errors element of the page}"
done
