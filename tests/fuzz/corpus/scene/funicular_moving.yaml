# Funicular liquid on moving grains (docs/FUNICULAR.md, "Moving grains"): 400 grains of radius
# R = 1 grown to solid fraction 0.57 in a fully periodic box, frictional, no gravity, wetted at
# Wc = 0.08 (bridges and clusters at the start). The capillary forces of bridges, menisci and
# filled pores pull the grains together; the pore network follows them and is rebuilt once no
# longer Delaunay, with the liquid carried over.
name: funicular_moving
domain: {min: [0, 0, 0], max: [13.4, 13.4, 13.4], periodic: [x, y, z]}
particles:
  density: 1
  generate: {count: 400, radius: 0.5, solid_fraction: 0.57, seed: 5}
contact: {friction: 0.3}
time: {dt: 0.05, steps: 200}
output: {every: 10, snapshot_every: 100, checkpoint_every: 100}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.08
  bridge_force: table
  bridge_gap: 0.05
