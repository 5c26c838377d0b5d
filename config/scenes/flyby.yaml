# A keyframed flight over the seed's disk (config/scenes/seed.yaml): in 4 s of scene time the
# camera orbits a third of the way round the spin axis (camera.azimuth), dips toward the disk
# plane and back (camera.inclination, smooth), and closes in from 46 M to 36 M. Render it with
#   umbra-render config/scenes/flyby.yaml --frames 0-47
# (48 frames at 12 fps); docs/make_flyby.sh turns them into docs/flyby.gif. The turbulence and
# the starfield drift with scene time as in the seed.
spacetime:
  spin: 0
camera:
  model: pinhole
  distance: {keys: [[0, 46], [4, 36]], interpolation: smooth}
  fov: 42
  inclination: {keys: [[0, 80], [2, 66], [4, 84]], interpolation: smooth}
  azimuth: {keys: [[0, 0], [4, 120]]}     # linear: a steady orbit
image:
  width: 480
  height: 272
  samples: 1
disk:
  inner: 3.85
  outer: 14
  temperature: 9000
  profile: shakura-sunyaev
  turbulence: true
  thickness: 0.15
  opacity: 3
sky:
  model: starfield
  density: 20000
  drift: 0.024
  exposure: 40
integrator:
  method: dopri5
animation:
  fps: 12
output:
  path: out/flyby.####.exr
  aovs: all
  exposure: auto
