# Extremes (tests/scenes/test_extremes.py): 100 grains grown by the packing generator to a solid
# fraction (--set particles.generate.solid_fraction) in a fully periodic box, then 10 steps of
# frictional Contact Dynamics without gravity: a packing made without overlap stays at rest.
name: extremes_packing
domain: {min: [0, 0, 0], max: [5, 5, 5], periodic: [x, y, z]}
particles:
  density: 1
  generate: {count: 100, radius: 0.3, solid_fraction: 0.3, seed: 7}
contact: {friction: 0.3}
time: {dt: 0.01, steps: 10}
output: {every: 5}
