# Extremes (tests/scenes/test_extremes.py): 40 fixed grains (R = 0.602) grown to solid fraction 0.57 in a
# fully periodic box (funicular model), bridges between grains closer than 0.05 R; 5 steps.
name: extremes_funicular
domain: {min: [0, 0, 0], max: [4, 4, 4], periodic: [x, y, z]}
particles:
  density: 1
  fixed: true
  file: funicular_box.txt  # made once by generate: {count: 40, radius: 0.4, solid_fraction: 0.57, seed: 3}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.01
  bridge_force: table
  bridge_gap: 0.05
time: {dt: 1, steps: 5}
output: {every: 1}
