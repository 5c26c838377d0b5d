# umbra default scene: a Schwarzschild hole with a Novikov-Thorne disk, seen from 50 M at 75 deg.
# Every key is listed in docs/scene.md (or: umbra-render --keys).
spacetime:
  spin: 0                  # a/M; 0 = Schwarzschild
camera:
  model: pinhole           # static observer at camera.distance
  distance: 50             # M
  fov: 50                  # degrees, horizontal
  inclination: 75          # degrees from the disk normal (+z)
  roll: 0                  # degrees
image:
  width: 960
  height: 540
  samples: 4               # stratified samples per pixel for the beauty
disk:
  enabled: true
  inner: isco              # 6 M for spin 0
  outer: 20                # M
  temperature: 8000        # K, the profile's peak temperature
  profile: novikov-thorne
integrator:
  method: auto             # the closed form (every spin); dopri5 for what it cannot trace
  tolerance: 1.0e-11 # dopri5 (fallback rays, error estimate): disk-hit radius within 1e-6 M (docs/validation.md)
  max_steps: 100000
output:
  path: out/default.exr
  aovs: all
  exposure: auto           # stops; auto: the unshifted peak-temperature blackbody has Y = 1
