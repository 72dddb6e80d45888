# YADE side of bench/triaxial_vs_yade.py (run by it: yade -n -x -j 1 bench/yade_triaxial.py ARGS).
#
# The soft-sphere (Cundall-Strack) version of the wetcd triaxial benchmark, in the same
# dimensionless units: rho = 1, radii uniform in [r_min, 2 r_min] with r_min = 1, confining
# stress sigma_3 = 1, six frictionless walls, grain friction 0.3 in the deviatoric phase.
#   preparation: a random cloud (solid fraction 0.3) in a cube, compacted frictionless by the
#                six walls of TriaxialStressController (stress control on all axes, the radii
#                kept, as in wetcd) until they carry sigma_3 and the unbalanced force is small;
#   compression: friction 0.3, the lateral walls hold sigma_3, the top and bottom approach at the
#                axial strain rate RATE (the same inertial number I = RATE * R_mean * sqrt(rho /
#                sigma_3) as the wetcd run), to the axial strain STRAIN.
# The contact stiffness is set by Young's modulus E (kn = 2 E R1 R2 / (R1 + R2), about E R): at
# E / sigma_3 = 1e4 a contact under the mean wall stress overlaps by about 1e-4 of a diameter,
# the order of the rigid wetcd solve's tolerance.
# Writes a CSV (axial strain (compression > 0), volumetric strain (V - V0) / V0 (dilation > 0),
# sigma_1, sigma_3 (compression > 0)) and a JSON summary.
import argparse
import json
import math
import sys
import time

from yade import O, pack, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, FrictMat,
                          GlobalStiffnessTimeStepper, Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
                          InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator, TriaxialStressController)
from yade.minieigenHP import Vector3

ap = argparse.ArgumentParser()
ap.add_argument("--count", type=int, default=2000)
ap.add_argument("--rate", type=float, default=5.7e-4, help="axial strain rate (1/time)")
ap.add_argument("--strain", type=float, default=0.2)
ap.add_argument("--young", type=float, default=1e4, help="E in units of sigma_3")
ap.add_argument("--damping", type=float, default=0.2, help="NewtonIntegrator's numerical damping")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--csv", required=True)
ap.add_argument("--json", required=True)
args = ap.parse_args(sys.argv[1:])

SIGMA3 = 1.0
FRICTION = 0.3
t_start = time.perf_counter()

O.materials.append(FrictMat(young=args.young, poisson=0.5, frictionAngle=0.0, density=1.0, label="grains"))
O.materials.append(FrictMat(young=args.young, poisson=0.5, frictionAngle=0.0, density=0.0, label="walls"))
# a loose cloud (solid fraction about 0.3) in a cube, compacted by the walls
mean_r3 = (2.0**4 - 1.0) / 4.0  # <r^3> for r uniform in [1, 2]
edge = (args.count * 4.0 / 3.0 * math.pi * mean_r3 / 0.3) ** (1.0 / 3.0)
low, high = Vector3(0, 0, 0), Vector3(edge, edge, edge)
O.bodies.append(utils.aabbWalls([low, high], thickness=0, material="walls"))
cloud = pack.SpherePack()
cloud.makeCloud(low, high, rMean=1.5, rRelFuzz=1.0 / 3.0, num=args.count, seed=args.seed)
O.bodies.append([utils.sphere(c, r, material="grains") for c, r in cloud])

triax = TriaxialStressController(thickness=0, stressMask=7, internalCompaction=False)
triax.goal1 = triax.goal2 = triax.goal3 = -SIGMA3  # YADE: stresses > 0 in tension
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    GlobalStiffnessTimeStepper(active=1, timeStepUpdateInterval=100, timestepSafetyCoefficient=0.8),
    triax,
    NewtonIntegrator(damping=args.damping),
]
while True:
    O.run(1000, True)
    if utils.unbalancedForce() < 1e-3 and abs(-SIGMA3 - triax.meanStress) / SIGMA3 < 1e-3:
        break
grain_volume = sum(4.0 / 3.0 * math.pi * b.shape.radius**3 for b in O.bodies if b.dynamic)
prepared_fraction = grain_volume / (triax.width * triax.height * triax.depth)
t_prepared = time.perf_counter()
steps_prepared = O.iter

# compression: x and y hold sigma_3 (bits 1 and 2), z is strain controlled
utils.setContactFriction(math.atan(FRICTION))
triax.stressMask = 3
triax.goal3 = -args.rate
# strains from the start of the compression (the controller's own count from the cloud's box)
width0, height0, depth0 = triax.width, triax.height, triax.depth
volume0 = width0 * height0 * depth0
rows = []
axial = 0.0
while axial < args.strain:
    O.run(200, True)
    axial = 1.0 - triax.depth / depth0  # compression > 0, as in wetcd's series
    # YADE's names: left/right bound x, bottom/top y, back/front z (the axis compressed here)
    sigma_1 = -triax.stress(triax.wall_front_id)[2]
    sigma_3 = -0.5 * (triax.stress(triax.wall_right_id)[0] + triax.stress(triax.wall_top_id)[1])
    volumetric = triax.width * triax.height * triax.depth / volume0 - 1.0  # dilation > 0, as wetcd
    rows.append((axial, volumetric, sigma_1, sigma_3))
t_end = time.perf_counter()

with open(args.csv, "w") as f:
    f.write("axial_strain,volumetric_strain,sigma_1,sigma_3\n")
    for r in rows:
        f.write(",".join(f"{v:.9g}" for v in r) + "\n")
with open(args.json, "w") as f:
    json.dump({"code": "yade", "grains": args.count, "young": args.young, "rate": args.rate,
               "prepared_solid_fraction": prepared_fraction, "preparation_seconds": t_prepared - t_start,
               "preparation_steps": steps_prepared, "compression_seconds": t_end - t_prepared,
               "compression_steps": O.iter - steps_prepared, "dt": O.dt}, f, indent=1)
