# The triaxial preparation of the chapter's Sec. 4.4 as a protocol, scaled down for the tests:
# the 500 grains of triaxial_small.yaml (grown frictionless to solid fraction 0.57 in a cube of
# edge 15), compacted by six frictionless stress walls at sigma = 1 with mu = 0 until the solid
# fraction reaches 0.5715 (in this small box the compaction stalled at 0.5722 over 2000 steps),
# given mu = 0.3 for 20 steps, then compressed: the bottom wall stops, the
# top wall moves at the strain rate 1e-3 (I = 1e-3) and the four lateral walls keep sigma_3 = 1,
# with the strains counted from there, until 0.5 % axial strain.
name: triaxial_protocol
domain: {min: [-1.5, -1.5, -1.5], max: [16.5, 16.5, 16.5]}
particles:
  density: 1
  generate: {count: 500, radius: 0.6, radius_max: 0.73, solid_fraction: 0.57, seed: 4,
             region_min: [0, 0, 0], region_max: [15, 15, 15]}
walls:
  - {name: x0, point: [0, 0, 0], normal: [1, 0, 0], stress: 1, friction: 0}
  - {name: x1, point: [15, 0, 0], normal: [-1, 0, 0], stress: 1, friction: 0}
  - {name: y0, point: [0, 0, 0], normal: [0, 1, 0], stress: 1, friction: 0}
  - {name: y1, point: [0, 15, 0], normal: [0, -1, 0], stress: 1, friction: 0}
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1], stress: 1, friction: 0}
  - {name: top, point: [0, 0, 15], normal: [0, 0, -1], stress: 1, friction: 0}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 500}
time: {dt: 0.05, steps: 1000}
output: {every: 20}
protocol:
  - name: compact
    set: {contact.friction: 0}
    until: {solid_fraction: 0.5715}
  - name: friction
    set: {contact.friction: 0.3}
    until: {steps: 20}
  - name: compress
    set: {walls.bottom.stress: ~, walls.top.stress: ~, walls.top.strain_rate: 1e-3}
    zero_strain: true
    until: {axial_strain: 0.005}
