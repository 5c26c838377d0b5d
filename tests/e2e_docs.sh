#!/usr/bin/env bash
# The docs cover every scene key and every channel the program knows: docs/aovs.md holds the
# channel table (umbra-render --channels, from src/aov/aov_table.h) verbatim and names every
# data channel in its compositor layer list; docs/tonemap.md gives each channel its
# false-colour default; README.md's channel list names every data channel. Names are matched
# as whole words of fixed text (a key's dots are not regular-expression wildcards, and
# disk.inner does not count as disk.inner_edge).
source "$(dirname "$0")/lib_e2e.sh"
has_word() { grep -qwF -- "$1" "$2"; } # has_word TEXT FILE

for key in $("$UMBRA_RENDER" --keys | sed -n 's/^| `\([a-z_.]*\)` |.*/\1/p'); do
  has_word "$key" "$UMBRA_SOURCE_DIR/docs/scene.md" || fail "docs/scene.md lacks $key"
done
n=$("$UMBRA_RENDER" --keys | grep -c '^| `')
[ "$n" -gt 20 ] && pass "$n scene keys documented" || fail "only $n keys listed"

before=$fails
channels=$("$UMBRA_RENDER" --channels | sed -n 's/^| `\([A-Za-z_.]*\)` |.*/\1/p')
nch=$(echo "$channels" | wc -w)
[ "$nch" -gt 10 ] || fail "only $nch channels listed"
# --channels expands the table: every row of src/aov/aov_table.h is in it
table=$(sed -n 's/^ *X([A-Z_]*, [a-z_]*, "\([A-Za-z_.]*\)".*/\1/p' "$UMBRA_SOURCE_DIR/src/aov/aov_table.h")
[ "$(echo "$table" | wc -w)" -gt 5 ] || fail "no channel rows read from src/aov/aov_table.h"
for ch in $table; do
  grep -qxF "$ch" <<< "$channels" || fail "umbra-render --channels lacks $ch of aov_table.h"
done
data=$(grep -vxE 'R|G|B|A' <<< "$channels")

for ch in $channels; do
  has_word "$ch" "$UMBRA_SOURCE_DIR/docs/aovs.md" || fail "docs/aovs.md lacks $ch"
done
for ch in $data; do
  grep -q "^| .*\`$(sed 's/\./\\./g' <<< "$ch")\`.* |" \
    <(sed -n '/^| channel | colormap |/,/^$/p' "$UMBRA_SOURCE_DIR/docs/tonemap.md") \
    || fail "docs/tonemap.md's defaults per channel lack $ch"
done
block=$(sed -n '/BEGIN umbra-render --channels/,/END umbra-render --channels/p' \
  "$UMBRA_SOURCE_DIR/docs/aovs.md" | sed '1d;$d')
[ "$block" = "$("$UMBRA_RENDER" --channels)" ] \
  || fail "docs/aovs.md's channel block differs from umbra-render --channels"

# aovs.md's compositor section: each layer.name under **`layer`** (`name, name, ...`)
nuke=$(sed -n '/^## In a compositor/,/^## /p' "$UMBRA_SOURCE_DIR/docs/aovs.md" | tr '\n' ' ')
for ch in $data; do
  layer=${ch%%.*} name=${ch#*.}
  list=$(sed -n "s/.*\*\*\`$layer\`\*\* (\`\([^\`]*\)\`.*/\1/p" <<< "$nuke")
  tr -d ' ' <<< "$list" | tr ',' '\n' | grep -qxF "$name" \
    || fail "docs/aovs.md's compositor layers lack $ch (layer $layer lists: '$list')"
done

# README's "Data channels:" paragraph
readme=$(sed -n '/^Data channels:/,/^$/p' "$UMBRA_SOURCE_DIR/README.md" | tr '\n' ' ')
[ -n "$readme" ] || fail "README.md has no \"Data channels:\" paragraph"
for ch in $data; do
  grep -qF "\`$ch\`" <<< "$readme" || fail "README.md's channel list lacks $ch"
done
((fails == before)) && pass "$nch channels documented (aovs.md verbatim and its layers, tonemap.md styles, README)"

# A quoted error-estimate line names every channel the estimate reports (ERR = 1 in the table).
reported=$(sed -n 's/^ *X([A-Z_]*, [a-z_]*, "\([A-Za-z_.]*\)", "[^"]*", 1,.*/\1/p' \
  "$UMBRA_SOURCE_DIR/src/aov/aov_table.h")
[ "$(echo "$reported" | wc -w)" -gt 3 ] || fail "no error-reported channels read from aov_table.h"
before=$fails
for f in "$UMBRA_SOURCE_DIR"/README.md "$UMBRA_SOURCE_DIR"/docs/*.md; do
  while IFS=: read -r ln line; do
    for ch in $reported; do
      grep -qF " $ch max " <<< "$line" || fail "${f#"$UMBRA_SOURCE_DIR"/}:$ln: the quoted error estimate lacks $ch"
    done
  done < <(grep -n 'error estimate vs .* hit mismatches;' "$f")
done
((fails == before)) && pass "quoted error estimates name every reported channel"

# Commands in the docs' sh blocks run as pasted from the source tree: the programs are called
# by their build path, and a render of default.yaml changed by --set names its own output
# instead of silently replacing out/default.exr (the quick start's file).
before=$fails
for f in "$UMBRA_SOURCE_DIR"/README.md "$UMBRA_SOURCE_DIR"/docs/*.md; do
  while IFS= read -r bad; do
    [ -n "$bad" ] && fail "${f#"$UMBRA_SOURCE_DIR"/}: $bad"
  done < <(awk '/^```/ { if (inb) inb = 0; else { inb = 1; sh = ($0 ~ /^```(sh|bash)/) }; cmd = ""; next }
    inb && sh {
      line = $0; cont = sub(/\\$/, "", line); cmd = cmd line
      if (cont) next
      if (cmd ~ /(^|[;&|(] *|do +)(umbra-render|umbra-tonemap|umbra-plate|umbra-validate)( |$)/)
        print "line " NR ": call the program as build/...: " cmd
      if (cmd ~ /umbra-render +config\/scenes\/default\.yaml/ && cmd ~ /--set/ && cmd !~ / -o /)
        print "line " NR ": --set without -o overwrites out/default.exr: " cmd
      cmd = ""
    }' "$f")
done
((fails == before)) && pass "docs commands call build/umbra-* and name their outputs"

for f in scene camera aovs physics index safety; do
  [ -s "$UMBRA_SOURCE_DIR/docs/$f.md" ] || fail "docs/$f.md missing"
done
finish
