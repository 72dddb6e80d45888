"""A restart continues bit for bit, whatever the solver's tolerance and cap, for every shipped
scene (input/*.yaml), the test-suite scenes (tests/scenes/*.yaml) and the pendular shear scene of
the tests at kappa 0, finite and infinite: N steps in one run, which writes a checkpoint at step
N/2 on its way, against a restart from that checkpoint for the N/2 steps left, on 1 and 2 ranks.
Every dataset of the final checkpoint and every series row after N/2, in every column but the two
that count from the start of each run (wall_seconds, migrated), must be identical. (A restart
into the folder of the run that wrote the checkpoint, with the series carried on, is tested by
test_core_physics and test_pendular_mpi; restarting from the whole run's own checkpoint saves a
third of the runs here, where CI time goes.)

The shear cells stop their contact solve at its cap (100 sweeps, tolerance 1e-3) on most steps;
they failed this test before the glued set of the rough walls was stored in the checkpoint (a
restart recomputed it from the positions, and free grains that had come within glue_depth of the
moving lid were glued too)."""
import os
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from pendular_scenes import run_on_ranks, shear_scene
from wetcd_post.series import read_series

REPO = Path(__file__).resolve().parents[2]
MPIRUN = shutil.which("mpirun")
# The rank counts run (default both): CTest runs the one-rank cases as an entry of their own beside
# the other one-rank tests, and the two-rank ones in their turn of the two-rank runs
# (tests/CMakeLists.txt, RESOURCE_LOCK two_rank_runs).
RANKS = [int(r) for r in os.environ.get("WETCD_RESTART_RANKS", "1,2").split(",")]

# Steps N of each scene: long enough for the lid of the shear cells to compact the sample (a
# free grain comes within glue_depth of it before step N/2), short enough for the suite.
STEPS = {
    "input/deposition.yaml": 40,
    "input/deposition_5000.yaml": 20,
    "input/haines.yaml": 40,
    "input/funicular_lid.yaml": 10,
    "input/imbibition_front.yaml": 10,
    "input/morphology.yaml": 40,
    "input/packing.yaml": 2,
    "input/shear_cell.yaml": 400,
    "input/stress_lid.yaml": 40,
    "input/trimer.yaml": 1600,
    "input/triaxial.yaml": 2,  # (5000 grains grown first: about 30 s a run)
    # funicular liquid condensing in a closed box of six moving walls (the half inside the source)
    "input/triaxial_funicular.yaml": 20,
    "tests/scenes/shear_cell_small.yaml": 400,
    # six walls: stress walls on a box whose areas change, a strain-rate top, strains counted
    # from the walls' initial positions in the checkpoint
    "tests/scenes/triaxial_small.yaml": 40,
    # protocols: the half lies on the end of the first phase (lid) and inside the compaction
    # (triaxial, which then goes through two phase ends; the whole run stops in the compression)
    # moving grains with liquid clusters: the network is rebuilt at the checkpoint of the half
    "tests/scenes/funicular_moving.yaml": 20,
    # the 40-grain column of test_convergence: a solve of many sweeps each step
    "tests/scenes/column_40.yaml": 20,
    "tests/scenes/protocol_lid.yaml": 100,
    # grains between turning cylinders on a split floor (cylinder and annulus walls)
    "tests/scenes/rotating_walls.yaml": 200,
    "tests/scenes/triaxial_protocol.yaml": 200,
}


def shipped_scenes():
    found = sorted(str(p.relative_to(REPO)) for p in [*REPO.glob("input/*.yaml"), *REPO.glob("tests/scenes/*.yaml")])
    missing = [s for s in found if s not in STEPS]
    assert not missing, f"give these scenes a step count in STEPS: {missing}"
    return found


def all_datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
        out["attrs"] = {k: f.attrs[k] for k in f.attrs}
    return out


