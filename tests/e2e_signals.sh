#!/usr/bin/env bash
# SIGINT, SIGTERM and SIGHUP end umbra-render and umbra-plate with status 128 + N and leave no
# temporary, whether they arrive while rendering or while a temporary is being written (a
# preloaded library raises the signal at the first write to a temporary); a SIGHUP that the
# parent ignores (nohup) stays ignored and the run completes.
source "$(dirname "$0")/lib_e2e.sh"
: "${UMBRA_PLATE:?}" "${UMBRA_SIGNAL_IN_WRITE:?}"
small_scene
S="$T/small.yaml"
# A background job of a shell without job control ignores SIGINT, so the jobs that get one
# are started with job control on (and only they: with it, a foreground job dying of SIGINT
# would end this script too).
bg() { set -m; "$@" & pid=$!; set +m; }

no_temps() { ! ls -A "$T" | grep -q '\.tmp\.'; }

# while rendering: the signal comes after 0.5 s into a render of a minute or more (the handlers
# are installed first thing, so a signal before that still ends the run with 128 + N and no
# file); the test must not depend on how fast the machine renders
long=(--set image.width=1920 --set image.height=1080 --set image.samples=16)
slow=(--set image.width=320 --set image.height=180)
for sig in INT TERM HUP; do
  n=$(kill -l "$sig")
  bg "$UMBRA_RENDER" "$S" "${long[@]}" -o "$T/r$sig.exr" --stats "$T/r$sig.json" --quiet 2> "$T/err"
  sleep 0.5
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" -eq $((128 + n)) ] && [ ! -e "$T/r$sig.exr" ] && no_temps \
    && pass "SIG$sig while rendering: status $rc, nothing left" \
    || fail "SIG$sig while rendering: status $rc, left: $(ls -A "$T" | grep "r$sig\|tmp")"
done

# while writing: the signal lands with the EXR's temporary open
"$UMBRA_RENDER" "$S" -o "$T/world.exr" --set image.width=128 --set image.height=64 --quiet 2> "$T/err" \
  || fail "world map: $(cat "$T/err")"
for sig in INT TERM HUP; do
  n=$(kill -l "$sig")
  UMBRA_TEST_SIGNAL=$n LD_PRELOAD="$(preload "$UMBRA_SIGNAL_IN_WRITE")" \
    "$UMBRA_RENDER" "$S" -o "$T/w$sig.exr" --stats "$T/w$sig.json" --quiet 2> "$T/err"
  rc=$?
  [ "$rc" -eq $((128 + n)) ] && [ ! -e "$T/w$sig.exr" ] && [ ! -e "$T/w$sig.json" ] && no_temps \
    && pass "render, SIG$sig while writing: status $rc, nothing left" \
    || fail "render, SIG$sig while writing: status $rc, left: $(ls -A "$T" | grep "w$sig\|tmp")"
  UMBRA_TEST_SIGNAL=$n LD_PRELOAD="$(preload "$UMBRA_SIGNAL_IN_WRITE")" \
    "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/p$sig.exr" 2> "$T/err"
  rc=$?
  [ "$rc" -eq $((128 + n)) ] && [ ! -e "$T/p$sig.exr" ] && no_temps \
    && pass "plate, SIG$sig while writing: status $rc, nothing left" \
    || fail "plate, SIG$sig while writing: status $rc, left: $(ls -A "$T" | grep "p$sig\|tmp")"
done

# plate while filling (a big plate: several seconds of work on a fast machine)
bg "$UMBRA_PLATE" "$T/world.exr" --inclination 80 --size 8192x4096 -o "$T/pbig.exr" 2> "$T/err"
sleep 0.3
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] && [ ! -e "$T/pbig.exr" ] && no_temps && pass "plate, SIGTERM while filling: status 143" \
  || fail "plate, SIGTERM while filling: status $rc"

# nohup: SIGHUP ignored by the parent stays ignored, while rendering and while writing
(trap '' HUP; exec "$UMBRA_RENDER" "$S" "${slow[@]}" -o "$T/nohup.exr" --stats "$T/nohup.json" --quiet) 2> "$T/err" &
pid=$!
sleep 0.5
kill -HUP "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 0 ] && [ -f "$T/nohup.exr" ] && [ -f "$T/nohup.json" ] && no_temps \
  && pass "SIGHUP ignored by the parent: the render completes" || fail "nohup render: status $rc $(cat "$T/err")"
(trap '' HUP; UMBRA_TEST_SIGNAL=1 LD_PRELOAD="$(preload "$UMBRA_SIGNAL_IN_WRITE")" \
  exec "$UMBRA_RENDER" "$S" -o "$T/nohup2.exr" --quiet) 2> "$T/err"
rc=$?
[ "$rc" -eq 0 ] && "$UMBRA_EXRCHECK" "$T/nohup2.exr" > /dev/null && no_temps \
  && pass "ignored SIGHUP while writing: the EXR is complete" || fail "nohup write: status $rc $(cat "$T/err")"
(trap '' HUP; UMBRA_TEST_SIGNAL=1 LD_PRELOAD="$(preload "$UMBRA_SIGNAL_IN_WRITE")" \
  exec "$UMBRA_PLATE" "$T/world.exr" --inclination 80 -o "$T/nohup.p.exr") 2> "$T/err"
rc=$?
[ "$rc" -eq 0 ] && "$UMBRA_EXRCHECK" "$T/nohup.p.exr" > /dev/null && no_temps \
  && pass "plate with SIGHUP ignored completes" || fail "nohup plate: status $rc $(cat "$T/err")"
finish
