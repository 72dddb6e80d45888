# The triaxial benchmark against YADE (bench/triaxial_vs_yade.py, issue 15): 2000 grains
# (rho = 1, radii placed uniform in [1, 2] and grown by one factor to solid fraction 0.55) in a
# cube of edge 38.5, closed by six frictionless walls of mass 2500 (about one layer of grains on
# a face). The protocol:
#   compact:  mu = 0, all six walls hold sigma_3 = 1, until the solid fraction reaches 0.6;
#   friction: mu = 0.3 for 50 steps;
#   compress: the bottom stops, the top moves at the strain rate 5.7e-4 (v_w / L_z), the four
#             lateral walls keep sigma_3; strains from here, to 20 % axial strain.
# The inertial number I = 5.7e-4 * R_mean * sqrt(rho / sigma_3) = 8.6e-4 (R_mean about 1.5 after
# the growth), that of the run the issue reports.
name: triaxial_2000
domain: {min: [-6, -6, -6], max: [45, 45, 45]}
particles:
  density: 1
  generate: {count: 2000, radius: 1.0, radius_max: 2.0, solid_fraction: 0.55, seed: 1,
             region_min: [0, 0, 0], region_max: [38.5, 38.5, 38.5]}
walls:
  - {name: x0, point: [0, 0, 0], normal: [1, 0, 0], stress: 1, mass: 2500, friction: 0}
  - {name: x1, point: [38.5, 0, 0], normal: [-1, 0, 0], stress: 1, mass: 2500, friction: 0}
  - {name: y0, point: [0, 0, 0], normal: [0, 1, 0], stress: 1, mass: 2500, friction: 0}
  - {name: y1, point: [0, 38.5, 0], normal: [0, -1, 0], stress: 1, mass: 2500, friction: 0}
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1], stress: 1, mass: 2500, friction: 0}
  - {name: top, point: [0, 0, 38.5], normal: [0, 0, -1], stress: 1, mass: 2500, friction: 0}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 1000}
time: {dt: 0.5, steps: 20000}
output: {every: 10, checkpoint_every: 0, snapshot_every: 0}
protocol:
  - name: compact
    set: {contact.friction: 0}
    until: {solid_fraction: 0.6}
  - name: friction
    set: {contact.friction: 0.3}
    until: {steps: 50}
  - name: compress
    set: {walls.bottom.stress: null, walls.bottom.mass: null, walls.top.stress: null, walls.top.mass: null,
          walls.top.strain_rate: 5.7e-4}
    zero_strain: true
    until: {axial_strain: 0.2}
