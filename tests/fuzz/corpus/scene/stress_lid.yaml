# A packing (solid fraction 0.60) between a fixed floor and a lid that holds a normal stress (no gravity).
# The lid is a body of the contact solve; once static its force equals stress * area.
name: stress_lid
domain: {min: [0, 0, 0], max: [12, 12, 20], periodic: [x, y]}
particles:
  density: 1
  generate: {count: 600, radius: 0.5, solid_fraction: 0.60, seed: 11, region_min: [0, 0, 0], region_max: [12, 12, 12]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: lid, point: [0, 0, 12], normal: [0, 0, -1], stress: 0.1}
contact: {friction: 0.3}
solver: {tolerance: 1e-6, max_iterations: 2000}
time: {dt: 0.05, steps: 1000}
output: {every: 100}
