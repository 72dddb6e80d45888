# A small triaxial test (chapter Sec. 4.4, scaled down for the test suite): about 500 grains
# (R in [0.9, 1.1], rho = 1) grown by frictionless Contact Dynamics to solid fraction 0.60 in a
# cube of edge 15, closed by six frictionless walls: the four lateral walls hold sigma_3 = 1, the
# bottom is fixed and the top moves down at the strain rate 1e-3 (v_w / L_z, so the inertial
# number I = 1e-3 R sqrt(rho / sigma_3) = 1e-3). 400 steps of 0.05 = 2 % axial strain.
# The domain leaves the lateral walls room to move out (they may also leave it: docs/SCENES.md).
name: triaxial_small
domain: {min: [-1.5, -1.5, 0], max: [16.5, 16.5, 15]}
particles:
  density: 1
  generate: {count: 500, radius: 0.6, radius_max: 0.73, solid_fraction: 0.57, seed: 4,
             region_min: [0, 0, 0], region_max: [15, 15, 15]}
walls:
  - {name: x0, point: [0, 0, 0], normal: [1, 0, 0], stress: 1, friction: 0}
  - {name: x1, point: [15, 0, 0], normal: [-1, 0, 0], stress: 1, friction: 0}
  - {name: y0, point: [0, 0, 0], normal: [0, 1, 0], stress: 1, friction: 0}
  - {name: y1, point: [0, 15, 0], normal: [0, -1, 0], stress: 1, friction: 0}
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1], friction: 0}
  - {name: top, point: [0, 0, 15], normal: [0, 0, -1], strain_rate: 1e-3, friction: 0}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 500}
time: {dt: 0.05, steps: 400}
output: {every: 20}
