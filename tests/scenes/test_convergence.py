"""The NLGS stopping test (issue 16): the relative impulse change of one sweep passes a stalled
solve; the constraint violation (solver.criterion: violation, series column
constraint_violation) does not.

The scene is a column of N = 40 equal grains (R = 0.5, rho = 1) standing on a floor, touching
(gap 0) and at rest, under g = 1, dt = 0.01, default sweep order. One step is solved: its exact
solution brings every grain to rest, so contact k from the bottom carries (N - k) m g dt and the
floor force is the column's weight N m g, to the round-off. Gauss-Seidel carries load along a
chain of N contacts slowly (about N^2 sweeps), and each sweep changes the impulses by little: the
relative impulse change falls below 1e-3 after a few hundred sweeps while the floor still
carries only about 70 % of the weight. The violation criterion keeps sweeping until the floor
force is the weight within 0.1 %.
"""
import math
from pathlib import Path

import h5py
import pytest

from wetcd_post.series import read_series

N, R, DT = 40, 0.5, 0.01
WEIGHT = N * 4.0 / 3.0 * math.pi * R**3  # rho = 1, g = 1
BUDGET = 20000  # solver.max_iterations of column_40.yaml
COLUMN = Path(__file__).with_name("column_40.yaml")  # the scene above, one step, a row a step


def run_column(run_wetcd, tmp_path, name, *sets, steps=1, every=1):
    out = tmp_path / name
    args = ["run", COLUMN, "--output", out, "--set", f"time.steps={steps}", "--set", f"output.every={every}"]
    for s in sets:
        args += ["--set", s]
    rc, stdout, err = run_wetcd(args)
    assert rc == 0, f"exit {rc}\n{stdout[-2000:]}\n{err[-2000:]}"
    return read_series(out), stdout


def test_impulse_change_passes_a_stalled_column_the_violation_does_not(run_wetcd, tmp_path):
    # the old test at tolerance 1e-3: declared converged long before the budget, not capped
    old, _ = run_column(run_wetcd, tmp_path, "impulse", "solver.criterion=impulse_change", "solver.tolerance=1e-3")
    # the new one at 1e-8 R of interpenetration or forbidden slip per step, same budget
    new, _ = run_column(run_wetcd, tmp_path, "violation", "solver.criterion=violation",
                        "solver.violation_tolerance=1e-8")
    old_error = old["wall.floor.force"][-1] / WEIGHT - 1
    new_error = new["wall.floor.force"][-1] / WEIGHT - 1
    print(f"impulse_change 1e-3: {old['iterations'][-1]:.0f} sweeps, residual {old['residual'][-1]:.2e}, "
          f"violation {old['constraint_violation'][-1]:.2e}, floor force / weight - 1 = {old_error:.3e}")
    print(f"violation 1e-8: {new['iterations'][-1]:.0f} sweeps, residual {new['residual'][-1]:.2e}, "
          f"violation {new['constraint_violation'][-1]:.2e}, floor force / weight - 1 = {new_error:.3e}")
    # the old criterion stops early and is satisfied (no capped step) ...
    assert old["residual"][-1] <= 1e-3
    assert old["iterations"][-1] < BUDGET / 10
    assert old["capped_steps"][-1] == 0
    # ... with a solve far from the solution: the floor misses more than 10 % of the weight, and
    # the violation measure sees it (the column still sinks: above 1e-6 R per step)
    assert old_error < -0.1
    assert old["constraint_violation"][-1] > 1e-6
    # the new criterion sweeps on (more than 5 times as many sweeps, within the same budget) and
    # the floor carries the weight within 0.1 %
    assert new["constraint_violation"][-1] <= 1e-8
    assert new["capped_steps"][-1] == 0
    assert 5 * old["iterations"][-1] < new["iterations"][-1] < BUDGET
    assert abs(new_error) < 1e-3
    # the checks fall every solver.check_every sweeps (default 10)
    assert new["iterations"][-1] % 10 == 0


