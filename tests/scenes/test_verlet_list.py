"""contact.verlet_skin > 0: the contacts come from a Verlet list (pairs within the search margin
plus the skin, rebuilt when a grain may have moved more than half the skin, when grains change rank
or ghost layer, and after checkpoint steps) instead of a linked-cell search every step. The filter
repeats the search's tests and arithmetic in its order, so the run must be the full search's bit
for bit: every physics column of the series (kinetic energy, floor force, contacts, sweeps ...)
and every dataset of the final checkpoint. That is stronger than the issue's "the same physics
within the solver tolerance" (a pair the list missed would change the forces at the solver's
tolerance level or more, not at the last bit). Checked on the deposition of input/deposition.yaml
(2000 grains falling onto a floor: the margin grows with the speed, so the rebuilds come ever
more often) on 1 and 2 ranks, on the pendular shear cell (bridges enter the solve beyond the
margin; rough walls; a stress lid) on 1 rank, and on a small pour whose 2 ranks repartition
(METIS every 20 steps) and migrate grains. The rebuilds must be fewer than the steps (else the
list was never used) and, at skin 0, one per step."""
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from pendular_scenes import run_on_ranks
from wetcd_post.series import read_series

REPO = Path(__file__).resolve().parents[2]
MPIRUN = shutil.which("mpirun")
# columns that are not the physics: clocks, counters from the start of a run, the searches
NOT_PHYSICS = {"wall_seconds", "migrated", "neighbour_rebuilds"}

POUR = """\
name: pour
domain: {min: [0, 0, 0], max: [10, 10, 16], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 300, radius: 0.5, radius_max: 0.6, seed: 2, region_min: [0, 0, 4], region_max: [10, 10, 12]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.4}
solver: {tolerance: 1e-4, max_iterations: 200}
parallel: {rebalance_every: 20, imbalance_threshold: 1.05}
time: {dt: 0.02, steps: 100}
output: {every: 10}
"""


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def run(exe, ranks, scene, out, steps, skin):
    run_on_ranks(exe, ranks, ["run", scene, "--output", out, "--set", f"time.steps={steps}",
                              "--set", "output.every=10", "--set", "output.snapshot_every=0",
                              "--set", f"contact.verlet_skin={skin}"])
    return read_series(out), datasets(out / f"checkpoint_{steps:08d}.h5")


def assert_same_run(full, listed, what):
    (sa, ca), (sb, cb) = full, listed
    assert sorted(sa) == sorted(sb)
    for column in sa:
        if column not in NOT_PHYSICS:
            assert sa[column].tobytes() == sb[column].tobytes(), f"{what}: series column {column}"
    assert sorted(ca) == sorted(cb)
    for name in ca:
        assert np.array_equal(ca[name], cb[name]), f"{what}: checkpoint /{name}"


def compare_skins(exe, ranks, scene, steps, skins, tmp_path):
    full = run(exe, ranks, scene, tmp_path / "skin0", steps, 0)
    assert (full[0]["neighbour_rebuilds"][1:] == 10).all()  # a search every step
    rebuilds = {}
    for skin in skins:
        listed = run(exe, ranks, scene, tmp_path / f"skin{skin}", steps, skin)
        assert_same_run(full, listed, f"skin {skin} on {ranks} ranks")
        rebuilds[skin] = int(listed[0]["neighbour_rebuilds"].sum())
        assert 1 <= rebuilds[skin] < steps, rebuilds
    return full, rebuilds


@pytest.mark.parametrize("ranks", [1, 2])
def test_deposition_with_a_verlet_list_is_the_full_search(wetcd_exe, ranks, tmp_path):
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    full, rebuilds = compare_skins(wetcd_exe, ranks, REPO / "input" / "deposition.yaml", 40, [0.2, 1.0], tmp_path)
    assert full[0]["wall.floor.force"][-1] > 0  # grains rest on the floor: its force is compared
    assert rebuilds[1.0] <= rebuilds[0.2]  # a larger skin lasts longer


def test_pendular_shear_with_a_verlet_list_is_the_full_search(wetcd_exe, tmp_path):
    full, _ = compare_skins(wetcd_exe, 1, REPO / "tests" / "scenes" / "shear_cell_small.yaml", 60, [0.3], tmp_path)
    assert full[0]["bridges"][-1] > 0


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")
def test_repartitioned_pour_with_a_verlet_list_is_the_full_search(wetcd_exe, tmp_path):
    scene = tmp_path / "pour.yaml"
    scene.write_text(POUR)
    full, _ = compare_skins(wetcd_exe, 2, scene, 100, [0.4], tmp_path)
    assert full[0]["migrated"][-1] > 0, "no grain changed rank: the rebuild on migration was not exercised"


def test_a_restart_may_change_the_skin(wetcd_exe, tmp_path):
    # contact.verlet_skin is left out of the physics fingerprint (it changes when pairs are
    # searched, not which): a skin-0 checkpoint continues with a skin, bit for bit as without
    scene = REPO / "input" / "deposition.yaml"
    common = ["--set", "output.every=10", "--set", "output.checkpoint_every=10", "--set", "output.snapshot_every=0"]
    run_on_ranks(wetcd_exe, 1, ["run", scene, "--output", tmp_path / "whole", "--set", "time.steps=20", *common])
    run_on_ranks(wetcd_exe, 1, ["run", scene, "--output", tmp_path / "split", "--set", "time.steps=10", *common])
    run_on_ranks(wetcd_exe, 1, ["run", scene, "--output", tmp_path / "split", "--set", "time.steps=20", *common,
                                "--set", "contact.verlet_skin=0.5",
                                "--restart", tmp_path / "split" / "checkpoint_00000010.h5"])
    a = datasets(tmp_path / "whole" / "checkpoint_00000020.h5")
    b = datasets(tmp_path / "split" / "checkpoint_00000020.h5")
    assert sorted(a) == sorted(b)
    for name in a:
        assert np.array_equal(a[name], b[name]), name
    rebuilds = read_series(tmp_path / "split")["neighbour_rebuilds"]
    assert rebuilds[-1] < 10  # the restarted half used the list
