# Funicular liquid on moving grains under a stress lid (issue 13, study 4; docs/FUNICULAR.md,
# "Moving grains"): the packing of input/stress_lid.yaml (600 grains of radius 1 at solid
# fraction 0.60 between a fixed floor and a lid at normal stress 0.1, periodic in x and y, no
# gravity), wetted at Wc = 0.05 with contact angle 5 deg: bridges between grains closer than
# 0.05 R and the trimers where two bridges of a grain meet. The liquid's forces (bridges, menisci,
# filled pores) act on the grains; the pore network follows them (the grains' feet on the lid
# move with it) and is triangulated anew, the liquid carried over, once it is no longer Delaunay.
# Walls are dry.
#
#   build/wetcd run input/funicular_lid.yaml            (or: bash jobs/funicular_lid.sbatch)
#   .venv/bin/python -m wetcd_post liquid-balance out/funicular_lid     balance, rebuilds, clusters
name: funicular_lid
domain: {min: [0, 0, 0], max: [12, 12, 20], periodic: [x, y]}
particles:
  density: 1
  generate: {count: 600, radius: 0.5, solid_fraction: 0.60, seed: 11, region_min: [0, 0, 0], region_max: [12, 12, 12]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: lid, point: [0, 0, 12], normal: [0, 0, -1], stress: 0.1}
contact: {friction: 0.3}
solver: {tolerance: 1e-6, max_iterations: 2000}
time: {dt: 0.05, steps: 1000}
output: {every: 10, snapshot_every: 100, checkpoint_every: 500}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.05
  bridge_force: table
  bridge_gap: 0.05
