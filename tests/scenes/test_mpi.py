"""wetcd across ranks (mpirun -n 1, 2, 3, oversubscribed): grains migrate between ranks without
being lost or duplicated, a rank count gives bitwise the same run twice and the same
continuation after a restart, a checkpoint of 2 ranks restarts on 1 and 3, and SIGUSR1 to
mpirun checkpoints on all ranks (exit 3)."""
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from wetcd_post.series import read_series
from wetcd_post.snapshot import read_snapshot

MPIRUN = shutil.which("mpirun")
pytestmark = pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")

SCENE = """\
name: mpi
domain: {{min: [0, 0, 0], max: [10, 10, 16], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {{count: 300, radius: 0.5, radius_max: 0.6, seed: 2, region_min: [0, 0, 4], region_max: [10, 10, 12]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
contact: {{friction: 0.4}}
solver: {{tolerance: 1e-4, max_iterations: 200}}
parallel: {{rebalance_every: 20, imbalance_threshold: 1.05}}
time: {{dt: 0.02, steps: {steps}}}
output: {{every: 10, checkpoint_every: 100}}
"""


def mpirun(n, args, **kw):
    # A guard against hangs, not a speed test: 3 ranks oversubscribed on 2 cores next to the other
    # scene tests (the pore-network tests among them) took more than 600 s once.
    return subprocess.run([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(n), *map(str, args)],
                          capture_output=True, text=True, timeout=1500, stdin=subprocess.DEVNULL, **kw)


def run(wetcd_exe, n, scene, out, *extra):
    proc = mpirun(n, [wetcd_exe, "run", scene, "--output", out, *extra])
    assert proc.returncode == 0, (n, proc.stdout[-1000:], proc.stderr[-2000:])


def datasets(path):
    with h5py.File(path, "r") as f:
        return {f"{g}/{k}": f[g][k][()] for g in ("particles", "contacts", "wall_contacts", "walls") for k in f[g]}


@pytest.fixture()
def scene(tmp_path):
    path = tmp_path / "mpi.yaml"
    path.write_text(SCENE.format(steps=200))
    return path


@pytest.mark.parametrize("ranks", [1, 2, 3])
def test_ids_survive_migration(wetcd_exe, scene, tmp_path, ranks):
    out = tmp_path / f"r{ranks}"
    run(wetcd_exe, ranks, scene, out)
    s = read_series(out)
    snap = read_snapshot(out / "snap_00000200.h5")
    assert np.array_equal(snap.particles.id, np.arange(300, dtype=np.uint64))  # each id exactly once
    assert s["step"][-1] == 200
    if ranks > 1:
        assert s["migrated"][-1] > 0, "no grain crossed a rank boundary: the test would prove nothing"
    else:
        assert s["migrated"][-1] == 0
    # the file layout does not depend on the rank count
    assert snap.ranks == ranks
    assert len(snap.contacts) > 100


def test_same_rank_count_is_bitwise_reproducible_and_restarts_bitwise(wetcd_exe, scene, tmp_path):
    run(wetcd_exe, 2, scene, tmp_path / "a")
    run(wetcd_exe, 2, scene, tmp_path / "b")
    a, b = datasets(tmp_path / "a" / "checkpoint_00000200.h5"), datasets(tmp_path / "b" / "checkpoint_00000200.h5")
    for name in a:
        assert np.array_equal(a[name], b[name]), name
    run(wetcd_exe, 2, scene, tmp_path / "a", "--restart", tmp_path / "a" / "checkpoint_00000100.h5")
    c = datasets(tmp_path / "a" / "checkpoint_00000200.h5")
    for name in a:
        assert np.array_equal(a[name], c[name]), f"restart on 2 ranks: {name}"


@pytest.mark.parametrize("ranks", [1, 3])
def test_checkpoint_of_two_ranks_restarts_on_other_counts(wetcd_exe, scene, tmp_path, ranks):
    run(wetcd_exe, 2, scene, tmp_path / "two")
    out = tmp_path / f"on{ranks}"
    run(wetcd_exe, ranks, scene, out, "--restart", tmp_path / "two" / "checkpoint_00000100.h5")
    mine = read_snapshot(out / "snap_00000200.h5")
    theirs = read_snapshot(tmp_path / "two" / "snap_00000200.h5")
    assert np.array_equal(mine.particles.id, theirs.particles.id)
    # Different rank counts sum the impulses in another order; the pour is chaotic, so grains
    # part ways individually, but the packing they form agrees: mean height within 2 %.
    za, zb = mine.particles.position[:, 2].mean(), theirs.particles.position[:, 2].mean()
    assert abs(za - zb) < 0.02 * zb, (za, zb)


