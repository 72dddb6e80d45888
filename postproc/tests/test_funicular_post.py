"""wetcd_post.funicular on hand-made series: the trimer's events and decay type, the regime
boundary, the morphology shares and the Haines jumps, each against values worked out by hand."""
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from wetcd_post.funicular import (haines_jumps, morphology_shares, opening_angle,
                                  regime_boundary, trimer_events)

MORPH = ("bridges", "trimers", "pentamers", "heptamers", "tetrahedral", "large")


def write_series(d: Path, columns: dict):
    names = list(columns)
    rows = len(next(iter(columns.values())))
    with open(d / "series.csv", "w") as f:
        f.write(",".join(names) + "\n")
        for k in range(rows):
            f.write(",".join(repr(float(columns[n][k])) if n != "step" else str(int(columns[n][k])) for n in names) + "\n")


def write_grains(d: Path, alpha_deg: float):
    a = math.radians(alpha_deg)
    x = np.array([[0, 0, 0], [2 * math.cos(a), 2 * math.sin(a), 0], [2 * math.cos(a), -2 * math.sin(a), 0]])
    with h5py.File(d / "checkpoint_00000001.h5", "w") as f:
        f["/particles/id"] = np.array([2, 0, 1], dtype=np.uint64)  # not in id order in the file
        f["/particles/position"] = x[[2, 0, 1]]


def trimer_dir(tmp_path, alpha, after_bridges, d3_row=None):
    d = tmp_path / f"a{alpha}"
    d.mkdir()
    write_grains(d, alpha)
    n = 8
    cols = {"step": np.arange(n), "liquid_volume": np.array([0.3, 0.4, 0.5, 0.6, 0.5, 0.4, 0.3, 0.2]) * 3,
            "largest_body_pressure": np.array([-6, -5, -7, -6.5, -7.5, -9, -7, -8.0]),
            "n_trimers": np.array([0, 0, 1, 1, 1, 1, 0, 0]), "n_bridges": np.array([3, 3, 0, 0, 0, 0, after_bridges, after_bridges]),
            "fired_d3": np.zeros(n)}
    if d3_row is not None:
        cols["fired_d3"][d3_row] = 1
    write_series(d, cols)
    return d


def test_opening_angle_from_the_grains(tmp_path):
    d = trimer_dir(tmp_path, 31.5, 3)
    assert opening_angle(d) == pytest.approx(31.5, abs=1e-12)


def test_trimer_events_read_formation_and_decay(tmp_path):
    e = trimer_events(trimer_dir(tmp_path, 30, 3))
    # formation at row 2: P_max is row 1's -5; decay at row 6: P_min is row 5's -9
    assert (e.p_max, e.p_min) == (-5, -9)
    assert e.v_form == pytest.approx(0.5) and e.v_decay == pytest.approx(0.3)
    assert (e.bridges_after, e.decay_type, e.regime) == (3, 3, "d1")


def test_decay_types_and_the_regime_boundary(tmp_path):
    e1 = trimer_events(trimer_dir(tmp_path, 31, 3))
    e2 = trimer_events(trimer_dir(tmp_path, 32, 2))           # d1 into two bridges
    e3 = trimer_events(trimer_dir(tmp_path, 33, 2, d3_row=3))  # a rupture while the trimer stood
    assert (e2.decay_type, e3.decay_type) == (1, 2)
    assert regime_boundary([e3, e1, e2]) == pytest.approx(31.5)
    assert regime_boundary([e1]) is None


def test_morphology_shares_over_n_bridge(tmp_path):
    d = tmp_path / "m"
    d.mkdir()
    cols = {"step": np.arange(3), "liquid_content": np.array([0.01, 0.021, 0.05])}
    for m in MORPH:
        cols["n_" + m] = np.array([100.0, 80.0, 20.0]) if m == "bridges" else np.array([0.0, 4.0, 10.0])
        cols["v_" + m] = np.array([1.0, 1.0, 1.0]) if m == "bridges" else np.array([0.0, 0.2, 1.8])
    write_series(d, cols)
    s = morphology_shares(d, bridge_content=0.02)
    assert s["n_bridge"][0] == 80  # the row at Wc = 0.021
    assert s["n_trimers"][2] == pytest.approx(10 / 80)
    # shares: row 1 holds 1 + 5 x 0.2 = 2 in structures, bridges 1 of it
    assert s["share_bridges"][1] == pytest.approx(0.5) and s["share_large"][1] == pytest.approx(0.1)


def test_haines_jumps_are_drops_while_liquid_is_added(tmp_path):
    d = tmp_path / "h"
    d.mkdir()
    write_series(d, {"step": np.arange(6), "pressure_source_body": np.array([-6, -5, -5.5, -5.2, -5.3, -5.4]),
                     "source_volume": np.array([0, 1, 2, 3, 3, 4.0]), "largest_cluster_volume": np.array([0, 0, 2, 3, 3, 4.0])})
    jumps = haines_jumps(d)
    # row 2 (drop 0.5) and row 5 (0.1); row 4 fell without liquid added: not a jump
    assert [(j.step, j.volume) for j in jumps] == [(2, 2.0), (5, 4.0)]
    assert [j.drop for j in jumps] == pytest.approx([0.5, 0.1])


def test_liquid_balance_against_hand_worked_rows(tmp_path):
    """Moving grains: the balance error (liquid - initial - source) / initial, the rebuilds so far
    and the PNG of the liquid-balance verb."""
    from wetcd_post.funicular import liquid_balance, plot_liquid_balance

    cols = {"step": [0, 10, 20], "liquid_volume": [2.0, 2.5, 3.0 + 2e-12], "source_volume": [0.0, 0.5, 1.0],
            "network_rebuilds": [0, 3, 4], "clusters": [5, 4, 4], "filled_pores": [1, 2, 2],
            "n_trimers": [3, 2, 2], "n_large": [0, 1, 1]}
    write_series(tmp_path, cols)
    r = liquid_balance(tmp_path)
    assert r["error"][0] == 0 and r["error"][1] == 0
    assert r["error"][2] == pytest.approx(1e-12, rel=1e-3)
    assert list(r["rebuilds"]) == [0, 3, 7]
    png = plot_liquid_balance([tmp_path])
    assert png == tmp_path / "liquid_balance.png" and png.stat().st_size > 10000


def test_figures_of_the_hand_made_runs(tmp_path):
    """Figs. 13, 15 and 16 drawn from the hand-made series above (the PNGs exist; conftest checks
    that each title names the scene and each axis label carries its unit)."""
    from wetcd_post.funicular import plot_haines, plot_morphology, plot_trimer

    trimers = [trimer_dir(tmp_path, 31, 3), trimer_dir(tmp_path, 32, 2)]
    test_morphology_shares_over_n_bridge(tmp_path)
    test_haines_jumps_are_drops_while_liquid_is_added(tmp_path)
    for png in (plot_trimer(trimers), plot_morphology(tmp_path / "m"), plot_haines(tmp_path / "h")):
        assert png.stat().st_size > 10_000
