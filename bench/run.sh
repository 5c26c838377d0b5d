#!/usr/bin/env bash
# Benchmark: renders the default scene with each integrator and prints rays/s and steps/ray.
# Usage: bench/run.sh UMBRA_RENDER SOURCE_DIR   (or: cmake --build build --target bench)
set -euo pipefail
render="$1"; src="$2"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-28s %10s %10s %12s %10s %10s %10s\n' method rays seconds Mrays/s steps/ray unresolved us/ray
run() {
  local name="$1"; shift
  "$render" "$src/config/scenes/default.yaml" -o "$out/b.exr" --stats "$out/b.json" --quiet "$@"
  python3 - "$name" "$out/b.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
# us/ray: thread-seconds per ray (wall time times threads)
print("%-28s %10d %10.3f %12.3f %10.1f %10d %10.2f" % (sys.argv[1], s["rays"], s["seconds"],
      s["rays_per_second"] / 1e6, s["steps_mean"], s["unresolved"],
      1e6 * s["seconds"] * s["threads"] / s["rays"]))
PY
}
common=(--set image.samples=1 --set integrator.method=dopri5)   # each row names its method; auto would pick analytic
run "dopri5 (tol 1e-11)" "${common[@]}"
run "dopri5 tol 1e-6" "${common[@]}" --set integrator.tolerance=1e-6
run "rk4 step 0.02" "${common[@]}" --set integrator.method=rk4
run "seed (125 steps)" "${common[@]}" --set integrator.method=seed
run "analytic" "${common[@]}" --set integrator.method=analytic
run "dopri5, no AOVs" "${common[@]}" --set 'output.aovs=[]'
run "dopri5, 4 samples" --set image.samples=4 --set integrator.method=dopri5
run "Kerr a=0.9 dopri5 1e-9" "${common[@]}" --set spacetime.spin=0.9 --set integrator.tolerance=1e-9
run "Kerr a=0.9 analytic" "${common[@]}" --set spacetime.spin=0.9 --set integrator.method=analytic
# Gyoto's Kerr scene (validation/gyoto_crosscheck.sh): a = 0.998, observer at infinity,
# inclination 80, 50 M field, disk from the ISCO to 20 M, 256 x 256, one sample
gyoto=("${common[@]}" --set spacetime.spin=0.998 --set camera.model=distant --set camera.screen=50
       --set camera.inclination=80 --set image.width=256 --set image.height=256
       --set disk.outer=20 --set 'output.aovs=[hit, redshift]')
run "Gyoto a=0.998 dopri5 1e-11" "${gyoto[@]}"
run "Gyoto a=0.998 analytic" "${gyoto[@]}" --set integrator.method=analytic
run "soft disk H=0.3 tau=5" "${common[@]}" --set disk.thickness=0.3 --set disk.opacity=5
run "soft disk H=0.3 tau=0.05" "${common[@]}" --set disk.thickness=0.3 --set disk.opacity=0.05
run "Kerr a=0.9 soft H=0.3 tau=5" "${common[@]}" --set spacetime.spin=0.9 \
    --set integrator.tolerance=1e-9 --set disk.thickness=0.3 --set disk.opacity=5
run "starfield sky" "${common[@]}" --set sky.model=starfield --set sky.exposure=40
# the emission time (physics.time) on the closed form, spin 0 and 0.9: its cost against [hit]
run "analytic, [hit]" "${common[@]}" --set integrator.method=analytic --set 'output.aovs=[hit]'
run "analytic, [hit, time]" "${common[@]}" --set integrator.method=analytic --set 'output.aovs=[hit, time]'
run "Kerr a=0.9 analytic, [hit]" "${common[@]}" --set spacetime.spin=0.9 \
    --set integrator.method=analytic --set 'output.aovs=[hit]'
run "Kerr a=0.9 analytic, [hit, time]" "${common[@]}" --set spacetime.spin=0.9 \
    --set integrator.method=analytic --set 'output.aovs=[hit, time]'
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
