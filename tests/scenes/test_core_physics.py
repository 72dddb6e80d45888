"""Scene-level validation of the dry Contact Dynamics core (issue 2, tests 4, 6, 7).

Each test runs a scene of input/ through the wetcd executable and asserts numbers against
analytic values (weight, requested solid fraction) or against another run (bitwise restart).
"""
import math

import h5py
import numpy as np
import pytest
from scipy.spatial import cKDTree

from wetcd_post.series import read_series
from wetcd_post.snapshot import read_snapshot, list_snapshots


def sphere_volume(r):
    return 4.0 / 3.0 * math.pi * r**3


def run_ok(run_wetcd, args, timeout=600):
    rc, out, err = run_wetcd(args, timeout=timeout)
    assert rc == 0, f"wetcd {' '.join(map(str, args))} exited {rc}\n{out[-2000:]}\n{err[-2000:]}"
    return out


def test_deposition_settles_and_the_floor_carries_the_weight(run_wetcd, repo_root, tmp_path):
    """2000 spheres fall onto a floor (periodic in x, y). The pour runs at tolerance 1e-4; a
    restart with tolerance 1e-7 (solver keys may change on restart) lets the packing come to
    rest. Then the kinetic energy of the grains off the floor is below 1e-8 of the peak, the
    floor force equals the weight within 0.5 %, and no overlap exceeded 1e-3 R at any output
    step. The settling steps are capped at 1000 sweeps (every one of them is: the impulse change
    stalls above 1e-7); measured 2026-12-21 with that cap: off-floor energy 1.3e-15 of the peak,
    largest slip 3.2e-7, floor force / weight - 1 = 1.4e-7, 26 rolling grains (3000 sweeps cost
    three times as much for nothing the bounds can see)."""
    out = tmp_path / "dep"
    scene = repo_root / "input" / "deposition.yaml"
    run_ok(run_wetcd, ["run", scene, "--output", out])
    run_ok(run_wetcd, ["run", scene, "--output", out, "--restart", out / "checkpoint_00002000.h5",
                       "--set", "time.steps=2400", "--set", "solver.tolerance=1e-7",
                       "--set", "solver.max_iterations=1000"])
    s = read_series(out)
    assert s["step"][-1] == 2400
    last = read_snapshot(out / "checkpoint_00002400.h5")
    assert last.step == 2400
    p = last.particles
    mass = 1.0 * sphere_volume(p.radius)  # rho = 1
    weight = mass.sum() * 1.0  # g = 1
    peak = s["kinetic_energy"].max()
    assert peak > 0
    inertia = 0.4 * mass * p.radius**2
    energy = 0.5 * mass * (p.velocity**2).sum(axis=1) + 0.5 * inertia * (p.angular_velocity**2).sum(axis=1)
    # Every grain off the floor is at rest: below 1e-8 of the peak kinetic energy.
    loaded = np.abs(last.wall_contacts.impulse).sum(axis=1) > 0
    on_floor = np.isin(p.id, last.wall_contacts.particle[loaded])
    assert energy[~on_floor].sum() < 1e-8 * peak, (energy[~on_floor].sum(), peak)
    # What energy is left sits in grains of the bottom layer that roll or spin on the flat
    # floor: point contacts with Coulomb friction resist neither rolling nor torsion, so these
    # modes do not dissipate. They must be pure rolling (contact-point velocity
    # v + w x (-R e_z) = 0 to 1e-6 sqrt(gR)) and few.
    slip = p.velocity + np.cross(p.angular_velocity, -p.radius[:, None] * np.array([0.0, 0.0, 1.0]))
    assert np.abs(slip[on_floor]).max() < 1e-6, np.abs(slip[on_floor]).max()
    moving = on_floor & (np.linalg.norm(p.velocity, axis=1) > 1e-6)
    assert moving.sum() < 0.05 * len(p.id), moving.sum()
    floor = s["wall.floor.force"][-1]
    assert abs(floor - weight) < 0.005 * weight, (floor, weight)
    assert s["max_overlap"].max() < 1e-3 * 0.95


def periodic_min_gap(position, radius, box):
    tree = cKDTree(position, boxsize=box)
    pairs = tree.query_pairs(2 * radius.max(), output_type="ndarray")
    d = position[pairs[:, 0]] - position[pairs[:, 1]]
    d -= box * np.round(d / box)
    gap = np.linalg.norm(d, axis=1) - radius[pairs[:, 0]] - radius[pairs[:, 1]]
    return gap.min()


