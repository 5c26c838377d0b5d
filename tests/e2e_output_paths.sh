#!/usr/bin/env bash
# What an output path may be (src/io/outfile.h), for umbra-render and umbra-plate: a device, a
# FIFO, a symbolic link, a path ending in '/', a directory that takes no new file, an input of
# the run or another output are refused with one line before any rendering; a link among the
# directories above is followed; the stats temporary follows no planted link; a run publishes
# all its outputs or none.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_PLATE:?}"
small_scene
S="$T/small.yaml"

# refused: rc 1, exactly one line on stderr, the expected words, no render done (no summary)
refused() { # refused WHAT EXPECTED-TEXT COMMAND...
  local what=$1 want=$2; shift 2
  "$@" > "$T/out" 2> "$T/err"
  local rc=$? lines
  lines=$(wc -l < "$T/err")
  if [ $rc -eq 1 ] && [ "$lines" -eq 1 ] && grep -qF -- "$want" "$T/err" && ! grep -q "rays in" "$T/err"; then
    pass "$what refused: $(cat "$T/err")"
  else
    fail "$what: rc $rc, stderr: $(cat "$T/err")"
  fi
}

# A device node: first a private copy of /dev/null (as root: a broken build replaces that one,
# not the system's), then /dev/null itself only once the copy survived.
dev=/dev/null
if mknod "$T/null" c 1 3 2> /dev/null; then
  dev="$T/null"
  refused "-o DEVICE" "null: cannot write: it is a character device" "$UMBRA_RENDER" "$S" -o "$dev"
  [ -c "$dev" ] && pass "the device node is still a character device" || fail "device replaced: $(ls -l "$dev")"
  [ -c "$dev" ] && dev=/dev/null
fi
if [ "$dev" = /dev/null ]; then
  refused "-o /dev/null" "/dev/null: cannot write: it is a character device" "$UMBRA_RENDER" "$S" -o /dev/null
  [ -c /dev/null ] && pass "/dev/null is still a character device" || fail "/dev/null was replaced: $(ls -l /dev/null)"
  refused "--stats /dev/null" "it is a character device" "$UMBRA_RENDER" "$S" -o "$T/a.exr" --stats /dev/null
  [ -c /dev/null ] && [ ! -e "$T/a.exr" ] && pass "/dev/null kept, no EXR published" || fail "/dev/null or a.exr"
fi

mkfifo "$T/fifo"
refused "-o FIFO" "it is a FIFO" "$UMBRA_RENDER" "$S" -o "$T/fifo"
[ -p "$T/fifo" ] && pass "the FIFO is still a FIFO" || fail "FIFO replaced"

# a symbolic link is refused (renaming over it would replace the link, not its target)
echo precious > "$T/target.exr"
ln -s target.exr "$T/link.exr"
refused "-o symlink" "link.exr: cannot write: it is a symbolic link (to 'target.exr')" "$UMBRA_RENDER" "$S" -o "$T/link.exr"
[ -L "$T/link.exr" ] && [ "$(cat "$T/target.exr")" = precious ] && pass "link and target untouched" \
  || fail "link or target changed"
ln -s /dev/null "$T/null.exr"
refused "-o symlink to /dev/null" "symbolic link (to '/dev/null')" "$UMBRA_RENDER" "$S" -o "$T/null.exr"
[ -c /dev/null ] || fail "/dev/null replaced through a link"

# a symbolic link among the directories above the file is followed as usual
mkdir "$T/real"
ln -s real "$T/linkdir"
"$UMBRA_RENDER" "$S" -o "$T/linkdir/x.exr" --stats "$T/linkdir/x.json" --quiet 2> "$T/err" \
  && [ -f "$T/real/x.exr" ] && [ -f "$T/real/x.json" ] && [ -L "$T/linkdir" ] \
  && pass "symlinked directory above the output works" || fail "symlinked directory: $(cat "$T/err")"

# refused before rendering: a directory that takes no file, a path ending in '/', a missing one.
# The scene is made to take minutes; a refusal after rendering would meet the 60 s timeout
# (rc 124), one before it comes at once, whatever the machine's speed.
slow=(timeout 60 "$UMBRA_RENDER" "$S" --set image.width=1920 --set image.height=1080
      --set image.samples=16)
refused "-o /proc/x.exr" "/proc/x.exr: cannot write: directory '/proc' does not accept new files" "${slow[@]}" -o /proc/x.exr
mkdir "$T/dir"
refused "-o dir/x.exr/" "x.exr/: cannot write: the path ends in '/'" "${slow[@]}" -o "$T/dir/x.exr/"
refused "-o missing/x.exr" "directory '$T/missing'" "${slow[@]}" -o "$T/missing/x.exr"
refused "-o DIRECTORY" "it is a directory" "${slow[@]}" -o "$T/dir"
refused "--stats dir/x.json/" "the path ends in '/'" "${slow[@]}" -o "$T/b.exr" --stats "$T/dir/x.json/"
[ -z "$(ls -A "$T/dir")" ] && [ ! -e "$T/b.exr" ] && pass "nothing written for the refusals" || fail "dir: $(ls -A "$T/dir")"

