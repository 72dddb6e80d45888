# Plane shear cell of the chapter's Sec. 4.1 (Mani et al.): grains between two rough walls
# (grains glued to them), periodic in x and y, sheared by the lid moving along x while it holds
# the normal stress P. Liquid starts in the films of the grains around mid-height with a
# Gaussian profile and forms bridges where grains touch; under shear the bridges rupture and
# hand their liquid on, so the wet zone spreads.
# Cohesion number eta_coh = F_max / (P R^2), F_max = 2 pi R gamma cos(theta): with R ~ 1 and
# gamma = 1, P = 125 gives eta_coh ~ 0.05 (near 0: stress dominates) and
#   --set walls.1.stress=0.6   gives eta_coh ~ 10 (cohesion dominates; see jobs/shear_cell.sbatch).
name: shear_cell
domain: {min: [0, 0, 0], max: [12, 12, 40], periodic: [x, y]}
particles:
  density: 1
  generate: {count: 900, radius: 0.5, radius_max: 0.55, solid_fraction: 0.55, seed: 5,
             region_min: [0, 0, 0], region_max: [12, 12, 20]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], glue_depth: 0.8}
  - {name: lid, point: [0, 0, 20], normal: [0, 0, -1], stress: 125, velocity: [1, 0, 0], glue_depth: 0.8}
contact: {friction: 0.3}
liquid:
  model: pendular
  profile: gaussian
  gaussian_amplitude: 0.02
  gaussian_center: 10
  gaussian_width: 3
  redistribution: combined
  kappa: 0
solver: {tolerance: 1e-3, max_iterations: 100}
time: {dt: 0.01, steps: 20000}
output: {every: 200, snapshot_every: 1000, checkpoint_every: 5000}
