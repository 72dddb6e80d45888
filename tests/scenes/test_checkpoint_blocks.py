"""A restart reads the checkpoint spread over its ranks (issue 19, docs/ARCHITECTURE.md,
"Reading a checkpoint"): rank r of P reads rows [n r / P, n (r + 1) / P) of every table of
/particles, /contacts, /wall_contacts and /bridges (n the table's rows), and every rank the small
rest. The run's profile.json lists each rank's bytes read (per_rank: restart_block_bytes_read,
restart_bytes_read); here they are checked against the block sizes computed from the file's own
dataset shapes with h5py, for checkpoints of 1, 2 and 3 ranks restarted on 1, 2 and 3: a dry
pour (walls, contacts, wall contacts) and a pendular shear cell (bridges, films, glued grains).
The restart must continue as the run that wrote the checkpoint did (same rank count: bitwise,
test_restart_bitwise.py; here each restart must at least finish with every grain once)."""
import json
import subprocess

import h5py
import numpy as np
import pytest

from pendular_scenes import MPIRUN, run_on_ranks, shear_scene

pytestmark = pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")

BLOCK_GROUPS = ("particles", "contacts", "wall_contacts", "bridges")

DRY = """\
name: blocks
domain: {{min: [0, 0, 0], max: [8, 8, 14], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {{count: 200, radius: 0.5, radius_max: 0.6, seed: 3, region_min: [0, 0, 0], region_max: [8, 8, 8]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
contact: {{friction: 0.4}}
solver: {{tolerance: 1e-4, max_iterations: 100}}
time: {{dt: 0.05, steps: {steps}}}
output: {{every: 10, checkpoint_every: 20}}
"""


def block_datasets(path):
    """{name: (rows, bytes per row)} of the tables read in blocks."""
    out = {}
    with h5py.File(path, "r") as f:
        for group in BLOCK_GROUPS:
            if group not in f:
                continue
            for name, d in f[group].items():
                out[f"{group}/{name}"] = (d.shape[0], int(np.prod(d.shape[1:], dtype=np.int64)) * d.dtype.itemsize)
    return out


def expected_block_bytes(tables, ranks):
    """Bytes rank r reads of each table: its rows [n r / P, n (r + 1) / P) times the row's bytes."""
    return [sum((n * (r + 1) // ranks - n * r // ranks) * row for n, row in tables.values()) for r in range(ranks)]


def restart_and_check(wetcd_exe, scene, checkpoint, ranks, out, steps_left):
    run_on_ranks(wetcd_exe, ranks, ["run", scene, "--output", out, "--restart", checkpoint])
    profile = json.loads((out / "profile.json").read_text())
    tables = block_datasets(checkpoint)
    assert tables["particles/id"][0] > 100 and tables["contacts/ids"][0] > 100
    got = profile["per_rank"]["restart_block_bytes_read"]
    assert got == expected_block_bytes(tables, ranks), (ranks, got)
    # together, the ranks read each table once: its size in the file
    assert sum(got) == sum(n * row for n, row in tables.values())
    # and the rest (walls, decomposition) whole on every rank, the same on each
    rest = [total - block for total, block in zip(profile["per_rank"]["restart_bytes_read"], got)]
    assert len(set(rest)) == 1 and rest[0] > 0, rest
    assert profile["steps"] == steps_left
    return tables


@pytest.mark.parametrize("writers", [1, 2, 3])
def test_dry_checkpoint_is_read_in_blocks_on_any_rank_count(wetcd_exe, tmp_path, writers):
    scene = tmp_path / "blocks.yaml"
    scene.write_text(DRY.format(steps=30))
    run_on_ranks(wetcd_exe, writers, ["run", scene, "--output", tmp_path / "w"])
    checkpoint = tmp_path / "w" / "checkpoint_00000020.h5"
    for readers in (1, 2, 3):
        tables = restart_and_check(wetcd_exe, scene, checkpoint, readers, tmp_path / f"r{readers}", 10)
        assert tables["wall_contacts/particle"][0] > 10
        with h5py.File(tmp_path / f"r{readers}" / "checkpoint_00000030.h5", "r") as f:
            assert np.array_equal(f["particles/id"][()], np.arange(200, dtype=np.uint64))


@pytest.mark.parametrize("writers", [1, 2, 3])
def test_pendular_checkpoint_is_read_in_blocks_on_any_rank_count(wetcd_exe, tmp_path, writers):
    scene = shear_scene(tmp_path, rule="combined", kappa="0.002", steps=40)
    common = ["--set", "output.checkpoint_every=20"]
    run_on_ranks(wetcd_exe, writers, ["run", scene, "--output", tmp_path / "w", *common])
    checkpoint = tmp_path / "w" / "checkpoint_00000020.h5"
    for readers in (1, 2, 3):
        out = tmp_path / f"r{readers}"
        run_on_ranks(wetcd_exe, readers, ["run", scene, "--output", out, *common, "--restart", checkpoint])
        profile = json.loads((out / "profile.json").read_text())
        tables = block_datasets(checkpoint)
        assert tables["bridges/ids"][0] > 100
        assert profile["per_rank"]["restart_block_bytes_read"] == expected_block_bytes(tables, readers)
        with h5py.File(out / "checkpoint_00000040.h5", "r") as f, h5py.File(checkpoint, "r") as c:
            assert np.array_equal(f["particles/id"][()], c["particles/id"][()])
            # the glued set is the checkpoint's on every rank count
            assert np.array_equal(f["particles/glued_wall"][()], c["particles/glued_wall"][()])


def test_bad_checkpoint_fails_on_every_rank_count(wetcd_exe, tmp_path):
    """A damaged checkpoint read in blocks is every rank's failure: exit 1 naming the file and
    what is wrong, on 1, 2 and 3 ranks (and no rank left waiting in a collective)."""
    scene = tmp_path / "blocks.yaml"
    scene.write_text(DRY.format(steps=30))
    run_on_ranks(wetcd_exe, 1, ["run", scene, "--output", tmp_path / "w"])
    good = tmp_path / "w" / "checkpoint_00000020.h5"
    bad = {}
    # the last contact names ids beyond the grains' (it lies in the last rank's block): its lower
    # id, or only its upper id, which is checked where that id's row was read
    for case, ids in (("lower", [5000, 5001]), ("upper", [0, 5001])):
        path = tmp_path / f"{case}.h5"
        path.write_bytes(good.read_bytes())
        with h5py.File(path, "r+") as f:
            rows = f["contacts/ids"][()]
            rows[-1] = ids
            f["contacts/ids"][...] = rows
        bad[case] = (path, f"{path}: a contact names particle id {ids[0] if case == 'lower' else ids[1]}, "
                           "which the checkpoint lacks")
    # a table one row short of its group's
    path = tmp_path / "short.h5"
    path.write_bytes(good.read_bytes())
    with h5py.File(path, "r+") as f:
        velocity = f["particles/velocity"][()]
        del f["particles/velocity"]
        f["particles/velocity"] = velocity[:-1]
    bad["short"] = (path, f"checkpoint {path}: dataset /particles/velocity has 199 rows, expected 200")
    for ranks in (1, 2, 3):
        for case, (path, message) in bad.items():
            command = [str(wetcd_exe), "run", str(scene), "--output", str(tmp_path / f"{case}{ranks}"),
                       "--restart", str(path)]
            if ranks > 1:
                command = [MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(ranks), *command]
            proc = subprocess.run(command, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
            assert proc.returncode == 1, (case, ranks, proc.returncode, proc.stderr[-2000:])
            assert message in proc.stderr, (case, ranks, proc.stderr[-2000:])
