"""wetcd under mpirun: one rank runs a scene like the plain executable does (bit for bit);
more ranks are refused with exit code 1 until the decomposition across ranks exists."""
import shutil
import subprocess

import numpy as np
import pytest

from wetcd_post.snapshot import read_snapshot

SCENE = """\
name: mpi
domain: {min: [0, 0, 0], max: [8, 8, 16], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 100, radius: 0.5, seed: 2, region_max: [8, 8, 8]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
time: {dt: 0.02, steps: 50}
output: {every: 10}
"""

MPIRUN = shutil.which("mpirun")


def mpirun(n, args):
    return subprocess.run([MPIRUN, "--oversubscribe", "--allow-run-as-root", "-n", str(n), *map(str, args)],
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")
def test_one_rank_under_mpirun_matches_the_plain_run(wetcd_exe, run_wetcd, tmp_path):
    scene = tmp_path / "mpi.yaml"
    scene.write_text(SCENE)
    rc, out, err = run_wetcd(["run", scene, "--output", tmp_path / "plain"])
    assert rc == 0, err
    proc = mpirun(1, [wetcd_exe, "run", scene, "--output", tmp_path / "mpi"])
    assert proc.returncode == 0, proc.stderr
    a = read_snapshot(tmp_path / "plain" / "snap_00000050.h5")
    b = read_snapshot(tmp_path / "mpi" / "snap_00000050.h5")
    assert np.array_equal(a.particles.position, b.particles.position)
    assert len(a.contacts) > 0


@pytest.mark.skipif(MPIRUN is None, reason="mpirun not installed")
def test_two_ranks_are_refused_cleanly(wetcd_exe, tmp_path):
    scene = tmp_path / "mpi.yaml"
    scene.write_text(SCENE)
    proc = mpirun(2, [wetcd_exe, "run", scene, "--output", tmp_path / "two"])
    assert proc.returncode == 1, (proc.returncode, proc.stderr)
    assert "one rank" in proc.stderr
    assert not (tmp_path / "two").exists()