def test_capped_steps_are_counted_and_the_progress_line_warns(run_wetcd, tmp_path):
    # 20 steps at a budget of 50 sweeps and 1e-8: most steps end at the cap (the column sinks and
    # bounces; a step whose contacts have opened meets the criterion early).
    sets = ["solver.criterion=violation", "solver.violation_tolerance=1e-8", "solver.max_iterations=50"]
    each, _ = run_column(run_wetcd, tmp_path, "each", *sets, steps=20, every=1)
    capped = (each["iterations"] == 50) & (each["constraint_violation"] > 1e-8)
    assert list(each["capped_steps"][1:]) == list(capped[1:].astype(float))
    assert capped.sum() >= 10
    # rows every 5 steps: the same run (output does not change the physics), capped_steps sums
    # the steps since the previous row, and a row's progress line warns when they are at least
    # 10 % of those steps (here: at least 1 of 5)
    rows, stdout = run_column(run_wetcd, tmp_path, "every5", *sets, steps=20, every=5)
    assert list(rows["step"]) == [0, 5, 10, 15, 20]
    counts = ("capped_steps", "displacement_exceeded", "neighbour_rebuilds")  # since the previous row
    for name in rows:
        if name != "wall_seconds" and name not in counts:
            assert list(rows[name]) == list(each[name][::5]), name
    for name in counts:
        per_step = each[name]
        assert list(rows[name]) == [0] + [per_step[k - 4:k + 1].sum() for k in (5, 10, 15, 20)], name
    expected = [0] + [capped[k - 4:k + 1].sum() for k in (5, 10, 15, 20)]
    assert list(rows["capped_steps"]) == expected
    assert list(rows["neighbour_rebuilds"][1:]) == [5, 5, 5, 5]  # no Verlet list: a search every step
    lines = [l for l in stdout.splitlines() if l.startswith("step ")]
    assert len(lines) == 4
    for line, c in zip(lines, expected[1:]):
        assert (f"WARNING: {c} of 5 steps capped at solver.max_iterations=50 without meeting criterion violation"
                in line) == (c >= 1), line
    # the old criterion at its default tolerance (1e-5) and the same budget: capped too
    old, _ = run_column(run_wetcd, tmp_path, "capped_old", "solver.max_iterations=50", steps=20, every=5)
    assert old["capped_steps"][1:].sum() >= 10
    # a loose old tolerance is met: no capped step, no warning
    loose, stdout = run_column(run_wetcd, tmp_path, "loose", "solver.tolerance=1e-1", steps=20, every=5)
    assert list(loose["capped_steps"]) == [0, 0, 0, 0, 0]
    assert "WARNING" not in stdout


def test_a_restart_between_rows_continues_capped_steps(run_wetcd, tmp_path):
    # rows every 5 steps, checkpoints every 7: the checkpoint of step 7 carries the 2 steps since
    # the row of step 5 (root attribute capped_steps); a restart from it in a copy of the output
    # directory writes the same rows, capped_steps included
    sets = ["solver.criterion=violation", "solver.violation_tolerance=1e-8", "solver.max_iterations=50",
            "output.checkpoint_every=7"]
    whole, _ = run_column(run_wetcd, tmp_path, "whole", *sets, steps=20, every=5)
    assert whole["capped_steps"][1:].sum() >= 10
    with h5py.File(tmp_path / "whole" / "checkpoint_00000007.h5", "r") as f:
        assert 0 < f.attrs["capped_steps"] <= 2  # so the restart must carry it to match
    out = tmp_path / "restarted"
    out.mkdir()
    for name in ("series.csv", "checkpoint_00000007.h5"):
        (out / name).write_bytes((tmp_path / "whole" / name).read_bytes())
    args = ["run", COLUMN, "--output", out, "--restart", out / "checkpoint_00000007.h5",
            "--set", "time.steps=20", "--set", "output.every=5"]
    for s in sets:
        args += ["--set", s]
    rc, stdout, err = run_wetcd(args)
    assert rc == 0, err
    restarted = read_series(out)
    for name in whole:
        if name not in ("wall_seconds", "migrated"):
            assert whole[name].tobytes() == restarted[name].tobytes(), name


@pytest.mark.parametrize("key, value, expect", [
    ("solver.criterion", "residual", "one of impulse_change, violation"),
    ("solver.violation_tolerance", "0", "> 0"),
    ("solver.violation_tolerance", "-1e-6", "> 0"),
    ("solver.check_every", "0", ">= 1"),
    ("solver.check_every", "2.5", "whole number"),
])
def test_bad_solver_keys_are_refused(run_wetcd, tmp_path, key, value, expect):
    out = tmp_path / "out"
    rc, stdout, err = run_wetcd(["run", COLUMN, "--output", out, "--set", f"{key}={value}"])
    assert rc == 1, (rc, stdout, err)
    assert f"'{key}'" in err and expect in err, err
    assert not out.exists()
