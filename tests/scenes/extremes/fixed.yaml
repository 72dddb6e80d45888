# Extremes (tests/scenes/test_extremes.py): a packing whose grains are all fixed, under gravity
# and on a floor: nothing moves and no contact is solved.
name: extremes_fixed
domain: {min: [0, 0, 0], max: [4, 4, 4], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  fixed: true
  generate: {count: 60, radius: 0.4, solid_fraction: 0.5, seed: 2}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
time: {dt: 0.01, steps: 10}
output: {every: 5, snapshot_every: 10}
