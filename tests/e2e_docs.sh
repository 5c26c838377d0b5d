#!/usr/bin/env bash
# The docs cover every scene key and every channel the program knows.
source "$(dirname "$0")/lib_e2e.sh"
for key in $("$UMBRA_RENDER" --keys | sed -n 's/^| `\([a-z_.]*\)` |.*/\1/p'); do
  grep -q "$key" "$UMBRA_SOURCE_DIR/docs/scene.md" || fail "docs/scene.md lacks $key"
done
n=$("$UMBRA_RENDER" --keys | grep -c '^| `')
[ "$n" -gt 20 ] && pass "$n scene keys documented" || fail "only $n keys listed"
for ch in $("$UMBRA_RENDER" --channels | sed -n 's/^| `\([A-Za-z_.]*\)` |.*/\1/p'); do
  grep -q "$ch" "$UMBRA_SOURCE_DIR/docs/aovs.md" || fail "docs/aovs.md lacks $ch"
done
pass "channels documented"
for f in scene camera aovs physics index safety; do
  [ -s "$UMBRA_SOURCE_DIR/docs/$f.md" ] || fail "docs/$f.md missing"
done
finish
