#!/usr/bin/env bash
# umbra-render's command line: --help names every option, --opt=value works for every option
# that takes a value, a non-EXR or stdout output is refused with one line, --stats - prints the
# JSON on stdout, unknown keys get a "did you mean", and --stats has no tolerance for rk4 / seed.
source "$(dirname "$0")/lib_e2e.sh"
small_scene
cd "$T" || exit 1
R="$UMBRA_RENDER"
tiny=(--set image.width=8 --set image.height=6 --quiet)

"$R" --help > help.txt 2>&1 || fail "--help exits non-zero"
for o in -o --output --set --stats --threads --frames --cache-memory -q --quiet --keys --channels \
  --version -h --help; do
  grep -qE -- "^  (-[a-z], )?[-a-z]*$o( |,)" help.txt || grep -qE -- "^  $o " help.txt \
    || grep -qE -- ", $o " help.txt || fail "--help has no line for $o"
done
pass "--help gives each option a line"

# refused NAME PATTERN ARGS...: non-zero exit, one stderr line holding PATTERN, no file written
refused() {
  local name="$1" pat="$2"; shift 2
  rm -f small.exr
  if "$R" "$@" > out.txt 2> err.txt; then fail "$name: exit 0"; return; fi
  grep -qF -- "$pat" err.txt || { fail "$name: message lacks '$pat': $(cat err.txt)"; return; }
  [ "$(wc -l < err.txt)" = 1 ] || { fail "$name: not one line: $(cat err.txt)"; return; }
  ls -a | grep -qvE '^(\.|\.\.|small\.yaml|help\.txt|out\.txt|err\.txt|stats.*|ok.*|rk4.*|seed.*)$' \
    && { fail "$name: left a file: $(ls -a)"; return; }
  pass "$name: $(cat err.txt)"
}
refused "-o out.png" "umbra-tonemap" small.yaml -o out.png "${tiny[@]}"
refused "-o OUT.Png (any case)" "must end in .exr" small.yaml -o OUT.Png "${tiny[@]}"
refused "-o out.exr.tif" "must end in .exr" small.yaml -o out.exr.tif "${tiny[@]}"
refused "output.path without .exr" "output.path 'a.tiff'" small.yaml --set output.path=a.tiff "${tiny[@]}"
refused "-o -" "cannot go to stdout" small.yaml -o - "${tiny[@]}"
refused "--stats - with --frames" "--stats -" small.yaml --frames 1-2 --stats - "${tiny[@]}"
refused "--threads= empty" "--threads: '' is not allowed" small.yaml --threads= "${tiny[@]}"
refused "did you mean a key" "did you mean 'camera.fov'?" small.yaml --set camera.fvo=40 "${tiny[@]}"
refused "did you mean a section" "did you mean 'camera'?" small.yaml --set camra.fov=40 "${tiny[@]}"
refused "no guess when nothing is near" "known keys in camera" small.yaml --set camera.zoom=2 "${tiny[@]}"
grep -q "did you mean" err.txt && fail "a far-off key got a suggestion: $(cat err.txt)"
[ -e ./- ] && fail "a file named - was created"

# --opt=value for every option that takes a value: the same output as --opt value
"$R" small.yaml --output=ok.exr --set=image.width=8 --set=image.height=6 --threads=1 \
  --stats=ok.json --cache-memory=0 --quiet && [ -s ok.exr ] && [ -s ok.json ] \
  && pass "--output= --set= --threads= --stats= --cache-memory= accepted" || fail "--opt=value refused"
grep -q '"threads": 1' ok.json && pass "--threads=1 took effect" || fail "--threads=1 ignored"
"$R" small.yaml --output=ok.#.exr --frames=1 "${tiny[@]}" && [ -s ok.1.exr ] \
  && pass "--frames= accepted" || fail "--frames= refused"

# --stats -: the JSON on stdout, nothing else there, no file named -
"$R" small.yaml -o ok2.exr --stats - "${tiny[@]}" > stats-stdout.json 2> err.txt \
  && [ -s ok2.exr ] && [ ! -e ./- ] && python3 -c "import json,sys; json.load(open(sys.argv[1]))" \
  stats-stdout.json && pass "--stats - writes valid JSON to stdout" || fail "--stats -: $(cat err.txt)"

# tolerance only for the integrators that have one
for m in rk4 seed; do
  "$R" small.yaml -o $m.exr --stats $m.json --set integrator.method=$m "${tiny[@]}" \
    || fail "$m render"
  grep -q '"tolerance"' $m.json && fail "$m stats print a tolerance" || pass "$m stats: no tolerance"
done
grep -q '"tolerance"' ok.json && pass "the default method's stats keep the tolerance" \
  || fail "default stats lost the tolerance"
finish
