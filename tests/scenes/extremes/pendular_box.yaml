# Extremes (tests/scenes/test_extremes.py): 60 grains (R = 0.519) grown to solid fraction 0.55 in a fully
# periodic box, wetted uniformly (pendular model), no gravity; 20 steps.
name: extremes_pendular
domain: {min: [0, 0, 0], max: [4, 4, 4], periodic: [x, y, z]}
particles:
  density: 1
  file: pendular_box.txt  # made once by generate: {count: 60, radius: 0.4, solid_fraction: 0.55, seed: 2}
contact: {friction: 0.3}
liquid:
  model: pendular
  content: 0.01
solver: {tolerance: 1e-4, max_iterations: 400}
time: {dt: 0.01, steps: 20}
output: {every: 5, snapshot_every: 20}
