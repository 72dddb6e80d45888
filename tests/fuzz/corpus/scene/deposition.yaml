# Deposition of 2000 slightly polydisperse spheres under gravity onto a frictional floor,
# periodic in x and y (chapter units: R = 1, rho = 1, g = 1). The default scene of the README.
name: deposition
domain: {min: [0, 0, 0], max: [30, 30, 60], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 2000, radius: 0.95, radius_max: 1.05, seed: 3, region_min: [0, 0, 0], region_max: [30, 30, 36]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 500}
time: {dt: 0.02, steps: 2000}
output: {every: 50, snapshot_every: 500}
