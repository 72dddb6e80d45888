# A column of 40 equal grains (R = 0.5, rho = 1) standing on a floor, touching (gap 0) and at
# rest, under g = 1: one step's exact solution brings every grain to rest and the floor carries
# the column's weight 40 m g. Used by tests/scenes/test_convergence.py and bench/column_methods.sh.
name: column
domain: {min: [-2, -2, 0], max: [2, 2, 44.0]}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [
    [0, 0, 0.5, 0.5],
    [0, 0, 1.5, 0.5],
    [0, 0, 2.5, 0.5],
    [0, 0, 3.5, 0.5],
    [0, 0, 4.5, 0.5],
    [0, 0, 5.5, 0.5],
    [0, 0, 6.5, 0.5],
    [0, 0, 7.5, 0.5],
    [0, 0, 8.5, 0.5],
    [0, 0, 9.5, 0.5],
    [0, 0, 10.5, 0.5],
    [0, 0, 11.5, 0.5],
    [0, 0, 12.5, 0.5],
    [0, 0, 13.5, 0.5],
    [0, 0, 14.5, 0.5],
    [0, 0, 15.5, 0.5],
    [0, 0, 16.5, 0.5],
    [0, 0, 17.5, 0.5],
    [0, 0, 18.5, 0.5],
    [0, 0, 19.5, 0.5],
    [0, 0, 20.5, 0.5],
    [0, 0, 21.5, 0.5],
    [0, 0, 22.5, 0.5],
    [0, 0, 23.5, 0.5],
    [0, 0, 24.5, 0.5],
    [0, 0, 25.5, 0.5],
    [0, 0, 26.5, 0.5],
    [0, 0, 27.5, 0.5],
    [0, 0, 28.5, 0.5],
    [0, 0, 29.5, 0.5],
    [0, 0, 30.5, 0.5],
    [0, 0, 31.5, 0.5],
    [0, 0, 32.5, 0.5],
    [0, 0, 33.5, 0.5],
    [0, 0, 34.5, 0.5],
    [0, 0, 35.5, 0.5],
    [0, 0, 36.5, 0.5],
    [0, 0, 37.5, 0.5],
    [0, 0, 38.5, 0.5],
    [0, 0, 39.5, 0.5]]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
solver: {max_iterations: 20000}
time: {dt: 0.01, steps: 1}
output: {every: 1}
