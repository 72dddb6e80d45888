# Morphology of the liquid during triaxial compression (chapter Sec. 4.4, Fig. 20: Wc = 6 %,
# sigma3 = 40), on the 500-grain sample of the tests, not the chapter's 5000 grains. The
# preparation as the chapter's: the sample compacted dry (tests/scenes/triaxial_protocol.yaml with
# its six walls at stress 40: mu = 0 until solid fraction 0.5715, then mu = 0.3 for 20 steps; the
# grains of that run's phase end, in triaxial_funicular_grains.txt, the walls where it left them),
# then wetted: bridges at Wc = 0.002 between grains closer than 0.05, and liquid condensed up to
# Wc = 0.06 under the six stress walls (phase 'condense'), then compressed (bottom fixed, top at the
# strain rate 1e-3, I = 1e-3 r sqrt(rho / 40) = 1.5e-4 at the mean radius r = 0.969; lateral walls at sigma3 = 40, strains
# counted from there) to 3 % axial strain. Funicular liquid (docs/FUNICULAR.md, Moving grains):
# the walls are dry, and grains that come into contact stay dry.
#
#   nice -n 5 build/wetcd run input/triaxial_funicular.yaml
#   .venv/bin/python -m wetcd_post triaxial --morphology out/triaxial_funicular     (Fig. 20)
name: triaxial_funicular
domain: {min: [-1.5, -1.5, -1.5], max: [16.5, 16.5, 16.5]}
particles:
  density: 1
  file: triaxial_funicular_grains.txt
walls:
  - {name: x0, point: [0.001993454406050612, 0, 0], normal: [1, 0, 0], stress: 40, friction: 0}
  - {name: x1, point: [14.999807396485954, 0, 0], normal: [-1, 0, 0], stress: 40, friction: 0}
  - {name: y0, point: [0, 0.02795744082952118, 0], normal: [0, 1, 0], stress: 40, friction: 0}
  - {name: y1, point: [0, 14.970614630520005, 0], normal: [0, -1, 0], stress: 40, friction: 0}
  - {name: bottom, point: [0, 0, -0.00957236210218512], normal: [0, 0, 1], stress: 40, friction: 0}
  - {name: top, point: [0, 0, 15.010630570986898], normal: [0, 0, -1], stress: 40, friction: 0}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 500}
time: {dt: 0.05, steps: 2000}
output: {every: 10}
liquid:
  model: funicular
  contact_angle: 5
  content: 0.002
  bridge_force: table
  bridge_gap: 0.05
protocol:
  - name: condense
    set: {liquid.source.kind: condensation, liquid.source.rate: 20, liquid.source.until_content: 0.06}
    until: {steps: 150}
  - name: compress
    set: {walls.bottom.stress: ~, walls.top.stress: ~, walls.top.strain_rate: 1e-3}
    zero_strain: true
    until: {axial_strain: 0.03}
