# Pressure-controlled imbibition front (chapter Sec. 4.3, Fig. 17): 1750 equal grains, dense
# (solid fraction 0.64), fixed, periodic in x and y between walls at z = 0 and z = 29.6. The
# pore cells touching the top grain layer are tied to a reservoir at P R / gamma = -3; gravity
# adds the hydrostatic pressure rho_l g z (Bond number rho_l g R^2 / gamma = 0.05), so cells
# below the entry layer may sit at a higher pressure than the entry. Grain radius R ~ 1.01.
#   build/wetcd run input/imbibition_front.yaml          (or: sbatch jobs/imbibition_front.sbatch)
#   .venv/bin/python -m wetcd_post imbibition out/imbibition_front
name: imbibition_front
domain: {min: [0, 0, 0], max: [20, 20, 29.6], periodic: [x, y]}
gravity: [0, 0, -0.05]
walls:
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: top, point: [0, 0, 29.6], normal: [0, 0, -1]}
particles:
  density: 1
  fixed: true
  generate: {count: 1750, radius: 0.7, solid_fraction: 0.64, seed: 3}
contact: {friction: 0}
liquid:
  model: pressure
  surface_tension: 1
  contact_angle: 0
  viscosity: 1
  density: 1
  reservoir_pressure: -3
  entry_side: top
time: {dt: 20, steps: 3000}
output: {every: 20, snapshot_every: 750, checkpoint_every: 500}
