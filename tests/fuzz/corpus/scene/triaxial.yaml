# Triaxial compression (chapter Sec. 4.4, Figs. 19-20): 5000 grains (rho = 1, radii placed uniform in
# [0.45, 0.55] and grown by one factor, to mean R = 1.0, by frictionless Contact Dynamics to
# solid fraction 0.55 in a cube of edge 34, closed by six frictionless walls. The protocol prepares the sample as the chapter
# does and then compresses it:
#   compact:  mu = 0, all six walls hold the stress sigma_3 = 40 (hydrostatic compression), until
#             the solid fraction reaches 0.6 (edge about 32.8 R);
#   friction: mu = 0.3 for 100 steps, the walls still at sigma_3;
#   compress: the bottom wall stops, the top wall moves at the strain rate 1e-3 (v_w / L_z), the
#             four lateral walls keep sigma_3; the strains count from here, to 20 % axial strain.
# The inertial number I = 1e-3 R sqrt(rho / sigma_3) = 1.6e-4 at sigma_3 = 40 (quasi-static).
# Each stress wall weighs 1000, about one layer of grains on a face (292 grains of mass 4.2): with
# the default (the total grain mass, 21617) the lateral walls swung, sigma_3 = 20 +- 8 (std) and
# q +- 10 over the compression; at 1000 sigma_3 held 20.00 and q varied by 0.9 (docs/TRIAXIAL.md).
# Another confining stress: --set walls.NAME.stress=S for all six walls (jobs/triaxial_sweep.sbatch
# runs sigma_3 = 20, 40, 60 and the liquid contents; python -m wetcd_post triaxial draws Fig. 19).
# Wet samples: --set liquid.model=pendular --set liquid.content=WC (Wc <= 0.024: the liquid is on
# the grains from the start, so bridges also form during the compaction; docs/TRIAXIAL.md).
name: triaxial
domain: {min: [-4, -4, -4], max: [38, 38, 38]}
particles:
  density: 1
  generate: {count: 5000, radius: 0.45, radius_max: 0.55, solid_fraction: 0.55, seed: 1,
             region_min: [0, 0, 0], region_max: [34, 34, 34]}
walls:
  - {name: x0, point: [0, 0, 0], normal: [1, 0, 0], stress: 40, mass: 1000, friction: 0}
  - {name: x1, point: [34, 0, 0], normal: [-1, 0, 0], stress: 40, mass: 1000, friction: 0}
  - {name: y0, point: [0, 0, 0], normal: [0, 1, 0], stress: 40, mass: 1000, friction: 0}
  - {name: y1, point: [0, 34, 0], normal: [0, -1, 0], stress: 40, mass: 1000, friction: 0}
  - {name: bottom, point: [0, 0, 0], normal: [0, 0, 1], stress: 40, mass: 1000, friction: 0}
  - {name: top, point: [0, 0, 34], normal: [0, 0, -1], stress: 40, mass: 1000, friction: 0}
contact: {friction: 0.3}
solver: {tolerance: 1e-4, max_iterations: 500}
time: {dt: 0.05, steps: 10000}
output: {every: 50, checkpoint_every: 500}
protocol:
  - name: compact
    set: {contact.friction: 0}
    until: {solid_fraction: 0.6}
  - name: friction
    set: {contact.friction: 0.3}
    until: {steps: 100}
  - name: compress
    set: {walls.bottom.stress: null, walls.bottom.mass: null, walls.top.stress: null, walls.top.mass: null,
          walls.top.strain_rate: 1e-3}
    zero_strain: true
    until: {axial_strain: 0.2}
