"""Scene-level tests of the pendular liquid model on one rank (issue 3): two grains pulled apart
against the closed form, liquid conservation under shear for every redistribution rule and
film-flow setting, kappa = 0 and infinite, and the extremes. The 2-rank runs are in
test_pendular_mpi.py."""
import math
from pathlib import Path

import numpy as np
import pytest

from pendular_scenes import (PULL_SCENE, connected_sets, read_liquid, run_ok, shear_scene, snapshots,
                             willett_force, willett_rupture_gap)
from wetcd_post.series import read_series


def test_two_grains_pulled_apart_follow_the_closed_form_and_rupture_at_s_c(run_wetcd, tmp_path):
    """Two touching grains (R = 1, m = 4 pi / 3) fly apart at 0.5 each; a bridge of V = 0.01
    (0.005 from each film) forms at the start. Every step: the recorded force equals Willett's
    F at the step's start gap to 1e-6, and it decelerates each grain by dt F / m (the
    attraction enters Contact Dynamics) to 1e-9. The bridge ruptures in the first step that ends
    beyond s_c, and its liquid returns to the two films in equal halves."""
    scene = tmp_path / "pull.yaml"
    scene.write_text(PULL_SCENE)
    out = tmp_path / "out"
    run_ok(run_wetcd, ["run", scene, "--output", out])
    snaps = snapshots(out)
    V, R, dt, m = 0.01, 1.0, 0.002, 4 * math.pi / 3
    sc = willett_rupture_gap(V, R)
    gap = lambda s: s["position"][1, 0] - s["position"][0, 0] - 2 * R
    compared, ruptured_at = 0, None
    force_errors, dv_errors = [], []
    first = read_snapshot_zero(out)
    previous = first
    for s in snaps:
        if len(s["bridge_volume"]) == 0:
            ruptured_at = s
            break
        assert s["bridge_volume"][0] == pytest.approx(V, rel=1e-14)
        f_expected = willett_force(V, gap(previous), R)
        assert s["bridge_force"][0] == pytest.approx(f_expected, rel=1e-6)
        force_errors.append(s["bridge_force"][0] / f_expected - 1)
        dv = s["velocity"][1, 0] - previous["velocity"][1, 0]
        assert dv == pytest.approx(-dt * s["bridge_force"][0] / m, rel=1e-9)
        dv_errors.append(abs(dv / (-dt * s["bridge_force"][0] / m) - 1))
        previous = s
        compared += 1
    errors = [abs(x) for x in force_errors]
    print(f"pull: {compared} steps, max |F/F_willett - 1| = {max(errors):.2e}, max |dv/(dt F/m) - 1| = {max(dv_errors):.2e}")
    assert compared > 50, compared
    assert ruptured_at is not None, "the bridge never ruptured"
    print(f"pull: s_c = {sc:.6f}, last gap with the bridge {gap(previous):.6f}, first without {gap(ruptured_at):.6f}")
    assert gap(previous) <= sc < gap(ruptured_at), (gap(previous), sc, gap(ruptured_at))
    assert ruptured_at["film"] == pytest.approx([V / 2, V / 2], rel=1e-14)
    series = read_series(out)
    total = series["liquid_volume"]
    assert np.max(np.abs(total - V)) <= 1e-15 * V
    assert series["ruptures"].sum() == 1
    assert series["bridges_formed"].sum() == 0  # the bridge formed at set-up, before the first row
    # every column of a pendular series is documented in docs/SCENES.md
    docs = (Path(__file__).resolve().parents[2] / "docs" / "SCENES.md").read_text()
    header = (out / "series.csv").read_text().splitlines()[0].split(",")
    for column in header:
        assert f"`{column}`" in docs, column


def read_snapshot_zero(out):
    """State at step 0 (the first series row), from the scene: positions and velocities."""
    return {"position": np.array([[-1.0, 0, 0], [1.0, 0, 0]]), "velocity": np.array([[-0.5, 0, 0], [0.5, 0, 0]])}


# Every redistribution rule with kappa = 0, and both film-flow settings with the combined rule.
LIQUID_SETTINGS = [("equal", "0"), ("pressure", "0"), ("distance", "0"), ("combined", "0"),
                   ("combined", "0.002"), ("combined", ".inf")]


def assert_conserved(out, label, min_ruptures=1000):
    """liquid_volume (films + bridges, summed in rank order) stays at its first value to 1e-12
    relative over the run, through thousands of ruptures."""
    s = read_series(out)
    v = s["liquid_volume"]
    drift = np.max(np.abs(v - v[0])) / v[0]
    print(f"{label}: liquid drift {drift:.2e}, ruptures {int(s['ruptures'].sum())}, bridges {int(s['bridges'][-1])}, "
          f"film flow slowed {int(s['film_flow_slowed'].sum())} grain-steps")
    assert drift <= 1e-12, drift
    assert s["ruptures"].sum() >= min_ruptures, s["ruptures"].sum()
    assert np.allclose(s["film_volume"] + s["bridge_volume"], v, rtol=1e-15, atol=0)
    return s


@pytest.mark.parametrize("rule,kappa", LIQUID_SETTINGS)
def test_liquid_volume_is_conserved_under_shear(run_wetcd, tmp_path, rule, kappa):
    """250 grains between two rough walls (glued grains) sheared for 10^4 steps: more than a
    thousand ruptures, liquid volume constant to 1e-12 relative."""
    scene = shear_scene(tmp_path, rule=rule, kappa=kappa)
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "out"])
    s = assert_conserved(tmp_path / "out", f"1 rank, {rule}, kappa {kappa}")
    assert s["bridges"][-1] > 100


