# 5000 spheres poured onto a floor, periodic in x and y: the scene the parallel tests run on
# 1, 2 and 3 ranks (chapter units R ~ 0.55, rho = 1, g = 1).
name: deposition_5000
domain: {min: [0, 0, 0], max: [24, 24, 30], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 5000, radius: 0.5, radius_max: 0.6, seed: 9, region_min: [0, 0, 0], region_max: [24, 24, 22]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 300}
time: {dt: 0.02, steps: 800}
output: {every: 20}
