#!/usr/bin/env bash
# make_contact_sheet.sh - regenerates docs/images/contact-sheet.png (docs/tonemap.md): the
# default scene at 480 x 270 through umbra-tonemap --contact-sheet, from a fresh build of a
# clean copy of HEAD, so that the version in the sheet's title names a commit (no "-dirty").
#
#   bash docs/make_contact_sheet.sh
#
# Refuses to run when tracked files differ from HEAD (the picture itself excepted): the copy
# would not have those changes. Clones HEAD and builds umbra-render and umbra-tonemap in a
# temporary directory (a few minutes on 2 cores), removed on exit; the source tree's build/ is
# not touched and edits made meanwhile do not reach the picture.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/docs/images/contact-sheet.png"
cd "$root"
dirty=$(git status --porcelain --untracked-files=no | grep -v ' docs/images/contact-sheet.png$' || true)
if [ -n "$dirty" ]; then
  echo "make_contact_sheet.sh: the tree has uncommitted changes; commit them first:" >&2
  echo "$dirty" >&2
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
head=$(git rev-parse HEAD)
git clone -q --no-checkout "$root" "$tmp/src" && git -C "$tmp/src" checkout -q --detach "$head"
cmake -S "$tmp/src" -B "$tmp/build" -DUMBRA_FUZZ=OFF -DCMAKE_BUILD_TYPE=Release > "$tmp/cmake.log" \
  || { cat "$tmp/cmake.log" >&2; exit 1; }
cmake --build "$tmp/build" -j2 --target umbra-render umbra-tonemap > "$tmp/build.log" \
  || { tail -20 "$tmp/build.log" >&2; exit 1; }

"$tmp/build/umbra-render" "$tmp/src/config/scenes/default.yaml" --set image.width=480 \
  --set image.height=270 -o "$tmp/default-480.exr" --quiet
# The exposure is umbra-tonemap's default, as for the quick start's first picture.
"$tmp/build/umbra-tonemap" "$tmp/default-480.exr" --config "$tmp/src/ocio/config.ocio" --contact-sheet \
  -o "$out"
echo "wrote $out (umbra $(git -C "$tmp/src" describe --always --dirty))"
