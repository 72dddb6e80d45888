# Random sequential addition of 2000 equal spheres in a fully periodic box, then growth of the
# radii with frictionless Contact Dynamics to a solid fraction of 0.60 (chapter Sec. 4).
name: packing
domain: {min: [0, 0, 0], max: [20, 20, 20], periodic: [x, y, z]}
particles:
  density: 1
  generate: {count: 2000, radius: 0.5, solid_fraction: 0.60, seed: 7}
contact: {friction: 0}
time: {dt: 0.01, steps: 1}
output: {every: 1}