def test_packing_generator_reaches_the_solid_fraction(run_wetcd, repo_root, tmp_path):
    """2000 equal spheres in a fully periodic box grown to solid fraction 0.60: reached within
    0.002, no overlap above 1e-4 R; the same seed gives the same packing bit for bit, another
    seed another packing."""
    scene = repo_root / "input" / "packing.yaml"
    snaps = {}
    for label, seed in (("a", 7), ("b", 7), ("c", 8)):
        out = tmp_path / label
        run_ok(run_wetcd, ["run", scene, "--output", out, "--set", f"particles.generate.seed={seed}"])
        snaps[label] = read_snapshot(list_snapshots(out)[-1])
    a = snaps["a"]
    r = a.particles.radius
    assert len(r) == 2000
    fraction = sphere_volume(r).sum() / 20.0**3
    assert abs(fraction - 0.60) < 0.002, fraction
    gap = periodic_min_gap(a.particles.position % 20.0, r, 20.0)
    assert gap > -1e-4 * r.min(), gap
    assert np.array_equal(a.particles.position, snaps["b"].particles.position)
    assert np.array_equal(a.particles.radius, snaps["b"].particles.radius)
    assert not np.array_equal(a.particles.position, snaps["c"].particles.position)


RESTART_SCENE = """\
name: restart
domain: {{min: [0, 0, 0], max: [12, 12, 30], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {{count: 300, radius: 0.5, radius_max: 0.6, seed: 5, region_max: [12, 12, 10]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
  - {{name: lid, point: [0, 0, 30], normal: [0, 0, -1], stress: 0.01}}
contact: {{friction: 0.4}}
solver: {{tolerance: 1e-6, max_iterations: 300}}
time: {{dt: 0.02, steps: {steps}}}
output: {{every: 10, checkpoint_every: 100}}
"""


def test_restart_continues_bitwise(run_wetcd, tmp_path):
    """200 steps in one run against 100 steps, a restart from the checkpoint, and 100 more:
    particle state, contact impulses, walls and the series agree bit for bit."""
    scene = tmp_path / "restart.yaml"
    scene.write_text(RESTART_SCENE.format(steps=200))
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "whole"])
    first = tmp_path / "first.yaml"
    first.write_text(RESTART_SCENE.format(steps=100))
    run_ok(run_wetcd, ["run", first, "--output", tmp_path / "split"])
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "split",
                       "--restart", tmp_path / "split" / "checkpoint_00000100.h5"])
    whole = h5py.File(tmp_path / "whole" / "checkpoint_00000200.h5", "r")
    split = h5py.File(tmp_path / "split" / "checkpoint_00000200.h5", "r")
    compared = 0
    for group in ("particles", "contacts", "wall_contacts", "walls"):
        for name, data in whole[group].items():
            assert np.array_equal(data[()], split[group][name][()]), f"/{group}/{name} differs"
            compared += 1
    assert compared >= 11
    assert whole["contacts/ids"].shape[0] > 300  # a settled packing, not an empty test
    a, b = read_series(tmp_path / "whole"), read_series(tmp_path / "split")
    for column in a:
        if column != "wall_seconds":
            assert np.array_equal(a[column], b[column]), column


def test_stress_controlled_lid_holds_its_stress(run_wetcd, repo_root, tmp_path):
    """A lid holding sigma = 0.1 on 600 grains (solid fraction 0.60, no gravity): once the lid
    is static its force equals sigma * A within 1 %, and so does the floor's."""
    out = tmp_path / "lid"
    run_ok(run_wetcd, ["run", repo_root / "input" / "stress_lid.yaml", "--output", out])
    s = read_series(out)
    target = 0.1 * 12.0 * 12.0
    # static: the lid moved less than 1e-5 R over the last 200 steps
    lid = s["wall.lid.position"]
    assert abs(lid[-1] - lid[-3]) < 1e-5 * 0.5, lid[-3:]
    for column in ("wall.lid.force", "wall.floor.force"):
        force = s[column][-1]
        assert abs(force - target) < 0.01 * target, (column, force, target)
