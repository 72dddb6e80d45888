# Haines jumps (chapter Sec. 4.2, Fig. 16): liquid injected at a constant flux at one point of
# the morphology packing (input/morphology.yaml: 2000 fixed grains, R = 1, solid fraction 0.57,
# periodic, theta = 5 deg, Wc = 0.001 in bridges). The body the injection point feeds grows from
# a bridge through a trimer into a cluster; its Laplace pressure (series column
# pressure_source_body) drops at each pore or throat it fills, less as the cluster grows. The film
# flux (omega = 0.01) carries liquid to the neighbouring bodies meanwhile; the injection (0.2 R^3
# per step, 200 R^3 in all: Wc from 0.001 to 0.033) is fast against it.
#
#   build/wetcd run input/haines.yaml                 (or: sbatch jobs/haines.sbatch)
#   .venv/bin/python -m wetcd_post haines out/haines  Fig. 16 (PNG), the jumps listed
name: haines
domain: {min: [0, 0, 0], max: [24.5, 24.5, 24.5], periodic: [x, y, z]}
particles:
  density: 1
  fixed: true
  generate: {count: 2000, radius: 0.5, solid_fraction: 0.57, seed: 3}
time: {dt: 1, steps: 1000}
output: {every: 2, snapshot_every: 250, checkpoint_every: 250}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.001
  bridge_force: table
  bridge_gap: 0.05
  source: {kind: injection, rate: 0.2, point: [12.25, 12.25, 12.25]}
