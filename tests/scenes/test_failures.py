"""Runtime failure (exit 2) writes a last checkpoint of the step that failed, which restarts;
PETSc options pass through to PETSc."""
import h5py
import numpy as np

FAILING = """\
name: failing
domain: {min: [0, 0, 0], max: [10, 10, 10]}
particles:
  density: 1
  list: [[2, 5, 5, 0.5], [8, 5, 5, 0.5, 1e300, 0, 0]]
time: {dt: 1e10, steps: 10}
output: {every: 1}
"""


def test_overflow_is_a_runtime_failure_with_a_checkpoint(run_wetcd, tmp_path):
    scene = tmp_path / "failing.yaml"
    scene.write_text(FAILING)
    out = tmp_path / "out"
    rc, stdout, err = run_wetcd(["run", scene, "--output", out])
    assert rc == 2, (rc, err)
    assert "runtime failure" in err and "checkpoint of step 0 written" in err
    cp = out / "checkpoint_00000000.h5"
    assert cp.is_file(), list(out.iterdir())
    with h5py.File(cp, "r") as f:
        assert int(f.attrs["step"]) == 0
        pos = f["particles/position"][()]
        assert np.isfinite(pos).all()
        assert np.array_equal(pos, [[2, 5, 5], [8, 5, 5]])
    assert (out / "profile.json").is_file()
    # the checkpoint restarts (and fails the same way: the input is what overflows)
    rc, _, err = run_wetcd(["run", scene, "--output", out, "--restart", cp])
    assert rc == 2, err


def test_petsc_options_reach_petsc(run_wetcd, tmp_path):
    scene = tmp_path / "ok.yaml"
    scene.write_text(FAILING.replace("1e300", "0").replace("1e10", "0.01"))
    rc, stdout, err = run_wetcd(["run", scene, "--output", tmp_path / "ok", "-log_view"])
    assert rc == 0, err
    assert "PETSc Performance Summary" in stdout
    for stage in ("predict", "neighbour_search", "contact_solve", "integrate"):
        assert stage in stdout, stage
