# An M87*-like view: spin 0.94 (the EHT's fiducial models span 0.5-0.94), inclination 17 degrees
# (the jet's angle to the line of sight; EHT Collaboration 2019, paper V), seen from far away.
# The spin axis points away from us (the hole rotates clockwise on the sky, EHT paper V,
# sec. 3), so the camera sits 17 degrees from the -z axis: inclination 180 - 17 = 163.
spacetime:
  spin: 0.94
camera:
  model: distant           # image plane at infinity
  screen: 30               # M across
  inclination: 163
image:
  width: 640
  height: 640
  samples: 2
disk:
  inner: isco
  outer: 25
  temperature: 8000
integrator:
  method: auto             # the closed form (every spin); dopri5 for what it cannot trace
  tolerance: 1.0e-10 # dopri5 (fallback rays, error estimate): disk-hit radius within 1e-7 M (docs/validation.md)
output:
  path: out/m87.exr
  aovs: all
  exposure: auto
