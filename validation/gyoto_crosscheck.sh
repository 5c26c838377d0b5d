#!/usr/bin/env bash
# validation/gyoto_crosscheck.sh - renders the same Schwarzschild scene with Gyoto (Vincent,
# Paumard, Gourgoulhon and Perrin 2011; Debian package gyoto-bin) and with umbra at the same
# resolution, and reports how their shadow masks and redshift maps agree (NMSE, largest pixel
# difference) and the ratio of their run times. Optional: not part of ctest (it needs gyoto-bin
# and a minute or so); see docs/validation.md.
#
#   bash validation/gyoto_crosscheck.sh [BUILD_DIR]        (default: build)
#   bash validation/gyoto_crosscheck.sh kerr [BUILD_DIR]   (or KERR=1: the Kerr case, below)
#   environment: N (pixels a side, 64), INC (inclination, degrees, 80), THREADS (nproc),
#                OUT (work folder, BUILD_DIR/gyoto-crosscheck)
#
# The scenes. Both use a distant observer: umbra's `distant` camera (rays from infinity with
# impact parameters on the screen) and Gyoto's default ObserverAtInfinity at 1000 M, with the
# screen width given as a length (FieldOfView unit="geometrical").
#   shadow: no disk; Gyoto sees an opaque sphere of radius 2.5 M at the centre, which a ray hits
#           exactly when it is captured, so both images are the capture mask. 16 M wide.
#   disk:   a thin Keplerian disk from 6 M (the ISCO) to 20 M; Gyoto ThinDisk's Redshift
#           quantity against umbra's physics.redshift. 48 M wide.
# Requirements: gyoto (apt-get install gyoto-bin), python3 (standard library only), and umbra
# built (umbra-render, and umbra-exrcheck from tests/).
#
# The Kerr case (issue 11's speed benchmark): Gyoto's own Page-Thorne scene, a = 0.998, disk from
# the ISCO to 20 M, observer at 1000 M, inclination 80, a 50 M field, 256 x 256, one ray a pixel.
# Both codes look through the same camera, so no convention has to be corrected afterwards:
#   Gyoto: ObserverKind ZAMO at r = 1000 M (Distance, geometrical units; Time 1000 M, only a
#          label), AngleKind Rectilinear with FieldOfView = 2 atan(25/1000) rad: a pinhole whose
#          image plane is 50 M wide at the hole. Its Redshift is nu_obs / nu_em with nu_obs
#          measured by that ZAMO (the photon is normalised to p.u_obs = -1). KerrBL Spin +0.998 and
#          PageThorneDisk (inner edge the prograde ISCO, corotating gas) at OuterRadius 20.
#   umbra: camera.model pinhole (the ZAMO) at camera.distance 1000 with the same field,
#          camera.fov = 2 atan(25/1000) in degrees (also rectilinear, pixel centres at the same
#          places), spacetime.spin +0.998 (prograde disk), disk from the ISCO to 20 M;
#          physics.redshift is also nu_obs / nu_em with the camera's nu_obs.
# Gyoto's screen orientation (PALN pi) comes out as umbra's (the comparison checks all 8 grid
# symmetries and names the one used). umbra renders it with integrator.method analytic (the Kerr
# closed form, what auto picks) and dopri5; both maps are compared with Gyoto's.
# Timing: whole-process CPU (user + sys from /usr/bin/time) per ray, for Gyoto and both umbra
# methods, at each thread count of KERR_THREADS (default "1 2"); umbra's best of REPEAT (5) runs,
# Gyoto one run each (it takes minutes). Gyoto's map comes from its run at the last thread count
# at N; GYOTO_TIMING_N (default N) sets the resolution of its other timing runs (the same field
# sampled more coarsely, to keep the single-threaded run short). REUSE=1 keeps a Gyoto run whose
# FITS, time and unchanged XML are already in OUT (default BUILD_DIR/gyoto-crosscheck-kerr).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
KERR=${KERR:-0}
if [ "${1:-}" = kerr ]; then KERR=1; shift; fi
build=$(cd "${1:-$here/../build}" && pwd)
if [ "$KERR" = 1 ]; then N=${N:-256}; else N=${N:-64}; fi
INC=${INC:-80}
THREADS=${THREADS:-$(nproc)}
if [ "$KERR" = 1 ]; then OUT=${OUT:-$build/gyoto-crosscheck-kerr}; else OUT=${OUT:-$build/gyoto-crosscheck}; fi
render="$build/umbra-render"
exrcheck="$build/tests/umbra-exrcheck"
for t in gyoto python3; do
  command -v "$t" >/dev/null || { echo "gyoto_crosscheck: $t not found (apt-get install gyoto-bin python3)" >&2; exit 2; }
