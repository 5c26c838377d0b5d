#!/usr/bin/env bash
# preview_test.sh - the live preview's checks (label preview; docs/preview.md), one mode per test:
#   physics NAME SCENE [--set k=v ...]  umbra-render and umbra-preview --snapshot of one scene at
#                                       96x54, one ray per pixel: preview_compare's requirements
#   stars NAME SCENE [--set k=v ...]    the same with the starfield (sky.exposure 40): the disk
#                                       checks, then preview_compare --stars (the sky's flux and
#                                       the bright stars' places and fluxes)
#   look                                the baked look vs umbra-tonemap's PNG (2 code values)
#   watchdog                            watchdog.js against a fake clock (watchdog_test.html)
#   page                                the interactive page (#selftest, with the starfield): no
#                                       console error, the WebGL context lost and restored,
#                                       "Export scene" gives a scene umbra-render renders to the
#                                       preview's picture
#   nobrowser                           without chromium, --snapshot fails with one clear line
# Headless chromium (SwiftShader's WebGL2) is required: without it these tests fail, they are
# not skipped (tools/install-deps.sh installs it).
set -u
: "${UMBRA_PREVIEW:?}" "${UMBRA_RENDER:?}" "${UMBRA_TONEMAP:?}" "${PREVIEW_COMPARE:?}"
: "${UMBRA_SOURCE_DIR:?}" "${UMBRA_TMP:?}"
mode=$1
shift
T="$UMBRA_TMP/preview-$mode${1:+-$1}"
rm -rf "$T" && mkdir -p "$T"
SMALL=(--set image.width=96 --set image.height=54 --set image.samples=1)
CHROMIUM=${UMBRA_CHROMIUM:-chromium}

die() { echo "FAIL: $*"; exit 1; }

need_browser() {
  command -v "$CHROMIUM" > /dev/null ||
    die "no $CHROMIUM on PATH: the preview tests need headless chromium (tools/install-deps.sh)"
}

# dom URL: the page's DOM after its scripts ran (virtual time lets timers and frames run)
dom() {
  timeout 120 "$CHROMIUM" --headless=new --no-sandbox --use-angle=swiftshader \
    --enable-unsafe-swiftshader --user-data-dir="$T/profile" --no-first-run \
    --disable-background-networking --disable-component-update --window-size=480,270 \
    --virtual-time-budget=20000 --dump-dom "$1" 2> "$T/chromium.log"
}

# element ID: the text of <pre id="ID"> in the DOM on stdin
element() {
  perl -0ne 'print $1 if /<pre id="'"$1"'"[^>]*>(.*?)<\/pre>/s'
}

# both NAME SCENE ARGS...: the renderer's and the preview's EXR of one scene
both() {
  local name=$1 scene=$2
  shift 2
  "$UMBRA_RENDER" "$scene" -o "$T/$name.render.exr" "${SMALL[@]}" "$@" --quiet ||
    die "umbra-render $name"
  "$UMBRA_PREVIEW" "$scene" "${SMALL[@]}" "$@" --snapshot "$T/$name.preview.exr" --quiet ||
    die "umbra-preview --snapshot $name"
}

case $mode in
physics)
  name=$1 scene=$2
  shift 2
  need_browser
  both "$name" "$UMBRA_SOURCE_DIR/config/scenes/$scene" "$@"
  "$PREVIEW_COMPARE" "$T/$name.render.exr" "$T/$name.preview.exr" || die "$name differs"
  ;;
stars)
  name=$1 scene=$2
  shift 2
  need_browser
  both "$name" "$UMBRA_SOURCE_DIR/config/scenes/$scene" --set sky.model=starfield \
    --set sky.exposure=40 "$@"
  "$PREVIEW_COMPARE" "$T/$name.render.exr" "$T/$name.preview.exr" || die "$name differs"
  "$PREVIEW_COMPARE" --stars "$T/$name.render.exr" "$T/$name.preview.exr" ||
    die "the stars of $name differ"
  ;;
look)
  need_browser
  # two scenes at their auto exposure: 8000 K seen from 75 degrees, and Gargantua's 20000 K
  # disk, whose beamed side runs into the tone curve's shoulder
  for scene in default gargantua; do
    "$UMBRA_PREVIEW" "$UMBRA_SOURCE_DIR/config/scenes/$scene.yaml" "${SMALL[@]}" \
      --snapshot "$T/$scene.exr" --quiet || die "snapshot"
    "$UMBRA_TONEMAP" "$T/$scene.exr" -o "$T/$scene.png" > /dev/null || die "umbra-tonemap"
    oiiotool "$T/$scene.png" -d float -o "$T/$scene.png.exr" || die "oiiotool"
    "$PREVIEW_COMPARE" --look "$T/$scene.exr" "$T/$scene.png.exr" || die "the look of $scene"
  done
  ;;
watchdog)
  need_browser
  out=$(dom "file://$UMBRA_SOURCE_DIR/tests/preview/watchdog_test.html")
  res=$(element result <<< "$out")
  echo "$res"
  [[ $res == PASS* ]] || die "watchdog"
  ;;
page)
  need_browser
  "$UMBRA_PREVIEW" "$UMBRA_SOURCE_DIR/config/scenes/default.yaml" "${SMALL[@]}" \
    --set sky.model=starfield --set sky.exposure=40 -o "$T/page.html" --no-open > /dev/null ||
    die "umbra-preview"
  out=$(dom "file://$T/page.html#selftest")
  errs=$(element umbra-errors <<< "$out")
  [ -z "${errs//[$'\n ']/}" ] || die "the page reported: $errs"
  self=$(element umbra-selftest <<< "$out")
  head -1 <<< "$self"
  [[ $self == *"restored=1"* && $self == *"lost=false"* ]] || die "context not restored"
  [[ $self =~ after_restore=([0-9]+) ]] && ((BASH_REMATCH[1] >= 1)) ||
    die "no frame after the context came back"
  tail -n +2 <<< "$self" | sed 's/&quot;/"/g; s/&amp;/\&/g' > "$T/exported.yaml"
  for kv in "spin: 0.5" "distance: 30" "inclination: 60" "temperature: 10000"; do
    grep -q "^  $kv\$" "$T/exported.yaml" || die "the exported scene lacks '$kv'"
  done
  # the exported scene renders to the picture the preview shows
  both exported "$T/exported.yaml"
  "$PREVIEW_COMPARE" "$T/exported.render.exr" "$T/exported.preview.exr" ||
    die "the exported scene renders differently"
  ;;
nobrowser)
  msg=$(UMBRA_CHROMIUM=/nonexistent/chromium "$UMBRA_PREVIEW" \
    "$UMBRA_SOURCE_DIR/config/scenes/default.yaml" "${SMALL[@]}" --snapshot "$T/x.exr" 2>&1)
  rc=$?
  echo "$msg"
  ((rc != 0)) || die "exit status 0 without a browser"
  [ "$(wc -l <<< "$msg")" -eq 1 ] || die "more than one line"
  [[ $msg == *chromium* ]] || die "the message does not name chromium"
  [ ! -e "$T/x.exr" ] || die "an output was written"
  ;;
*)
  die "unknown mode $mode"
  ;;
esac
echo "ok: preview $mode $*"
