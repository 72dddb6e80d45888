"""Accuracy presets (`accuracy: fast | balanced | reference`) and the dt bound
(`time.max_step_displacement`), through the executable:

* `wetcd check` and scene.resolved.yaml say what each governed key resolved to and why;
* a short dry deposition runs under fast and under reference with the preset's solver;
* the dt bound reports a free-falling grain that moves too far per step: the series column
  step_displacement is the analytic |v| dt / R = n g dt^2 / R of step n, displacement_exceeded
  counts the steps over the bound, the progress line warns, and nothing is clamped (the grain
  ends where implicit Euler puts it);
* bad values are refused with exit 1 naming the key.
"""
import csv
import math

import h5py
import pytest

from pendular_scenes import run_ok

DEPOSITION = """\
name: presets_deposition
domain: {min: [0, 0, 0], max: [6, 6, 12], periodic: [x, y]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 40, radius: 0.5, radius_max: 0.55, seed: 2, region_min: [0, 0, 0], region_max: [6, 6, 6]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
time: {dt: 0.02, steps: 60}
output: {every: 20}
"""

# One grain falling from rest: after step n its velocity is n g dt (predict adds g dt, nothing
# acts against it), so the step moves it |v| dt / R = n g dt^2 / R. dt is chosen so that no
# bound below sits on a step exactly (0.4 / (g dt^2 / R) = 86.8, 0.25 / ... = 54.25,
# 0.05 / ... = 10.85), and so that the grain stays inside the ghost layer's reach (2 dt |v| below
# half a radius up to step 108).
G, DT, R, Z0, STEPS, EVERY = 1.0, 0.048, 0.5, 15.0, 105, 35
FALL = f"""\
name: fall
domain: {{min: [0, 0, 0], max: [4, 4, 16]}}
gravity: [0, 0, -{G}]
particles:
  density: 1
  list: [[2, 2, {Z0}, {R}]]
time: {{dt: {DT}, steps: {STEPS}}}
output: {{every: {EVERY}}}
"""


def read_rows(out):
    with (out / "series.csv").open() as f:
        return list(csv.DictReader(f))


def preset_lines(text):
    return [line for line in text.splitlines() if line.startswith("#   ")]


