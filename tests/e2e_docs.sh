#!/usr/bin/env bash
# The docs cover every scene key and every channel the program knows: docs/aovs.md holds the
# channel table (umbra-render --channels, from src/aov/aov_table.h) verbatim, and
# docs/tonemap.md gives each channel its false-colour default.
source "$(dirname "$0")/lib_e2e.sh"
for key in $("$UMBRA_RENDER" --keys | sed -n 's/^| `\([a-z_.]*\)` |.*/\1/p'); do
  grep -q "$key" "$UMBRA_SOURCE_DIR/docs/scene.md" || fail "docs/scene.md lacks $key"
done
n=$("$UMBRA_RENDER" --keys | grep -c '^| `')
[ "$n" -gt 20 ] && pass "$n scene keys documented" || fail "only $n keys listed"
channels=$("$UMBRA_RENDER" --channels | sed -n 's/^| `\([A-Za-z_.]*\)` |.*/\1/p')
nch=$(echo "$channels" | wc -w)
[ "$nch" -gt 10 ] || fail "only $nch channels listed"
for ch in $channels; do
  grep -q "$ch" "$UMBRA_SOURCE_DIR/docs/aovs.md" || fail "docs/aovs.md lacks $ch"
  [ "$ch" = A ] && continue
  grep -q "^| .*\`$ch\`.* |" <(sed -n '/^| channel | colormap |/,/^$/p' "$UMBRA_SOURCE_DIR/docs/tonemap.md") \
    || fail "docs/tonemap.md's defaults per channel lack $ch"
done
block=$(sed -n '/BEGIN umbra-render --channels/,/END umbra-render --channels/p' \
  "$UMBRA_SOURCE_DIR/docs/aovs.md" | sed '1d;$d')
[ "$block" = "$("$UMBRA_RENDER" --channels)" ] \
  || fail "docs/aovs.md's channel block differs from umbra-render --channels"
pass "$nch channels documented (aovs.md verbatim, tonemap.md styles)"
for f in scene camera aovs physics index safety; do
  [ -s "$UMBRA_SOURCE_DIR/docs/$f.md" ] || fail "docs/$f.md missing"
done
finish
