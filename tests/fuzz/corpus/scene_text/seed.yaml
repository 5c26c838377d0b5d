# The original design's scene, from the metric. Its Schwarzschild radius was 0.52 scene units,
# so 1 M = 0.26 units: its disk inner edge at 1.00 units is 3.85 M (inside the ISCO: the gas
# there plunges, Cunningham 1975), its silhouette radius 1.352 units is sqrt(27) M. Its
# Shakura-Sunyaev profile, lensed starfield drifting at 0.024 rad/s, turbulent disk and soft
# thickness (a vertical Gaussian; its scale height is not in the write-up) are kept;
# its beaming clamp, colour-only redshift and caustic term are not (the tone-map stage makes the
# look). Its camera distance is not in the write-up; 12 units (46 M) frames the disk as its
# pictures do.
spacetime:
  spin: 0
camera:
  model: pinhole
  distance: 46
  fov: 42
  inclination: 80
image:
  width: 960
  height: 540
  samples: 2
disk:
  inner: 3.85              # M (1.00 seed units)
  outer: 14                # M
  temperature: 9000
  profile: shakura-sunyaev # T ~ r^-3/4 (1 - sqrt(r_in/r))^1/4, as in the seed
  turbulence: true
  thickness: 0.15          # M: the seed's Gaussian "soft thickness", as an LTE slab (docs/thickness.md)
  opacity: 3               # optical depth, surface to mid-plane: nearly opaque, soft at the rims
sky:
  model: starfield
  density: 20000
  drift: 0.024             # rad per second of scene time, as in the seed
  exposure: 40
integrator:
  method: dopri5
output:
  path: out/seed.exr
  aovs: all
  exposure: auto
