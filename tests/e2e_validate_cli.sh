#!/usr/bin/env bash
# umbra-validate's command line: -h/--help exits 0 with one line per option, --version names
# the build like umbra-render's, a usage error exits 2 with one line, and a run without --out
# writes out/validation/ under the working directory, never the committed validation/results.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_VALIDATE:?}"
V="$UMBRA_VALIDATE"
for h in -h --help; do
  "$V" "$h" > "$T/help.txt" 2>&1 || fail "$h exits $?"
done
missing=""
for opt in --quick --rays --kerr-rays --seed --out --no-scene --no-kerr --repeat --help --version; do
  grep -Eq "^  (-h, )?$opt( |$)" "$T/help.txt" || missing="$missing $opt"
done
[ -z "$missing" ] && pass "--help: a line per option" || fail "--help lacks a line for:$missing"
grep -q "default out/validation" "$T/help.txt" || fail "--help does not name the default --out"
v=$("$V" --version) && r=$("$UMBRA_RENDER" --version) \
  && [ "${v#umbra-validate }" = "${r#umbra-render }" ] && [ "$v" != "${v#umbra-validate 0.}" ] \
  && pass "--version: $v" || fail "--version: '$v' against umbra-render's '$r'"
for args in "--bogus" "--rays 0" "--rays 12x" "--repeat 5000" "--out" "stray"; do
  # shellcheck disable=SC2086
  "$V" $args > "$T/u.out" 2> "$T/u.err"; rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l < "$T/u.err")" = 1 ] && [ ! -s "$T/u.out" ] \
    || fail "umbra-validate $args: exit $rc, stderr: $(cat "$T/u.err")"
done
pass "usage errors: exit 2, one line"
mkdir -p "$T/cwd"
(cd "$T/cwd" && "$V" --quick --no-scene --no-kerr > run.log 2>&1) || fail "--quick: $(tail -3 "$T/cwd/run.log")"
[ -s "$T/cwd/out/validation/work-precision.csv" ] && [ -s "$T/cwd/out/validation/work-precision.md" ] \
  && [ ! -e "$T/cwd/validation" ] && pass "default output: out/validation/" \
  || fail "default output: $(cd "$T/cwd" && find . -type f | head)"
finish
