# Extremes (tests/scenes/test_extremes.py): 60 dry grains poured onto a floor in a small box
# periodic in x and y; 30 steps, the last one in a snapshot with its contact impulses.
name: extremes_dry
domain: {min: [0, 0, 0], max: [4, 4, 8], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 60, radius: 0.45, radius_max: 0.5, seed: 4, region_min: [0, 0, 0], region_max: [4, 4, 5]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
solver: {tolerance: 1e-6, max_iterations: 1000}
time: {dt: 0.02, steps: 30}
output: {every: 5}
