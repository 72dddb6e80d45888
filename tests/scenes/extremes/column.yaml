# Extremes (tests/scenes/test_extremes.py): a column of three touching grains at rest on a
# floor under gravity; the floor carries their weight at every dt.
name: extremes_column
domain: {min: [-2, -2, 0], max: [2, 2, 6]}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [[0, 0, 0.5, 0.5], [0, 0, 1.5, 0.5], [0, 0, 2.5, 0.5]]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
time: {dt: 0.01, steps: 20}
output: {every: 5}
