#!/usr/bin/env bash
# What a render may cost: memory is checked before anything is allocated, values double
# precision cannot honour are refused, and the error estimate's reference work is bounded
# (an estimate cut short says so in the EXR and the stats JSON).
source "$(dirname "$0")/lib_e2e.sh"
small_scene
out="$T/small.exr"

# refused NAME PATTERN... -- ARGS: exit non-zero within 10 s, one line matching every pattern,
# nothing written.
refused() {
  local name="$1"; shift
  local pats=()
  while [ "$1" != "--" ]; do pats+=("$1"); shift; done
  shift
  rm -f "$out"
  local t0=$SECONDS
  # AS_LIMIT (KiB): an address-space limit for this run, which the default memory limit reads
  ( if [ -n "${AS_LIMIT:-}" ]; then ulimit -v "$AS_LIMIT"; fi
    exec timeout 10 "$UMBRA_RENDER" "$@" ) > "$T/stdout" 2> "$T/stderr"
  local rc=$?
  local msg; msg=$(cat "$T/stderr")
  if [ $rc -eq 0 ] || [ $rc -ge 124 ]; then fail "$name: exit $rc after $((SECONDS - t0)) s: $msg"; return; fi
  for p in "${pats[@]}"; do
    grep -qF -- "$p" "$T/stderr" || { fail "$name: message lacks '$p': $msg"; return; }
  done
  [ "$(wc -l < "$T/stderr")" -eq 1 ] || { fail "$name: not one line: $msg"; return; }
  [ -e "$out" ] && { fail "$name: wrote $out"; return; }
  pass "$name: $msg"
}

# 64 GiB of address space, so that the check is the same on a machine with 240 GiB free (under
# sanitizers, which reserve terabytes, the same limit is given by UMBRA_MEMORY_LIMIT)
if ((sanitized)); then export UMBRA_MEMORY_LIMIT=64G; else AS_LIMIT=$((64 * 1024 * 1024)); fi
refused "65536 x 65536 image" "image.width x image.height = 65536 x 65536" "240 GiB" \
  "UMBRA_MEMORY_LIMIT" -- "$T/small.yaml" --set image.width=65536 --set image.height=65536 \
  --set image.samples=1
AS_LIMIT=
export UMBRA_MEMORY_LIMIT=1K
refused "small render under UMBRA_MEMORY_LIMIT=1K" "image.width x image.height = 48 x 27" \
  "more than the 1.0 KiB available" -- "$T/small.yaml"
unset UMBRA_MEMORY_LIMIT
refused "tolerance 1e-300" "integrator.tolerance: 1e-300 is out of range" "1e-15 to 0.1" -- \
  "$T/small.yaml" --set image.width=8 --set image.height=8 --set integrator.tolerance=1e-300
refused "thickness 1e-300" "disk.thickness: 1e-300 is out of range" "1e-12 x disk.outer" -- \
  "$T/small.yaml" --set image.width=8 --set image.height=8 --set disk.thickness=1e-300

# a normal render is unaffected
rm -f "$out"
if "$UMBRA_RENDER" "$T/small.yaml" --quiet --stats "$T/ok.json" 2> "$T/stderr" && [ -s "$out" ] &&
   grep -q '"status": "complete"' "$T/ok.json" && grep -q '"incomplete": 0' "$T/ok.json"; then
  pass "normal render: complete estimate"
else
  fail "normal render: $(cat "$T/stderr")"
fi

# the floors themselves render, quickly
for s in integrator.tolerance=1e-15 disk.thickness=2e-11; do
  if timeout 20 "$UMBRA_RENDER" "$T/small.yaml" --quiet --set image.width=8 --set image.height=8 \
       --set "$s" 2> "$T/stderr"; then pass "$s renders"; else fail "$s: $(cat "$T/stderr")"; fi
done

# reference rays over their step budget (16 x integrator.max_steps): reported, not compared
rm -f "$out"
if "$UMBRA_RENDER" "$T/small.yaml" --set image.width=8 --set image.height=8 \
     --set spacetime.spin=0.5 --set integrator.max_steps=10 --stats "$T/inc.json" \
     > "$T/stdout" 2> "$T/stderr"; then
  attr=$("$UMBRA_EXRCHECK" "$out" --attr umbra:errorEstimate)
  n=$(sed -n 's/.*"incomplete": \([0-9]*\).*/\1/p' "$T/inc.json")
  if [ -n "$n" ] && [ "$n" -gt 0 ] && grep -q '"status": "estimate incomplete"' "$T/inc.json" &&
     grep -qF "estimate incomplete: $n reference rays over their step budget" <<< "$attr" &&
     grep -qF "estimate incomplete: $n reference rays" "$T/stderr"; then
    pass "incomplete estimate reported ($n rays): $attr"
  else
    fail "incomplete estimate not reported: json n=$n attr=$attr stderr=$(cat "$T/stderr")"
  fi
else
  fail "max_steps=10 render failed: $(cat "$T/stderr")"
fi
finish
