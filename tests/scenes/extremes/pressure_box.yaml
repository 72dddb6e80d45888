# Extremes (tests/scenes/test_extremes.py): 150 fixed grains (R = 0.753, solid fraction 0.62) between two
# walls, periodic in x and y, imbibed from a reservoir on top (pressure model); 40 steps.
name: extremes_pressure
domain: {min: [0, 0, 0], max: [6, 6, 12], periodic: [x, y]}
walls:
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: top, point: [0, 0, 12], normal: [0, 0, -1]}
particles:
  density: 1
  fixed: true
  file: pressure_box.txt  # made once by generate: {count: 150, radius: 0.6, solid_fraction: 0.62, seed: 21}
contact: {friction: 0}
liquid: {model: pressure, surface_tension: 1, viscosity: 1, reservoir_pressure: -3}
time: {dt: 5, steps: 40}
output: {every: 10, snapshot_every: 40}
