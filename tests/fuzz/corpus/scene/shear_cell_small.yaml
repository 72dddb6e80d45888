# The plane shear cell of input/shear_cell.yaml scaled down for the test suite (500 grains,
# H = 12, 3000 steps = shear strain 2.5). walls.1.stress = 150 gives eta_coh ~ 0.06.
name: shear_cell_small
domain: {min: [0, 0, 0], max: [10, 10, 30], periodic: [x, y]}
particles:
  density: 1
  generate: {count: 500, radius: 0.5, radius_max: 0.55, solid_fraction: 0.55, seed: 5,
             region_min: [0, 0, 0], region_max: [10, 10, 12]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], glue_depth: 0.8}
  - {name: lid, point: [0, 0, 12], normal: [0, 0, -1], stress: 150, velocity: [1, 0, 0], glue_depth: 0.8}
contact: {friction: 0.3}
liquid:
  model: pendular
  profile: gaussian
  gaussian_amplitude: 0.02
  gaussian_center: 6
  gaussian_width: 2
  redistribution: combined
  kappa: 0
solver: {tolerance: 1e-3, max_iterations: 100}
time: {dt: 0.01, steps: 3000}
output: {every: 100, snapshot_every: 500}
