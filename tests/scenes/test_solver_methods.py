"""solver.method (nlgs, nncg, apgd), solver.relaxation and solver.warm_start in whole runs: bad
values are refused (exit 1, the key named); on 2 ranks a method is bitwise repeatable and agrees
with 1 rank.

The agreement test is a simple cubic lattice of 6 x 6 x 6 grains (R = 0.5, density 1) at rest
on a floor in a box periodic along x and y, just touching: every step's solution holds every grain
at rest and the floor carries the weight, N m g = 216 (4/3 pi 0.125) = 113.097. Each solve runs to
a constraint violation of 1e-11 (a length per step over R: a contact's velocity error of at most
1e-11 R / dt = 5e-10; up to six contacts stack below a grain, so its velocity is off by at most
about 3e-9). The floor impulse misses the weight's by the grains' momentum, sum m dv, so by at
most dv_max / (g dt) = 3e-5 relative; the floor force is compared with the weight to 1e-6 relative
(that bound is far from reached: the errors do not all add up) and the grains' speeds with 1e-7,
on 1 and on 2 ranks, and the two rank counts with each other to the same bounds.
"""
import math
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from test_bad_input import assert_bad_input, base_scene, write_scene
from wetcd_post.series import read_series
from wetcd_post.snapshot import read_snapshot

MPIRUN = shutil.which("mpirun")

BAD = [
    ("method_unknown", {"method": "cg"}, "solver.method"),
    ("relaxation_two", {"relaxation": 2.0}, "solver.relaxation"),
    ("relaxation_zero", {"relaxation": 0.0}, "solver.relaxation"),
    ("relaxation_text", {"relaxation": "fast"}, "solver.relaxation"),
    ("warm_start_text", {"warm_start": "sometimes"}, "solver.warm_start"),
]


@pytest.mark.parametrize("case,solver,key", BAD, ids=[b[0] for b in BAD])
def test_bad_solver_values_are_refused(case, solver, key, tmp_path, run_wetcd):
    scene = base_scene()
    scene["solver"] = solver
    path = write_scene(tmp_path / f"{case}.yaml", scene)
    out_dir = tmp_path / f"out_{case}"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir], cwd=tmp_path)
    assert_bad_input(case, rc, out, err, path, out_dir, tmp_path, [key])


@pytest.mark.parametrize("solver", [{"method": "nncg", "relaxation": 1.3}, {"method": "apgd"},
                                    {"warm_start": False}])
def test_good_solver_values_run(solver, tmp_path, run_wetcd):
    scene = base_scene()
    scene["solver"] = solver
    path = write_scene(tmp_path / "good.yaml", scene)
    rc, out, err = run_wetcd(["run", path, "--output", tmp_path / "out"], cwd=tmp_path)
    assert rc == 0, err


LATTICE = """\
name: lattice
domain: {{min: [0, 0, 0], max: [6, 6, 10], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  list: {grains}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
contact: {{friction: 0.3}}
solver: {{method: {method}, criterion: violation, violation_tolerance: 1e-11, check_every: 1, max_iterations: 20000}}
time: {{dt: 0.01, steps: 3}}
output: {{every: 1}}
"""
WEIGHT = 216 * 4 / 3 * math.pi * 0.5**3


def lattice_scene(path, method):
    grains = [[0.5 + i, 0.5 + j, 0.5 + k, 0.5] for i in range(6) for j in range(6) for k in range(6)]
    path.write_text(LATTICE.format(grains=grains, method=method))
    return path


def mpirun(n, args):
    proc = subprocess.run([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(n), *map(str, args)],
                          capture_output=True, text=True, timeout=900, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, (n, proc.stdout[-1000:], proc.stderr[-2000:])


def datasets(path):
    with h5py.File(path, "r") as f:
        return {f"{g}/{k}": f[g][k][()] for g in ("particles", "contacts", "wall_contacts", "walls") for k in f[g]}


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")
@pytest.mark.parametrize("method", ["nncg", "apgd"])
def test_two_ranks_bitwise_and_agree_with_one(method, wetcd_exe, tmp_path):
    scene = lattice_scene(tmp_path / "lattice.yaml", method)
    runs = {}
    for name, ranks in (("one", 1), ("a", 2), ("b", 2)):
        mpirun(ranks, [wetcd_exe, "run", scene, "--output", tmp_path / name])
        runs[name] = read_series(tmp_path / name)
    a, b = datasets(tmp_path / "a" / "checkpoint_00000003.h5"), datasets(tmp_path / "b" / "checkpoint_00000003.h5")
    for name in a:
        assert np.array_equal(a[name], b[name]), name
    snaps = {}
    for name in ("one", "a"):
        s = runs[name]
        floor = np.asarray(s["wall.floor.force"][1:])
        assert np.all(np.abs(floor / WEIGHT - 1) < 1e-6), (name, floor)
        assert np.all(np.asarray(s["constraint_violation"][1:]) <= 1e-11), name
        snap = read_snapshot(tmp_path / name / "snap_00000003.h5")
        order = np.argsort(snap.particles.id)
        snaps[name] = snap.particles.velocity[order]
        assert np.abs(snaps[name]).max() < 1e-7, name
    assert np.abs(snaps["one"] - snaps["a"]).max() < 1e-7
    assert abs(runs["one"]["wall.floor.force"][-1] - runs["a"]["wall.floor.force"][-1]) < 1e-6 * WEIGHT