def test_infinite_kappa_gives_one_pressure_per_connected_set(run_wetcd, tmp_path):
    """kappa = .inf: after each step the bridges of every connected set of grains share one
    Laplace pressure (here to 1e-9 relative, the Newton iteration stops at 1e-12). V_max is
    raised so that no bridge is capped (a capped bridge leaves the equilibrium)."""
    scene = shear_scene(tmp_path, kappa=".inf", steps=300, snapshot_every=100)
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "out", "--set", "liquid.max_bridge_volume=0.1"])
    checked, worst = 0, 0.0
    for snap in snapshots(tmp_path / "out")[1:]:
        sets = connected_sets(snap["bridge_ids"])
        p = snap["bridge_pressure"]
        assert np.all(np.isfinite(p)) and np.all(p < 0)
        for label in np.unique(sets):
            members = p[sets == label]
            if len(members) > 1:
                spread = np.max(np.abs(members - members[0])) / abs(members[0])
                worst = max(worst, spread)
                assert spread <= 1e-9, members
                checked += len(members)
    print(f"kappa inf: {checked} bridges in sets of 2 or more, largest spread {worst:.2e}")
    assert checked > 500, checked


def test_zero_kappa_changes_bridge_volumes_only_by_formation_and_rupture(run_wetcd, tmp_path):
    """kappa = 0: between two consecutive steps a bridge keeps its volume bitwise unless one of
    its grains lost a bridge (rupture: the liquid goes to the grain's remaining bridges)."""
    scene = shear_scene(tmp_path, kappa="0", steps=150, snapshot_every=1)
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "out", "--set", "liquid.max_bridge_volume=0.1"])
    snaps = snapshots(tmp_path / "out")
    kept, changed = 0, 0
    for a, b in zip(snaps[:-1], snaps[1:]):
        before = {tuple(map(int, k)): v for k, v in zip(a["bridge_ids"], a["bridge_volume"])}
        after = {tuple(map(int, k)): v for k, v in zip(b["bridge_ids"], b["bridge_volume"])}
        lost = {g for pair in set(before) - set(after) for g in pair}
        for pair, v in after.items():
            if pair not in before:
                continue
            if pair[0] in lost or pair[1] in lost:
                changed += v != before[pair]
            else:
                assert v == before[pair], (b["step"], pair, before[pair], v)
                kept += 1
    print(f"kappa 0: {kept} bridge-steps kept their volume bitwise, {changed} changed next to a rupture")
    assert kept > 10000 and changed > 50, (kept, changed)


EXTREMES = [
    ("tiny liquid content", ["liquid.content=1e-9"]),
    ("bridges at V_max", ["liquid.content=0.3"]),
    ("contact angle 0", ["liquid.contact_angle=0"]),
    ("contact angle 60", ["liquid.contact_angle=60"]),
    ("frictionless", ["contact.friction=0"]),
    ("friction 10", ["contact.friction=10"]),
    ("radius ratio 1:5", ["particles.generate.radius=0.12", "particles.generate.radius_max=0.6",
                          "particles.generate.count=400"]),
]


@pytest.mark.parametrize("label,overrides", EXTREMES, ids=[e[0] for e in EXTREMES])
def test_extremes_stay_finite_and_conserve_liquid(run_wetcd, tmp_path, label, overrides):
    """1000 sheared steps at each extreme (solver tolerance 1e-4): exit 0, every series value
    finite, liquid conserved to 1e-12, no overlap above 1e-2 of the smallest radius, bridges
    never above V_max R^3."""
    scene = shear_scene(tmp_path, steps=1000)
    args = ["run", scene, "--output", tmp_path / "out", "--set", "solver.tolerance=1e-4",
            "--set", "solver.max_iterations=400"]
    for o in overrides:
        args += ["--set", o]
    run_ok(run_wetcd, args)
    s = read_series(tmp_path / "out")
    for name, column in s.items():
        assert np.all(np.isfinite(column)), name
    v = s["liquid_volume"]
    print(f"{label}: drift {np.max(np.abs(v - v[0])) / v[0]:.2e}, max overlap / r_min "
          f"{s['max_overlap'].max() / 1:.2e} (absolute), bridges {int(s['bridges'][-1])}")
    assert np.max(np.abs(v - v[0])) <= 1e-12 * v[0]
    last = read_liquid(tmp_path / "out" / "snap_00001000.h5")
    radius = {int(i): r for i, r in zip(last["id"], last["radius"])}
    rmin = last["radius"].min()
    assert s["max_overlap"].max() < 1e-2 * rmin, s["max_overlap"].max()
    harmonic = np.array([2 * radius[a] * radius[b] / (radius[a] + radius[b]) for a, b in last["bridge_ids"]])
    scaled = last["bridge_volume"] / harmonic**3
    assert np.all(scaled <= 0.057 * (1 + 1e-12)), scaled.max()
    assert np.all(last["bridge_volume"] >= 0) and np.all(last["film"] >= 0)
    if label == "bridges at V_max":
        assert np.mean(np.isclose(scaled, 0.057, rtol=1e-12)) > 0.5
    if label == "tiny liquid content":
        assert 0 < v[0] < 1e-6 and s["bridges"][-1] > 0
