# A retrograde disk: the gas orbits against the hole's spin (a = -0.9 with the gas in +phi).
# Its ISCO moves out to 8.72 M (Bardeen, Press and Teukolsky 1972). The shadow's flattened edge
# follows the hole's rotation, not the gas's: it is on the side where the gas recedes (right).
spacetime:
  spin: -0.9
camera:
  model: pinhole
  distance: 50
  fov: 50
  inclination: 75
image:
  width: 960
  height: 540
  samples: 2
disk:
  inner: isco
  outer: 24
  temperature: 8000
integrator:
  method: auto             # the closed form (every spin); dopri5 for what it cannot trace
  tolerance: 1.0e-10 # dopri5 (fallback rays, error estimate): disk-hit radius within 1e-7 M (docs/validation.md)
output:
  path: out/retrograde.exr
  aovs: all
  exposure: auto
