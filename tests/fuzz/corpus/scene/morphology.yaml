# Morphology statistics of liquid clusters (chapter Sec. 4.2, Figs. 14-15): 2000 fixed grains
# of radius R = 1 (grown to solid fraction 0.57 in a fully periodic box), contact angle 5 deg,
# liquid condensed from Wc = 0.001 (bridges between grains closer than 0.05 R) to Wc = 0.2.
#
#   build/wetcd run input/morphology.yaml             (or: sbatch jobs/morphology.sbatch)
#   .venv/bin/python -m wetcd_post morphology out/morphology    Figs. 15a-b (PNG)
#
# Each step condenses 1e-4 of the void (Wc + 1e-4) and relaxes the criteria and the film flux;
# 2000 steps reach Wc = 0.2.
name: morphology
domain: {min: [0, 0, 0], max: [24.5, 24.5, 24.5], periodic: [x, y, z]}
particles:
  density: 1
  fixed: true
  generate: {count: 2000, radius: 0.5, solid_fraction: 0.57, seed: 3}
time: {dt: 1, steps: 2000}
output: {every: 10, snapshot_every: 200, checkpoint_every: 200}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.001
  bridge_force: table
  bridge_gap: 0.05
  # void 6300 R^3 (box 14706 minus 2000 grains of R = 1): 1e-4 of it per step
  source: {kind: condensation, rate: 0.63, until_content: 0.2}
