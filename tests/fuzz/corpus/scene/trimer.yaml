# Trimer formation and decay (chapter Sec. 4.2, Fig. 13a; Melnikov et al. 2016): three fixed
# grains of radius R = 1 in mutual contact, contact angle 5 deg, gamma = 1. Liquid condenses on
# the three bridges until they touch and fill the throat between them (criterion i1, the
# pressure drops from P_max); evaporated again (a restart with a negative rate, see
# jobs/trimer_sweep.sbatch), the trimer drains (d1) at P_min and leaves three bridges.
#
#   build/wetcd run input/trimer.yaml                                   condensation, 1600 steps
#   build/wetcd run input/trimer.yaml --restart out/trimer/checkpoint_00001600.h5 \
#       --set time.steps=3600 --set liquid.source.rate=-1e-4             evaporation
#   .venv/bin/python -m wetcd_post trimer out/trimer                     Fig. 13a (PNG)
#
# Two small grains far above and below the triangle close the pore network (it needs four
# points that are not coplanar); they hold no bridge and take no part (their gaussian film is
# 3e-9 of the liquid).
name: trimer
domain: {min: [-6, -6, -6], max: [6, 6, 6]}
particles:
  density: 1
  fixed: true
  list:
    - [0, 0, 0, 1]
    - [1.7320508075688772, 1, 0, 1]
    - [1.7320508075688772, -1, 0, 1]
    - [1.1547005383792515, 0, 4, 0.1]
    - [1.1547005383792515, 0, -4, 0.1]
time: {dt: 1, steps: 1600}
output: {every: 1, checkpoint_every: 1600}
liquid:
  model: funicular
  contact_angle: 5
  bridge_force: table
  # 0.03 R^3 of film on each of the three grains at z = 0: a bridge of 0.03 R^3 on each contact
  profile: gaussian
  gaussian_amplitude: 0.03
  gaussian_center: 0
  gaussian_width: 1
  # one gap of the sweep (jobs/trimer_sweep.sbatch) is spanned by the initial bridge
  bridge_gap: 0
  source: {kind: condensation, rate: 1.0e-4}
