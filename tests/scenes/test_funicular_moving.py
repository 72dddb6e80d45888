"""The funicular model on moving grains (docs/FUNICULAR.md, "Moving grains";
tests/scenes/funicular_moving.yaml): 400 grains in a periodic box wetted at Wc = 0.08 are pulled
together by their liquid bridges, menisci and filled pores. The liquid is conserved to round-off
through the network's moves and rebuilds, the forces of every liquid body sum to zero (no
momentum appears), the packing comes to rest, and 2 ranks give the same liquid over the first
steps. The restart is in test_restart_bitwise.py."""
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from pendular_scenes import run_on_ranks
from wetcd_post.series import read_series

REPO = Path(__file__).resolve().parents[2]
SCENE = REPO / "tests" / "scenes" / "funicular_moving.yaml"
MPIRUN = shutil.which("mpirun")


@pytest.fixture(scope="module")
def moving(wetcd_exe, tmp_path_factory):
    out = tmp_path_factory.mktemp("funicular_moving") / "out"
    run_on_ranks(wetcd_exe, 1, ["run", SCENE, "--output", out, "--set", "time.steps=100", "--set", "output.every=5",
                                "--set", "output.snapshot_every=100", "--set", "output.checkpoint_every=0"])
    return out


def test_liquid_is_conserved_through_the_rebuilds(moving):
    s = read_series(moving)
    v0 = s["liquid_volume"][0]
    # measured: 1.4e-15 over 100 steps with 12 rebuilds, each changing the liquid by exactly 0
    assert np.max(np.abs(s["liquid_volume"] - v0)) <= 1e-12 * v0
    assert np.sum(s["network_rebuilds"]) >= 3
    assert np.max(np.abs(s["rebuild_liquid_change"])) <= 1e-12 * v0
    assert s["source_volume"][-1] == 0


def test_liquid_bodies_exert_no_net_force_and_the_packing_settles(moving):
    with h5py.File(moving / "snap_00000100.h5", "r") as f:
        v = f["particles/velocity"][()]
        r = f["particles/radius"][()]
    m = 4 / 3 * np.pi * r**3
    momentum = np.linalg.norm((m[:, None] * v).sum(axis=0))
    # Liquid forces are internal: the total momentum stays at round-off (measured 1.7e-13 of
    # the summed |m v|; before each cluster's forces were made to sum to zero the sample drifted,
    # mean velocity 0.059 at step 100).
    assert momentum <= 1e-10 * np.sum(m * np.linalg.norm(v, axis=1))
    s = read_series(moving)
    ke = s["kinetic_energy"]
    assert ke[-1] < 1e-2 * ke.max()  # measured 1.5e-3 at step 100 against 0.63 at step 10 (2.4e-3)
    # The closure takes back a few percent of the pore-body and meniscus forces (measured 0.053
    # to 0.062).
    assert 0 < s["liquid_force_imbalance"][-1] < 0.1
    assert np.all(s["liquid_force"] > 0)


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not found")
def test_two_ranks_agree_over_the_first_steps(wetcd_exe, tmp_path):
    """The liquid is replicated on every rank; the grains follow the block Gauss-Seidel solve,
    which differs between rank counts within its tolerance (and its cap of 1000 sweeps, reached
    on the first steps)."""
    runs = []
    for ranks in (1, 2):
        out = tmp_path / f"r{ranks}"
        run_on_ranks(wetcd_exe, ranks, ["run", SCENE, "--output", out, "--set", "time.steps=20", "--set",
                                        "output.every=2", "--set", "output.snapshot_every=0", "--set",
                                        "output.checkpoint_every=0"])
        runs.append(read_series(out))
    a, b = runs
    for column in ("clusters", "filled_pores", "menisci", "n_trimers", "n_large"):
        assert np.array_equal(a[column], b[column]), column
    assert np.allclose(a["liquid_volume"], b["liquid_volume"], rtol=1e-14, atol=0)
    # measured: up to 3.6e-5 relative over the first 10 steps, 1.2e-4 at step 18, 2.2e-3 at step 20
    first = a["step"] <= 10
    assert np.allclose(a["liquid_force"][first], b["liquid_force"][first], rtol=1e-4, atol=0)