def assert_restart_is_bitwise(wetcd_exe, ranks, scene, steps, tmp_path, extra=()):
    half = steps // 2
    # no snapshots; a checkpoint at the half and at the end; rows between, one of them at the half
    # (a run ends with a row; the counters of the series count from row to row, and the restart's
    # first row is at the checkpoint's step)
    every = half // 2 if half % 2 == 0 else half
    quiet = ["--set", "output.snapshot_every=0", "--set", f"output.checkpoint_every={half}", "--set", f"output.every={every}",
             *extra]
    whole, split = tmp_path / "whole", tmp_path / "split"
    run_on_ranks(wetcd_exe, ranks, ["run", scene, "--output", whole, "--set", f"time.steps={steps}", *quiet])
    run_on_ranks(wetcd_exe, ranks, ["run", scene, "--output", split, "--set", f"time.steps={steps}", *quiet,
                              "--restart", whole / f"checkpoint_{half:08d}.h5"])
    a = all_datasets(whole / f"checkpoint_{steps:08d}.h5")
    b = all_datasets(split / f"checkpoint_{steps:08d}.h5")
    assert sorted(a) == sorted(b)
    assert "particles/glued_wall" in a
    for name in a:
        if name == "attrs":
            continue
        assert a[name].shape == b[name].shape, f"{scene} on {ranks} ranks: /{name} has another shape"
        assert np.array_equal(a[name], b[name]), f"{scene} on {ranks} ranks: /{name} differs after the restart"
    for key in ("step", "time", "dt", "ranks", "scene_hash"):
        assert a["attrs"][key] == b["attrs"][key], key
    sa, sb = read_series(whole), read_series(split)
    # the rows the restart computed (its first row, at the checkpoint's step, is its start)
    after_a, after_b = sa["step"] > half, sb["step"] > half
    assert after_a.sum() == after_b.sum() >= 1
    assert sorted(sa) == sorted(sb)
    # wall_seconds and migrated count from the start of each run (docs/SCENES.md)
    for column in sa:
        if column not in ("wall_seconds", "migrated"):
            # (bytes: bit for bit, a NaN column such as pressure_source_body included)
            assert sa[column][after_a].tobytes() == sb[column][after_b].tobytes(), \
                f"{scene} on {ranks} ranks: series column {column}"
    return sa


@pytest.mark.parametrize("ranks", RANKS)
@pytest.mark.parametrize("scene", shipped_scenes())
def test_shipped_scene_restarts_bitwise(wetcd_exe, scene, ranks, tmp_path):
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    series = assert_restart_is_bitwise(wetcd_exe, ranks, REPO / scene, STEPS[scene], tmp_path)
    assert series["step"][-1] == STEPS[scene]


@pytest.mark.parametrize("ranks", RANKS)
@pytest.mark.parametrize("kappa", ["0", "1", ".inf"])
def test_capped_pendular_shear_restarts_bitwise(wetcd_exe, kappa, ranks, tmp_path):
    # tolerance 1e-3, at most 50 sweeps: the solve ends at its cap on most steps
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    scene = shear_scene(tmp_path, kappa=kappa, steps=400, count=250)
    series = assert_restart_is_bitwise(wetcd_exe, ranks, scene, 400, tmp_path)
    assert (series["iterations"][1:] == 50).any(), "the solve is meant to end at its cap"


@pytest.mark.parametrize("ranks", RANKS)
def test_violation_criterion_restarts_bitwise(wetcd_exe, ranks, tmp_path):
    # solver.criterion violation (one max-reduction per check across ranks) on the pendular shear
    # cell, whose bridges shift the bounds by their cohesion: checks every 5 sweeps, a tolerance
    # that some steps meet and others end at the 50-sweep cap (capped_steps, a series column)
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    scene = shear_scene(tmp_path, kappa="0", steps=400, count=250)
    scene.write_text(scene.read_text().replace(
        "solver: {tolerance: 1e-3, max_iterations: 50}",
        "solver: {criterion: violation, violation_tolerance: 1e-6, check_every: 5, max_iterations: 50}"))
    assert "criterion: violation" in scene.read_text()
    series = assert_restart_is_bitwise(wetcd_exe, ranks, scene, 400, tmp_path)
    assert (series["capped_steps"][1:] > 0).any() and (series["iterations"][1:] % 5 == 0).all()
    assert (series["constraint_violation"][1:] > 0).all()


@pytest.mark.parametrize("ranks", RANKS)
def test_verlet_list_restarts_bitwise(wetcd_exe, ranks, tmp_path):
    # contact.verlet_skin > 0: the restart starts without a list and searches at its first step, so
    # the whole run rebuilds after each checkpoint step too; neighbour_rebuilds (a series column,
    # compared above) shows that both searched at the same steps
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    series = assert_restart_is_bitwise(wetcd_exe, ranks, REPO / "input" / "deposition.yaml", 40, tmp_path,
                                       ["--set", "contact.verlet_skin=0.3"])
    assert 0 < series["neighbour_rebuilds"][1:].sum() < 40  # the list served some steps
