"""SIGUSR1 / SIGTERM to a running wetcd: a checkpoint is written, the exit code is 3, and a
restart from that checkpoint finishes the scene with the same end state as an uninterrupted run."""
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

SCENE = """\
name: signal
domain: {min: [0, 0, 0], max: [10, 10, 20], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 200, radius: 0.5, seed: 4, region_max: [10, 10, 10]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
solver: {tolerance: 1e-6, max_iterations: 200}
time: {dt: 0.01, steps: 1500}
output: {every: 20}
"""


@pytest.mark.parametrize("sig", [signal.SIGUSR1, signal.SIGTERM])
def test_signal_checkpoints_and_restart_continues(wetcd_exe, run_wetcd, tmp_path, sig):
    scene = tmp_path / "signal.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "out"
    proc = subprocess.Popen([str(wetcd_exe), "run", str(scene), "--output", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    # wait for the first progress lines, then signal
    deadline = time.time() + 120
    for line in proc.stdout:
        if line.startswith("step 100/"):
            break
        assert time.time() < deadline, "no progress line"
    proc.send_signal(sig)
    rest, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, (proc.returncode, err)
    assert "checkpoint written" in err
    checkpoints = sorted(out.glob("checkpoint_*.h5"))
    assert len(checkpoints) == 1
    stopped_at = int(h5py.File(checkpoints[0], "r").attrs["step"])
    assert 100 <= stopped_at < 1500
    assert not list(out.glob("*.tmp"))
    rc, _, err = run_wetcd(["run", scene, "--output", out, "--restart", checkpoints[0]], timeout=600)
    assert rc == 0, err
    rc, _, err = run_wetcd(["run", scene, "--output", tmp_path / "whole"], timeout=600)
    assert rc == 0, err
    a = h5py.File(out / "checkpoint_00001500.h5", "r")
    b = h5py.File(tmp_path / "whole" / "checkpoint_00001500.h5", "r")
    for name in ("position", "velocity", "angular_velocity"):
        assert np.array_equal(a["particles"][name][()], b["particles"][name][()]), name
