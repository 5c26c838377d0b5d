image: {width: 4, height: 4, samples: 2}
disk: {inner: 8.5, outer: 1e3, profile: shakura-sunyaev, thickness: 0.5, opacity: 2, turbulence: true}
sky: {model: map, map: "sky map.exr", rotation: -90, exposure: -40}
integrator: {method: rk4, step: 0.01, max_steps: 500}
output:
  aovs: [rmin, stmap, "time"]
  exposure: -1.5
  compression: piz
  spectral: {bins: 3, min: 400, max: 700.0}