# outputs that are each other or an input
refused "--stats o.exr -o o.exr" "o.exr: cannot write: it is also the output" "$UMBRA_RENDER" "$S" --stats "$T/o.exr" -o "$T/o.exr"
refused "--stats ./o.exr -o o.exr" "it is also the output" "$UMBRA_RENDER" "$S" --stats "$T/./o.exr" -o "$T/o.exr"
[ ! -e "$T/o.exr" ] && pass "no o.exr" || fail "o.exr written"
cp "$S" "$T/keep.yaml"
refused "-o SCENE" "small.yaml: cannot write: it is the input" "$UMBRA_RENDER" "$S" -o "$T/small.yaml"
refused "-o SCENE (other name)" "it is the input" "$UMBRA_RENDER" "$S" -o "$T/real/../small.yaml"
refused "--stats SCENE" "it is the input" "$UMBRA_RENDER" "$S" -o "$T/c.exr" --stats "$T/small.yaml"
cmp -s "$S" "$T/keep.yaml" && pass "scene file unchanged" || fail "scene file changed"
refused "--frames with -o = --stats" "it is also the output" "$UMBRA_RENDER" "$S" --frames 1-2 -o "$T/f.exr" --stats "$T/f.exr"
refused "--frames, one frame's path a directory" "f.0002.exr: cannot write: it is a directory" \
  bash -c "mkdir '$T/f.0002.exr' && exec '$UMBRA_RENDER' '$S' --frames 1-3 -o '$T/f.exr'"
[ ! -e "$T/f.0001.exr" ] && pass "no frame rendered before the refusal" || fail "frame 1 was rendered"

# -o = the sky map being read
"$UMBRA_RENDER" "$S" -o "$T/world.exr" --set image.width=64 --set image.height=32 --quiet 2> "$T/err" \
  || fail "world map render: $(cat "$T/err")"
cp "$T/world.exr" "$T/world.keep"
refused "-o SKY MAP" "world.exr: cannot write: it is the input" "$UMBRA_RENDER" "$S" \
  --set sky.model=map --set "sky.map=$T/world.exr" -o "$T/world.exr"
cmp -s "$T/world.exr" "$T/world.keep" && pass "sky map unchanged" || fail "sky map changed"

# umbra-plate: the same checks before it reads the map
dev=/dev/null
[ -c "$T/null" ] && dev="$T/null"
refused "plate -o DEVICE" "null: cannot write: it is a character device" "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$dev"
[ -c "$dev" ] && pass "umbra-plate kept the device" || fail "$dev replaced by umbra-plate"
refused "plate -o WORLD" "world.exr: cannot write: it is the input" "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/world.exr"
"$UMBRA_RENDER" "$S" -o "$T/render.exr" --quiet 2> "$T/err" || fail "render: $(cat "$T/err")"
refused "plate -o RENDER (--for)" "render.exr: cannot write: it is the input" "$UMBRA_PLATE" "$T/world.exr" --for "$T/render.exr" -o "$T/render.exr"
refused "plate -o symlink" "it is a symbolic link" "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/link.exr"
refused "plate -o /proc/p.exr" "does not accept new files" "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o /proc/p.exr
cmp -s "$T/world.exr" "$T/world.keep" && [ "$(cat "$T/target.exr")" = precious ] && pass "plate inputs unchanged" \
  || fail "plate changed an input"
"$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/linkdir/plate.exr" 2> "$T/err" && [ -f "$T/real/plate.exr" ] \
  && pass "plate through a symlinked directory" || fail "plate: $(cat "$T/err")"

# the stats temporary follows no planted link: neither at the old name FILE.tmp.<pid> nor at
# the names the new scheme would pick next (pid of the exec'd shell, numbers 0..9)
echo precious > "$T/victim"
bash -c "ln -s '$T/victim' '$T/st.json.tmp.'\$\$;
         for n in 0 1 2 3 4 5 6 7 8 9; do ln -s '$T/victim' '$T/.st.json.tmp.'\$\$.\$n;
           ln -s '$T/victim' '$T/.st.exr.tmp.'\$\$.\$n; done
         exec '$UMBRA_RENDER' '$S' -o '$T/st.exr' --stats '$T/st.json' --quiet" 2> "$T/err" \
  && pass "render with planted links exits 0" || fail "render with planted links: $(cat "$T/err")"
[ "$(cat "$T/victim")" = precious ] && pass "planted link's target unchanged" || fail "victim overwritten: $(head -c 80 "$T/victim")"
links=$(find "$T" -maxdepth 1 -name '*.tmp.*' -type l | wc -l)
[ "$links" -eq 21 ] && pass "all 21 planted links left as they were" || fail "$links planted links left (want 21)"
grep -q '"rays":' "$T/st.json" && [ ! -L "$T/st.json" ] && pass "stats published as a regular file" || fail "stats: $(ls -l "$T/st.json")"
find "$T" -maxdepth 1 -name '*.tmp.*' -type l -delete

ls -A "$T" | grep -q '\.tmp\.' && fail "temporaries left: $(ls -A "$T" | grep '\.tmp\.')" || pass "no temporary left"
finish
