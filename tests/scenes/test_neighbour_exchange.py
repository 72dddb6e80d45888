"""Neighbour-only ghost exchanges (issue 19) on 1, 2, 3 and 4 ranks (mpirun, oversubscribed).

The scene is a long channel along x (40 x 2.5 x 2.8, grains of radius 0.5): the bins of the
decomposition are at least 2 r_max + parallel.skin r_max = 1.5 wide, so there is one bin across y
and z and the bins form a chain along x; METIS cuts it into slabs. The checks:
- parallel.exchange: neighbour gives bitwise the same final state and series as all_to_all (the
  reference: every exchange over all ranks) on the same rank count;
- each rank's partners (profile.json per_rank) equal the number of distinct other ranks owning a
  bin next to one of its bins, computed here from the checkpoint's bin ownership (an independent
  computation), so on 3 and 4 ranks some rank has fewer than P - 1;
- the messages each rank sends per sweep are 2 per partner (corrections, then velocities), so
  they follow the partners and not P;
- migrations over all ranks happen only after a (re)partition: one per partition.
"""
import json
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from wetcd_post.series import read_series

MPIRUN = shutil.which("mpirun")
pytestmark = pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")

STEPS = 150  # not a multiple of rebalance_every: a repartition takes effect before the end

SCENE = """\
name: channel
domain: {{min: [0, 0, 0], max: [40, 2.5, 2.8], periodic: [y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {{count: 120, radius: 0.45, radius_max: 0.5, seed: 3, region_min: [0, 0, 0], region_max: [40, 2.5, 2.8]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
  - {{name: left, point: [0, 0, 0], normal: [1, 0, 0]}}
  - {{name: right, point: [40, 0, 0], normal: [-1, 0, 0]}}
contact: {{friction: 0.4}}
solver: {{tolerance: 1e-4, max_iterations: 200}}
parallel: {{rebalance_every: 20, imbalance_threshold: {threshold}, exchange: {exchange}}}
time: {{dt: 0.02, steps: {steps}}}
output: {{every: 10}}
"""


def run(wetcd_exe, ranks, scene, out):
    proc = subprocess.run([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), str(wetcd_exe), "run",
                           str(scene), "--output", str(out)],
                          capture_output=True, text=True, timeout=900, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, (ranks, proc.stdout[-1000:], proc.stderr[-2000:])


def state(path):
    with h5py.File(path, "r") as f:
        return {f"{g}/{k}": f[g][k][()] for g in ("particles", "contacts", "wall_contacts", "walls") for k in f[g]}


def adjacent_owner_counts(owners, ranks):
    """Per rank, the distinct other ranks owning a bin next to one of its bins in a chain of bins."""
    partners = [set() for _ in range(ranks)]
    for b, o in enumerate(owners):
        for q in (b - 1, b + 1):  # the x axis is not periodic
            if 0 <= q < len(owners) and owners[q] != o:
                partners[o].add(int(owners[q]))
    return [len(p) for p in partners]


# fixed: one partition for the whole run; rebalanced: repartitions (threshold 1.01), each
# followed by a migration over all ranks and a new graph.
@pytest.mark.parametrize("threshold", [100, 1.01], ids=["fixed", "rebalanced"])
@pytest.mark.parametrize("ranks", [1, 2, 3, 4])
def test_neighbour_exchange_matches_all_to_all_and_talks_to_neighbours_only(wetcd_exe, tmp_path, ranks, threshold):
    outs = {}
    for exchange in ("neighbour", "all_to_all"):
        scene = tmp_path / f"{exchange}.yaml"
        scene.write_text(SCENE.format(exchange=exchange, steps=STEPS, threshold=threshold))
        outs[exchange] = tmp_path / exchange
        run(wetcd_exe, ranks, scene, outs[exchange])
    final = f"checkpoint_{STEPS:08d}.h5"
    a, b = state(outs["neighbour"] / final), state(outs["all_to_all"] / final)
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), f"{key} differs between neighbour and all_to_all on {ranks} ranks"
    sa, sb = read_series(outs["neighbour"]), read_series(outs["all_to_all"])
    for column in ("kinetic_energy", "iterations", "contacts", "migrated"):
        assert np.array_equal(sa[column], sb[column]), column
    assert len(a["contacts/ids"]) > 50  # a settled bed, so that the comparison compares something

    prof = json.loads((outs["neighbour"] / "profile.json").read_text())
    ref = json.loads((outs["all_to_all"] / "profile.json").read_text())
    per_rank = prof["per_rank"]
    with h5py.File(outs["neighbour"] / final, "r") as f:
        owners = f["decomposition/bin_owner"][()]
    # one bin across y and z: the bin edge is at least 1.5 > 2.8 / 2
    assert len(owners) <= 40 / 1.5
    expected = adjacent_owner_counts(owners, ranks)
    assert per_rank["partners"] == expected, (per_rank["partners"], owners.tolist())
    assert ref["per_rank"]["partners"] == [ranks - 1] * ranks
    if ranks >= 3:
        assert min(per_rank["partners"]) < ranks - 1, "a chain of slabs has end ranks with one partner"
    # The contact solve's velocity exchanges (one after the warm start, one per sweep; none on 1 rank).
    sweeps = per_rank["sweep_exchanges"][0]
    assert per_rank["sweep_exchanges"] == [sweeps] * ranks
    assert sweeps > STEPS if ranks > 1 else sweeps == 0
    # Every exchange sends 2 messages to each partner (corrections, then velocities).
    for r in range(ranks):
        assert ref["per_rank"]["sweep_messages"][r] == 2 * sweeps * (ranks - 1), r
        if threshold == 100:  # one graph for the whole run
            assert per_rank["sweep_messages"][r] == 2 * sweeps * expected[r], r
    if ranks == 1:
        assert per_rank["step_messages"] == [0] and per_rank["sweep_bytes"] == [0]
        return
    # The payload is the same under both routings: only the counts of the all-to-all go further.
    assert per_rank["sweep_bytes"] == ref["per_rank"]["sweep_bytes"]
    assert sum(per_rank["sweep_bytes"]) > 0
    # Global migrations: one after each partition (the initial one and the repartitions), none
    # for a grain that moved past a neighbour's bins.
    assert prof["partitions"] == 1 if threshold == 100 else prof["partitions"] > 1
    assert per_rank["global_migrations"] == [prof["partitions"]] * ranks
