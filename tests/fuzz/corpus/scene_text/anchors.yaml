%YAML 1.1
---
camera: &cam
  model: pinhole
  fov: 30
disk:
  enabled: no
sky:
  model: starfield
  seed: 7
  drift: 0.024
animation: {time: 12.5, fps: 30}
output: {path: 'out/a.exr', aovs: [], compression: none}
...
