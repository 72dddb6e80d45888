# A small split-bottom cell (chapter Sec. 2.2): 60 grains poured between a fixed outer cylinder
# and a turning inner one, on a floor split at r = 1.5 into a fixed outer annulus and an inner
# disk turning with the inner cylinder. Used by test_restart_bitwise.py (turning walls, their
# torque columns) and by test_wall_shapes.py (the angular momentum balance of the grains).
name: rotating_walls
domain: {min: [-3, -3, 0], max: [3, 3, 4]}
gravity: [0, 0, -10]
particles:
  density: 1
  generate: {count: 60, radius: 0.2, radius_max: 0.22, seed: 5, region_min: [-2.5, -2.5, 0], region_max: [2.5, 2.5, 3]}
walls:
  - {name: outer, shape: cylinder, point: [0, 0, 0], radius: 2.5, side: inside, friction: 0.5}
  - {name: inner, shape: cylinder, point: [0, 0, 0], radius: 0.5, side: outside, angular_velocity: 2, friction: 0.5}
  - {name: floor_out, point: [0, 0, 0], normal: [0, 0, 1], r_min: 1.5, friction: 0.5}
  - {name: floor_in, point: [0, 0, 0], normal: [0, 0, 1], r_max: 1.5, angular_velocity: 2, friction: 0.5}
contact: {friction: 0.4}
solver: {tolerance: 1e-6, max_iterations: 200}
time: {dt: 0.005, steps: 400}
output: {every: 10}
