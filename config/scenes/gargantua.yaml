# A near-extremal hole seen almost edge-on: the look of the film Interstellar's Gargantua
# (James, von Tunzelmann, Franklin and Thorne 2015 used a = 0.999 and an inclination near 90),
# here with its physics left in: Doppler beaming and the full redshift, no clamp.
spacetime:
  spin: 0.999
camera:
  model: pinhole           # zero-angular-momentum observer at camera.distance
  distance: 60             # M
  fov: 36                  # degrees
  inclination: 84          # degrees from the spin axis: the disk almost edge-on
image:
  width: 960
  height: 540
  samples: 2
disk:
  inner: isco              # 1.18 M at a = 0.999 (Bardeen, Press and Teukolsky 1972)
  outer: 18
  temperature: 20000      # K: hot enough that the outer disk shows in visible light
  profile: novikov-thorne
integrator:
  method: auto             # the closed form (every spin); dopri5 for what it cannot trace
  tolerance: 1.0e-10 # dopri5 (fallback rays, error estimate): disk-hit radius within 1e-7 M (docs/validation.md)
output:
  path: out/gargantua.exr
  aovs: all
  exposure: auto           # tone-map with --exposure 3 for the film's look (docs/kerr.md)
