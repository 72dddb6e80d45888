# Extremes (tests/scenes/test_extremes.py): two grains of unequal size meet head-on, no gravity;
# momentum is kept and the collision (no restitution in Contact Dynamics) leaves one velocity.
name: extremes_two_grains
domain: {min: [-4, -4, -4], max: [4, 4, 4]}
particles:
  density: 1
  list: [[-1, 0, 0, 0.5, 1, 0, 0], [0.6, 0, 0, 0.4, -1, 0, 0]]
contact: {friction: 0.3}
solver: {tolerance: 1e-12, max_iterations: 100}
time: {dt: 0.01, steps: 40}
output: {every: 10, snapshot_every: 40}