def test_check_prints_each_governed_key_with_its_source(run_wetcd, tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(DEPOSITION + "accuracy: fast\nsolver: {tolerance: 1e-7}\n")
    rc, out, err = run_wetcd(["check", scene])
    assert rc == 0, err
    assert "# accuracy: fast" in out
    lines = preset_lines(out)
    assert "#   solver.tolerance = 1e-7 (explicit)" in lines
    assert "#   solver.max_iterations = 200 (preset fast)" in lines
    assert "#   liquid.bridge_force = closed_form (preset fast)" in lines
    assert "#   time.max_step_displacement = 0.4 (preset fast)" in lines
    # --set wins too, and a scene without accuracy reports the defaults (= balanced)
    rc, out, _ = run_wetcd(["check", scene, "--set", "accuracy=null", "--set", "solver.max_iterations=7"])
    assert rc == 0
    assert "# accuracy: balanced" in out
    assert "#   solver.max_iterations = 7 (explicit)" in preset_lines(out)
    assert "#   solver.criterion = impulse_change (default)" in preset_lines(out)
    assert "#   liquid.delaunay_tolerance = 1e-6 (default)" in preset_lines(out)


@pytest.mark.parametrize("preset,cap,criterion", [("fast", 200, "impulse_change"), ("reference", 5000, "violation")])
def test_short_deposition_runs_under_the_preset(run_wetcd, tmp_path, preset, cap, criterion):
    scene = tmp_path / "dep.yaml"
    scene.write_text(DEPOSITION + f"accuracy: {preset}\n")
    out = tmp_path / preset
    run_ok(run_wetcd, ["run", scene, "--output", out])
    resolved = (out / "scene.resolved.yaml").read_text()
    assert f"#   solver.max_iterations = {cap} (preset {preset})" in preset_lines(resolved)
    assert f"#   solver.criterion = {criterion} (" in resolved
    rows = read_rows(out)
    assert [int(r["step"]) for r in rows] == [0, 20, 40, 60]
    for r in rows[1:]:
        assert all(math.isfinite(float(v)) for k, v in r.items())
        assert int(r["iterations"]) <= cap
    last = rows[-1]
    assert int(last["contacts"]) + int(last["wall_contacts"]) > 0  # the grains reached the floor
    if preset == "reference":
        # stopped on the violation criterion (default violation_tolerance 1e-6), never capped
        assert all(int(r["capped_steps"]) == 0 for r in rows)
        assert all(float(r["constraint_violation"]) <= 1e-6 for r in rows)


def run_fall(run_wetcd, tmp_path, name, *sets):
    scene = tmp_path / "fall.yaml"
    scene.write_text(FALL)
    out = tmp_path / name
    args = ["run", scene, "--output", out]
    for s in sets:
        args += ["--set", s]
    stdout = run_ok(run_wetcd, args)
    return read_rows(out), stdout, out


def expected_exceeded(bound, row_step):
    """Steps n in (row_step - EVERY, row_step] with n g dt^2 / R > bound."""
    return sum(1 for n in range(row_step - EVERY + 1, row_step + 1) if n * G * DT * DT / R > bound)


@pytest.mark.parametrize("preset,bound", [("fast", 0.4), ("balanced", 0.25), ("reference", 0.05)])
def test_dt_bound_reports_a_fast_falling_grain(run_wetcd, tmp_path, preset, bound):
    rows, stdout, out = run_fall(run_wetcd, tmp_path, preset, f"accuracy={preset}")
    assert (out / "scene.resolved.yaml").read_text().count(f"time.max_step_displacement = {bound} (preset") == (
        0 if preset == "balanced" else 1)
    for r in rows[1:]:
        n = int(r["step"])
        # analytic n g dt^2 / R; the velocity is n rounded additions of g dt (relative 1e-13)
        assert float(r["step_displacement"]) == pytest.approx(n * G * DT * DT / R, rel=1e-12)
        assert int(r["displacement_exceeded"]) == expected_exceeded(bound, n), (preset, n)
    assert int(rows[-1]["displacement_exceeded"]) > 0
    assert "time.max_step_displacement" in stdout and "WARNING" in stdout
    # reported, not clamped: implicit Euler's z_n = z0 - g dt^2 n (n + 1) / 2
    with h5py.File(out / f"checkpoint_{STEPS:08d}.h5", "r") as f:
        z = f["particles/position"][0, 2]
    assert z == pytest.approx(Z0 - G * DT * DT * STEPS * (STEPS + 1) / 2, rel=1e-12)


def test_dt_bound_is_quiet_below_it_and_an_explicit_bound_wins(run_wetcd, tmp_path):
    rows, stdout, _ = run_fall(run_wetcd, tmp_path, "loose", "accuracy=reference", "time.max_step_displacement=0.49")
    assert all(int(r["displacement_exceeded"]) == 0 for r in rows)
    assert "max_step_displacement" not in stdout
    assert float(rows[-1]["step_displacement"]) == pytest.approx(STEPS * G * DT * DT / R, rel=1e-12)


@pytest.mark.parametrize("setting,key,expected", [
    ("accuracy=turbo", "accuracy", "one of fast, balanced, reference"),
    ("time.max_step_displacement=-0.1", "time.max_step_displacement", "> 0"),
])
def test_bad_preset_values_are_refused(run_wetcd, tmp_path, setting, key, expected):
    scene = tmp_path / "fall.yaml"
    scene.write_text(FALL)
    out = tmp_path / "out"
    for command in (["check", scene], ["run", scene, "--output", out]):
        rc, _, err = run_wetcd([*command, "--set", setting])
        assert rc == 1, err
        assert f"key '{key}'" in err and expected in err and str(scene) in err, err
    assert not out.exists()


def test_a_restart_between_rows_continues_the_count(run_wetcd, tmp_path):
    # checkpoints every 50 steps: the one of step 50 (between the rows at 35 and 70) carries the
    # 15 steps over the bound since the row of step 35 (root attribute displacement_exceeded); a
    # restart from it in a copy of the output directory writes the same rows
    rows, _, whole = run_fall(run_wetcd, tmp_path, "whole", "accuracy=reference", "output.checkpoint_every=50")
    with h5py.File(whole / "checkpoint_00000050.h5", "r") as f:
        assert f.attrs["displacement_exceeded"] == 15
    out = tmp_path / "restarted"
    out.mkdir()
    for name in ("series.csv", "checkpoint_00000050.h5"):
        (out / name).write_bytes((whole / name).read_bytes())
    run_ok(run_wetcd, ["run", tmp_path / "fall.yaml", "--output", out, "--set", "accuracy=reference",
                       "--set", "output.checkpoint_every=50", "--restart", out / "checkpoint_00000050.h5"])
    again = read_rows(out)
    assert [r["step"] for r in again] == [r["step"] for r in rows]
    for a, b in zip(rows, again):
        assert (a["displacement_exceeded"], a["step_displacement"]) == (b["displacement_exceeded"],
                                                                        b["step_displacement"]), a["step"]
    assert int(rows[2]["displacement_exceeded"]) == expected_exceeded(0.05, 70) == 35
