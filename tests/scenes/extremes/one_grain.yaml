# Extremes (tests/scenes/test_extremes.py): one grain falling freely, v = -g t.
name: extremes_one_grain
domain: {min: [0, 0, 0], max: [4, 4, 4]}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [[2, 2, 3.5, 0.5]]
time: {dt: 0.01, steps: 50}
output: {every: 10, snapshot_every: 50}
