# Extremes (tests/scenes/test_extremes.py): radii uniform in [0.1, 1] (ratio 1:10) grown to solid
# fraction 0.5 in a fully periodic box, wetted (pendular model), no gravity; 20 steps.
name: extremes_ratio
domain: {min: [0, 0, 0], max: [6, 6, 6], periodic: [x, y, z]}
particles:
  density: 1
  generate: {count: 80, radius: 0.1, radius_max: 1.0, solid_fraction: 0.5, seed: 5}
contact: {friction: 0.3}
liquid:
  model: pendular
  content: 0.01
solver: {tolerance: 1e-4, max_iterations: 400}
time: {dt: 0.01, steps: 20}
output: {every: 5, snapshot_every: 20}