done
for t in "$render" "$exrcheck"; do
  [ -x "$t" ] || { echo "gyoto_crosscheck: $t not built" >&2; exit 2; }
done
mkdir -p "$OUT"

pixels_txt() { # exr txt: every pixel's hit and redshift, row by row from the top
  local a x y
  : > "$2"
  for ((y = 0; y < N; y++)); do  # a row a call: 256 x 256 pixels overflow one argument list
    a=()
    for ((x = 0; x < N; x++)); do a+=(--pixel $x $y); done
    "$exrcheck" "$1" "${a[@]}" >> "$2"
  done
}

if [ "$KERR" = 1 ]; then
  SPIN=${SPIN:-0.998}
  ROBS=${ROBS:-1000}
  FIELD=${FIELD:-50}
  OUTER=${OUTER:-20}
  KERR_THREADS=${KERR_THREADS:-"1 2"}
  REPEAT=${REPEAT:-5}
  GYOTO_TIMING_N=${GYOTO_TIMING_N:-$N}
  command -v /usr/bin/time >/dev/null || { echo "gyoto_crosscheck: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
  fov_rad=$(python3 -c "import math; print(repr(2 * math.atan($FIELD / 2 / $ROBS)))")
  fov_deg=$(python3 -c "import math; print(repr(math.degrees(2 * math.atan($FIELD / 2 / $ROBS))))")
  kerr_xml() { # resolution
    cat <<XML
<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<Scenery>
  <Metric kind="KerrBL"> <Spin> $SPIN </Spin> </Metric>
  <Screen>
    <Distance unit="geometrical"> $ROBS </Distance>
    <Time unit="geometrical_time"> $ROBS </Time>
    <Inclination unit="degree"> $INC </Inclination>
    <PALN> 3.14159265358979323846 </PALN>
    <FieldOfView> $fov_rad </FieldOfView>
    <AngleKind>Rectilinear</AngleKind>
    <ObserverKind>ZAMO</ObserverKind>
    <Resolution> $1 </Resolution>
  </Screen>
  <Astrobj kind="PageThorneDisk"> <OuterRadius> $OUTER </OuterRadius> </Astrobj>
  <Quantities> Redshift </Quantities>
  <MinimumTime> -3000 </MinimumTime>
</Scenery>
XML
  }
  times_file="$OUT/times.txt"
  : > "$times_file"
  cpu() { awk '{printf "%s %s", $1, $2}' "$1"; }   # "user sys wall" seconds
  # umbra's runs last a fraction of a second: its user and sys come from the child's rusage
  # (os.wait4: that process alone, to the microsecond) rather than /usr/bin/time's hundredths.
  rtime() { # out-file command...
    python3 -c 'import os, subprocess, sys, time
t = time.time(); p = subprocess.Popen(sys.argv[2:]); _, st, r = os.wait4(p.pid, 0)
w = time.time() - t
open(sys.argv[1], "w").write("%.6f %.6f %.6f\\n" % (r.ru_utime, r.ru_stime, w))
sys.exit(os.waitstatus_to_exitcode(st))' "$@"
  }
  echo "gyoto_crosscheck kerr: Gyoto $(gyoto --version 2>&1 | head -1 | awk '{print $2}'), a = $SPIN, $N x $N, inclination $INC, observer at $ROBS M, field $FIELD M, threads $KERR_THREADS"
  last=${KERR_THREADS##* }
  for t in $KERR_THREADS; do
    n=$GYOTO_TIMING_N; [ "$t" = "$last" ] && n=$N
    base="$OUT/gyoto_kerr_${n}_T$t"
    kerr_xml "$n" > "$base.xml.new"
    if [ "${REUSE:-0}" = 1 ] && [ -s "$base.fits" ] && [ -s "$base.time" ] && cmp -s "$base.xml.new" "$base.xml"; then
      rm "$base.xml.new"; echo "gyoto_crosscheck kerr: reusing $base.fits"
    else
      mv "$base.xml.new" "$base.xml"; rm -f "$base.fits"
      /usr/bin/time -f "%U %S %e" -o "$base.time" gyoto -q -T"$t" "$base.xml" "!$base.fits" > "$base.log" 2>&1
    fi
    echo "gyoto $t $((n * n)) $(cpu "$base.time")" >> "$times_file"
    echo "gyoto_crosscheck kerr: Gyoto, $t thread(s), $n x $n: user sys wall $(cat "$base.time")"
  done
  gyoto_map="$OUT/gyoto_kerr_${N}_T$last.fits"
  for method in analytic dopri5; do
    y="$OUT/umbra_kerr_$method.yaml"
    cat > "$y" <<YAML
spacetime: {spin: $SPIN}
camera: {model: pinhole, distance: $ROBS, fov: $fov_deg, inclination: $INC}
image: {width: $N, height: $N}
disk: {inner: isco, outer: $OUTER}
integrator: {method: $method}
output: {path: $OUT/umbra_kerr_$method.exr, aovs: [hit, redshift]}
YAML
    for t in $KERR_THREADS; do
      best=""
      for ((k = 0; k < REPEAT; k++)); do
        rtime "$OUT/umbra_kerr.time" "$render" "$y" --quiet --threads "$t" --stats "$OUT/umbra_kerr_${method}_T$t.json"
        s=$(awk '{printf "%.6f", $1 + $2}' "$OUT/umbra_kerr.time")
        if [ -z "$best" ] || awk -v a="$s" -v b="$best" 'BEGIN {exit !(a < b)}'; then best=$s; line=$(cpu "$OUT/umbra_kerr.time"); fi
      done
      echo "umbra-$method $t $((N * N)) $line" >> "$times_file"
      echo "gyoto_crosscheck kerr: umbra $method, $t thread(s): best user sys $line of $REPEAT"
    done
    pixels_txt "$OUT/umbra_kerr_$method.exr" "$OUT/umbra_kerr_$method.txt"
  done
  python3 "$here/gyoto_compare.py" kerr "$gyoto_map" "$OUT/umbra_kerr_analytic.txt" \
    "$OUT/umbra_kerr_dopri5.txt" "$N" "$times_file" "$OUT/report.md"
  echo "gyoto_crosscheck kerr: report in $OUT/report.md"
  exit 0
fi

SHADOW_W=16
DISK_W=48

gyoto_xml() { # name width astrobj-xml quantities
  cat > "$OUT/gyoto_$1.xml" <<XML
<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<Scenery>
  <Metric kind="KerrBL"> <Spin> 0. </Spin> </Metric>
  <Screen>
    <Distance unit="geometrical"> 1000 </Distance>
    <Time unit="geometrical_time"> 1000 </Time>
    <Inclination unit="degree"> $INC </Inclination>
    <PALN> 3.14159265358979323846 </PALN>
    <FieldOfView unit="geometrical"> $2 </FieldOfView>
    <Resolution> $N </Resolution>
  </Screen>
  $3
  <Quantities> $4 </Quantities>
  <MinimumTime> -3000 </MinimumTime>
</Scenery>
XML
}
gyoto_xml shadow $SHADOW_W '<Astrobj kind="FixedStar"> <Position> 0 0 0 </Position> <Radius> 2.5 </Radius> <IsotropicEmittedIntensity/> </Astrobj>' Intensity
gyoto_xml disk $DISK_W '<Astrobj kind="ThinDisk"> <InnerRadius> 6 </InnerRadius> <OuterRadius> 20 </OuterRadius> </Astrobj>' Redshift

umbra_yaml() { # name width disk-yaml method
  cat > "$OUT/umbra_$1_$4.yaml" <<YAML
camera: {model: distant, screen: $2, inclination: $INC}
image: {width: $N, height: $N}
disk: $3
integrator: {method: $4}
output: {path: $OUT/umbra_$1_$4.exr, aovs: [hit, redshift]}
YAML
}

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.6f", b - a}'; }

echo "gyoto_crosscheck: Gyoto $(gyoto --version 2>&1 | head -1 | awk '{print $2}'), $N x $N, inclination $INC, $THREADS threads"
t0=$(now)
gyoto -q -T"$THREADS" "$OUT/gyoto_shadow.xml" "!$OUT/gyoto_shadow.fits" > "$OUT/gyoto.log" 2>&1
gyoto -q -T"$THREADS" "$OUT/gyoto_disk.xml" "!$OUT/gyoto_disk.fits" >> "$OUT/gyoto.log" 2>&1
t_gyoto=$(elapsed "$t0" "$(now)")

# umbra: wall clock of the two renders (process start, EXR writing and the render's own error
# estimate included), and the render loops alone (--stats "seconds").
loop() { awk -F'[:,]' '/"seconds":/ {print $2; exit}' "$1"; }
t_umbra=0
for method in analytic dopri5; do
  umbra_yaml shadow $SHADOW_W '{enabled: false}' $method
  umbra_yaml disk $DISK_W '{inner: 6, outer: 20}' $method
  t0=$(now)
  "$render" "$OUT/umbra_shadow_$method.yaml" --quiet --threads "$THREADS" --stats "$OUT/umbra_shadow_$method.json"
  "$render" "$OUT/umbra_disk_$method.yaml" --quiet --threads "$THREADS" --stats "$OUT/umbra_disk_$method.json"
  t=$(elapsed "$t0" "$(now)")
  l=$(awk -v a="$(loop "$OUT/umbra_shadow_$method.json")" -v b="$(loop "$OUT/umbra_disk_$method.json")" 'BEGIN {printf "%.6f", a + b}')
  if [ $method = analytic ]; then t_umbra=$t; l_umbra=$l; else t_dopri=$t; l_dopri=$l; fi
done
echo "gyoto_crosscheck: Gyoto $t_gyoto s; umbra analytic $t_umbra s (loops $l_umbra s), dopri5 $t_dopri s (loops $l_dopri s)"

# Every pixel's hit and redshift, row by row from the top.
args=()
for ((y = 0; y < N; y++)); do for ((x = 0; x < N; x++)); do args+=(--pixel $x $y); done; done
"$exrcheck" "$OUT/umbra_shadow_analytic.exr" "${args[@]}" > "$OUT/umbra_shadow.txt"
"$exrcheck" "$OUT/umbra_disk_analytic.exr" "${args[@]}" > "$OUT/umbra_disk.txt"

pix_s=$(awk -v w=$SHADOW_W -v n=$N 'BEGIN {print w / n}')
pix_d=$(awk -v w=$DISK_W -v n=$N 'BEGIN {print w / n}')
python3 "$here/gyoto_compare.py" "$OUT/gyoto_shadow.fits" "$OUT/gyoto_disk.fits" \
  "$OUT/umbra_shadow.txt" "$OUT/umbra_disk.txt" "$N" "$pix_s" "$pix_d" \
  "$t_gyoto" "$t_umbra" "$t_dopri" "$l_umbra" "$l_dopri" "$OUT/report.md"
echo "gyoto_crosscheck: report in $OUT/report.md"