def test_sigusr1_to_mpirun_checkpoints_every_rank(wetcd_exe, tmp_path):
    scene = tmp_path / "long.yaml"
    scene.write_text(SCENE.format(steps=100000))
    out = tmp_path / "sig"
    proc = subprocess.Popen([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", "2", str(wetcd_exe), "run",
                             str(scene), "--output", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, stdin=subprocess.DEVNULL)
    deadline = time.time() + 300
    for line in proc.stdout:
        if line.startswith("step 30/"):
            break
        assert time.time() < deadline
    proc.send_signal(signal.SIGUSR1)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, (proc.returncode, err[-2000:])
    checkpoints = sorted(out.glob("checkpoint_*.h5"))
    assert checkpoints, list(out.iterdir())
    with h5py.File(checkpoints[-1], "r") as f:
        step = int(f.attrs["step"])
        assert int(f.attrs["ranks"]) == 2
        assert f["particles/id"].shape == (300,)
    short = tmp_path / "short.yaml"
    short.write_text(SCENE.format(steps=step + 20))
    run(wetcd_exe, 2, short, out, "--restart", checkpoints[-1])
    assert read_series(out)["step"][-1] == step + 20


def test_truncated_or_killed_checkpoint_is_refused_and_the_previous_one_restarts(wetcd_exe, scene, tmp_path):
    out = tmp_path / "cp"
    run(wetcd_exe, 2, scene, out)
    good = out / "checkpoint_00000200.h5"
    data = good.read_bytes()
    broken = {
        "truncated": out / "checkpoint_00000300.h5",
        "killed while writing": out / "checkpoint_00000400.h5.tmp",  # what a killed writer leaves
    }
    broken["truncated"].write_bytes(data[: len(data) // 2])
    broken["killed while writing"].write_bytes(data[: len(data) // 3])
    for what, path in broken.items():
        proc = mpirun(2, [wetcd_exe, "run", scene, "--output", out, "--restart", path])
        assert proc.returncode == 1, (what, proc.returncode, proc.stderr[-1500:])
        assert str(path) in proc.stderr, (what, proc.stderr[-1500:])
    # the previous checkpoint still restarts and continues bit for bit
    before = datasets(good)
    run(wetcd_exe, 2, scene, out, "--restart", out / "checkpoint_00000100.h5")
    after = datasets(good)
    for name in before:
        assert np.array_equal(before[name], after[name]), name


def test_deposition_of_5000_agrees_on_1_2_3_ranks(wetcd_exe, repo_root, tmp_path):
    """5000 spheres poured (input/deposition_5000.yaml, tolerance 1e-4, 800 steps) on 1, 2 and 3
    ranks. Bounds: the floor force (mean of the last 5 series rows) equals the weight within 1 %
    on every rank count (at tolerance 1e-4 one step's force is good to a few 1e-3); the kinetic
    energy history peaks at the same output time with peak values within 2 %; the packing's
    mean height agrees within 1 %. Grain-by-grain positions are not compared: the pour is
    chaotic and different rank counts add impulses in different orders."""
    scene = repo_root / "input" / "deposition_5000.yaml"
    results = {}
    for ranks in (1, 2, 3):
        out = tmp_path / f"r{ranks}"
        run(wetcd_exe, ranks, scene, out)
        s = read_series(out)
        snap = read_snapshot(out / "snap_00000800.h5")
        assert np.array_equal(snap.particles.id, np.arange(5000, dtype=np.uint64))
        weight = (4.0 / 3.0 * np.pi * snap.particles.radius**3).sum()
        floor = s["wall.floor.force"][-5:].mean()
        assert abs(floor - weight) < 0.01 * weight, (ranks, floor, weight)
        peak = int(np.argmax(s["kinetic_energy"]))
        results[ranks] = (s["time"][peak], s["kinetic_energy"][peak], snap.particles.position[:, 2].mean())
    t1, k1, z1 = results[1]
    for ranks in (2, 3):
        t, k, z = results[ranks]
        assert t == t1, (ranks, t, t1)
        assert abs(k - k1) < 0.02 * k1, (ranks, k, k1)
        assert abs(z - z1) < 0.01 * z1, (ranks, z, z1)


@pytest.mark.parametrize("ranks", [2, 3])
def test_a_packing_rank_0_cannot_generate_is_refused_on_every_rank(wetcd_exe, tmp_path, ranks):
    """Rank 0 generates a packing alone and sends it (the others sleep meanwhile): where it cannot
    place the grains, every rank stops with exit 1 and the message is printed once, not a hang
    of the ranks waiting for the packing."""
    path = tmp_path / "crowded.yaml"
    path.write_text("name: crowded\ndomain: {min: [0, 0, 0], max: [4, 4, 4]}\n"
                    "particles: {density: 1, generate: {count: 2000, radius: 0.5, seed: 1}}\n"
                    "time: {dt: 0.01, steps: 2}\n")
    proc = mpirun(ranks, [wetcd_exe, "run", path, "--output", tmp_path / "out"])
    assert proc.returncode == 1, (proc.stdout[-1000:], proc.stderr[-2000:])
    assert proc.stderr.count("random sequential addition placed only") == 1, proc.stderr
    assert "key 'particles.generate'" in proc.stderr
