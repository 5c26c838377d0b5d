#!/usr/bin/env bash
# Every kind of bad input is refused with one clear line and a non-zero exit, writing nothing.
source "$(dirname "$0")/lib_e2e.sh"
small_scene
out="$T/small.exr"

# expect_refusal NAME PATTERN... -- ARGS: exits non-zero, stderr matches every pattern, no EXR.
expect_refusal() {
  local name="$1"; shift
  local pats=()
  while [ "$1" != "--" ]; do pats+=("$1"); shift; done
  shift
  rm -f "$out"
  if "$UMBRA_RENDER" "$@" > "$T/stdout" 2> "$T/stderr"; then
    fail "$name: exit 0"; return
  fi
  local msg; msg=$(cat "$T/stderr")
  for p in "${pats[@]}"; do
    grep -qF -- "$p" "$T/stderr" || { fail "$name: message lacks '$p': $msg"; return; }
  done
  [ "$(wc -l < "$T/stderr")" -le 2 ] || { fail "$name: more than one line: $msg"; return; }
  [ -e "$out" ] && { fail "$name: wrote $out"; return; }
  ls -a "$T" | grep -q '\.tmp' && { fail "$name: temp file left"; return; }
  pass "$name: $msg"
}

scene_with() { # scene_with FILE LINE... : a scene file with the given lines
  local f="$T/$1"; shift
  printf '%s\n' "$@" > "$f"; echo "output: {path: $out}" >> "$f"
}

scene_with syntax.yaml "camera:" "  distance: [1, 2" 
expect_refusal "malformed YAML" "syntax.yaml:" "YAML" -- "$T/syntax.yaml"
scene_with unknown.yaml "camera:" "  distance: 30" "  zoom: 2"
expect_refusal "unknown key in file" "unknown.yaml:3" "camera.zoom" -- "$T/unknown.yaml"
expect_refusal "unknown key in --set" "camera.zoom" "--set" -- "$T/small.yaml" --set camera.zoom=2
scene_with type.yaml "camera:" "  inclination: steep"
expect_refusal "wrong type" "type.yaml:2" "camera.inclination" "steep" -- "$T/type.yaml"
scene_with int.yaml "image:" "  width: 12.5"
expect_refusal "non-integer width" "int.yaml:2" "image.width" "12.5" -- "$T/int.yaml"
expect_refusal "spin out of range" "spacetime.spin" "1.5" -- "$T/small.yaml" --set spacetime.spin=1.5
scene_with inside.yaml "camera:" "  distance: 1.5"
expect_refusal "camera inside the horizon" "inside.yaml:2" "camera.distance" "1.5" -- "$T/inside.yaml"
expect_refusal "zero width" "image.width" "0" -- "$T/small.yaml" --set image.width=0
expect_refusal "negative height" "image.height" "-3" -- "$T/small.yaml" --set image.height=-3
expect_refusal "zero fov" "camera.fov" -- "$T/small.yaml" --set camera.fov=0
scene_with edges.yaml "disk:" "  inner: 30" "  outer: 20"
expect_refusal "inner beyond outer" "edges.yaml:" "disk.outer" "disk.inner" -- "$T/edges.yaml"
expect_refusal "NaN" "camera.inclination" "nan" -- "$T/small.yaml" --set camera.inclination=.nan
expect_refusal "unknown AOV" "output.aovs" "bogus" -- "$T/small.yaml" --set 'output.aovs=[rmin,bogus]'
expect_refusal "unknown method" "integrator.method" -- "$T/small.yaml" --set integrator.method=euler
expect_refusal "soft disk with the closed form" "integrator.method" "analytic" "dopri5 or rk4" -- "$T/small.yaml" --set disk.thickness=0.1 --set integrator.method=analytic
expect_refusal "negative thickness" "disk.thickness" "disk.outer to 100 M" -- "$T/small.yaml" --set disk.thickness=-1
expect_refusal "zero opacity" "disk.opacity" "> 0" -- "$T/small.yaml" --set disk.opacity=0
expect_refusal "missing scene file" "nonexistent.yaml" -- "$T/nonexistent.yaml"
expect_refusal "unwritable output directory" "no/such/dir" "cannot write" -- "$T/small.yaml" -o "$T/no/such/dir/x.exr"
expect_refusal "bad --threads" "--threads" -- "$T/small.yaml" --threads zero
expect_refusal "malformed --set" "--set" -- "$T/small.yaml" --set camera.distance

# terminal escape sequences in the scene's text are shown escaped, never sent to the terminal
scene_with esc.yaml "camera:" '  model: "\e]0;PWNED\a"'
expect_refusal "escape sequence in a value" "esc.yaml:2" 'camera.model: '"'"'\x1b]0;PWNED\x07'"'"'' -- "$T/esc.yaml"
grep -q $'[\x01-\x09\x0b-\x1f\x7f]' "$T/stderr" && fail "escape sequence in a value: raw control byte in the message"
expect_refusal "escape sequence in --set" 'unknown key '"'"'camera.\x1b[2Jfov'"'"'' -- "$T/small.yaml" --set $'camera.\e[2Jfov=1'
grep -q $'[\x01-\x09\x0b-\x1f\x7f]' "$T/stderr" && fail "escape sequence in --set: raw control byte in the message"

# a killed render leaves nothing under the final name
"$UMBRA_RENDER" "$T/small.yaml" --set image.width=2000 --set image.height=2000 --quiet &
pid=$!
sleep 1; kill -TERM $pid 2>/dev/null; wait $pid 2>/dev/null
[ -e "$out" ] && fail "killed render left $out" || pass "killed render leaves no file"
ls -a "$T" | grep -q '\.tmp' && fail "killed render left a temp file" || pass "no temp file after kill"
finish
