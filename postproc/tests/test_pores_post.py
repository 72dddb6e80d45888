"""Tests of wetcd_post.pores: pore snapshots, saturation profiles, front history, the plot.

A synthetic run of 8 pore cells in 3 snapshots; every number is checked against a value worked
out by hand in the comments.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from wetcd_post.pores import (FILLING, RESERVOIR, SATURATED, front_history, load_pores,
                              plot_imbibition, reduced_pressure, saturation_profile)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

# cell:              0     1     2     3     4     5     6     7
CENTRE_Z = np.array([0.5, 1.0, 1.5, 2.5, 3.0, 3.5, 4.0, 4.0])
VOLUME = np.array([2.0, 1.0, 3.0, 2.0, 4.0, 1.0, 2.0, 3.0])
# (step, time, state, content, pressure); cells 6, 7 are the reservoir layer. Cell 1's
# content 0.25 at t = 1 is residue in an empty cell (must not count), cell 7's reservoir
# content 0.5 must count as its full volume 3 when the reservoir is included.
SNAPSHOTS = (
    (0, 0.0, [0, 0, 0, 0, 0, 0, 3, 3], [0, 0, 0, 0, 0, 0, 2, 3],
     [0, 0, 0, 0, 0, 0, -6, -6]),
    (50, 0.5, [0, 0, 0, 0, 1, 2, 3, 3], [0, 0, 0, 0, 2, 1, 2, 3],
     [0, 0, 0, 0, -10, -7, -6, -6]),
    (100, 1.0, [0, 0, 1, 2, 1, 2, 3, 3], [0, 0.25, 1.5, 2, 1, 0.5, 2, 0.5],
     [0, 0, -20, -8, -10, -6, -6, -6]),
)
INFLOW = (0.0, 3.0, 5.0)
RADII = np.array([0.4, 0.6, 0.5, 0.5])  # mean R = 0.5

SERIES = """step,time,liquid_volume,reservoir_inflow,saturated_pores,front_height,\
pressure_iterations,pores_filled,pores_drained,liquid_substeps
0,0.0,0.0,0.0,0,4.0,0,0,0,1
25,0.25,1.5,1.5,1,3.5,12,1,0,2
50,0.5,3.0,3.0,1,3.0,15,1,0,2
75,0.75,4.0,4.0,2,2.5,9,1,0,3
100,1.0,5.0,5.0,2,1.5,11,1,0,3
"""


def write_pore_snapshot(path: Path, step, time, state, content, pressure, inflow):
    c = CENTRE_Z.size
    rng = np.random.default_rng(step)
    with h5py.File(path, "w") as f:
        f.attrs["step"] = np.uint64(step)
        f.attrs["time"] = np.float64(time)
        f.attrs["dt"] = np.float64(1e-3)
        p = f.create_group("particles")
        p["id"] = np.arange(RADII.size, dtype=np.uint64)
        p["radius"] = RADII
        p["position"] = rng.uniform(0.0, 4.0, (RADII.size, 3))
        p["velocity"] = np.zeros((RADII.size, 3))
        g = f.create_group("pores")
        g["vertex_position"] = rng.uniform(0.0, 4.5, (10, 3))
        g["vertex_grain"] = np.arange(10, dtype=np.uint64) % RADII.size
        g["cell_vertex"] = ((np.arange(c)[:, None] + np.arange(4)[None, :]) % 10).astype(
            np.uint32)
        g["cell_volume"] = VOLUME
        g["cell_state"] = np.asarray(state, dtype=np.uint32)
        g["cell_saturation"] = np.asarray(content, dtype=np.float64) / VOLUME
        g["cell_content"] = np.asarray(content, dtype=np.float64)
        g["cell_pressure"] = np.asarray(pressure, dtype=np.float64)
        g["cell_centre"] = np.column_stack([np.full(c, 1.0), np.linspace(0.2, 1.8, c),
                                            CENTRE_Z])
        faces = np.array([[i, i + 1] for i in range(c - 1)] + [[c - 1, -1]], dtype=np.int32)
        g["face_cells"] = faces
        for name in ("face_area", "face_r_eff", "face_conductance", "face_meniscus_radius"):
            g[name] = np.linspace(0.1, 0.8, faces.shape[0])
        g["reservoir_inflow"] = np.array([inflow], dtype=np.float64)


@pytest.fixture
def run_dir(tmp_path):
    d = tmp_path / "imbibition_run"
    d.mkdir()
    for (step, t, state, content, pressure), inflow in zip(SNAPSHOTS, INFLOW):
        write_pore_snapshot(d / f"snap_{step:08d}.h5", step, t, state, content, pressure,
                            inflow)
    (d / "series.csv").write_text(SERIES)
    return d


def test_load_pores(run_dir):
    p = load_pores(run_dir / "snap_00000100.h5")
    assert (p.step, p.time, len(p), p.reservoir_inflow) == (100, 1.0, 8, 5.0)
    assert p.cell_state.tolist() == [0, 0, FILLING, SATURATED, FILLING, SATURATED,
                                     RESERVOIR, RESERVOIR]
    assert p.liquid.tolist() == [False, False, True, True, True, True, True, True]
    assert p.cell_vertex.shape == (8, 4) and p.cell_vertex[7].tolist() == [7, 8, 9, 0]
    assert p.face_cells[-1].tolist() == [7, -1]
    assert p.cell_centre[:, 2].tolist() == CENTRE_Z.tolist()
    assert p.particle_radius.tolist() == RADII.tolist()


def test_missing_pores_group_is_a_clear_error(tmp_path):
    path = tmp_path / "snap_00000000.h5"
    with h5py.File(path, "w") as f:
        f.attrs["time"] = 0.0
    with pytest.raises(KeyError, match="group /pores missing"):
        load_pores(path)


def test_saturation_profile_exact(run_dir):
    last = load_pores(run_dir / "snap_00000100.h5")
    # bins [0,1) [1,2) [2,3) [3,4]: {0} {1,2} {3} {4,5,(6,7)}
    # sample only: 0/2, 1.5/(1+3), 2/2, (1+0.5)/(4+1)
    z, s = saturation_profile(last, bins=4, zrange=(0.0, 4.0))
    assert z.tolist() == [0.5, 1.5, 2.5, 3.5]
    np.testing.assert_allclose(s, [0.0, 0.375, 1.0, 0.3], rtol=0, atol=1e-15)
    # with the reservoir counted full: (1 + 0.5 + 2 + 3) / (4 + 1 + 2 + 3) = 0.65
    _, s = saturation_profile(last, bins=4, zrange=(0.0, 4.0), include_reservoir=True)
    np.testing.assert_allclose(s, [0.0, 0.375, 1.0, 0.65], rtol=0, atol=1e-15)
    # 8 bins of 0.5: [0,.5) and [2,2.5) hold no centre -> NaN
    z, s = saturation_profile(last, bins=8, zrange=(0.0, 4.0))
    np.testing.assert_allclose(z, np.arange(8) * 0.5 + 0.25, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s, [np.nan, 0.0, 0.0, 0.5, np.nan, 1.0, 0.25, 0.5],
                               rtol=0, atol=1e-15)
    _, s = saturation_profile(last, bins=8, zrange=(0.0, 4.0), include_reservoir=True)
    assert abs(s[-1] - 5.5 / 6.0) <= 1e-15  # (0.5 + 2 + 3) / (1 + 2 + 3)
    # default range = centre extent [0.5, 4]; one bin: 5 / 13 and 10 / 18
    z, s = saturation_profile(last, bins=1)
    assert z.tolist() == [2.25] and abs(s[0] - 5.0 / 13.0) <= 1e-15
    _, s = saturation_profile(last, bins=1, include_reservoir=True)
    assert abs(s[0] - 10.0 / 18.0) <= 1e-15


def test_saturation_profile_over_time(run_dir):
    # t = 0: only the reservoir holds liquid; t = 0.5: cells 4, 5 hold 2 + 1 of 4 + 1
    _, s0 = saturation_profile(run_dir / "snap_00000000.h5", bins=4, zrange=(0.0, 4.0))
    _, s1 = saturation_profile(run_dir / "snap_00000050.h5", bins=4, zrange=(0.0, 4.0))
    np.testing.assert_allclose(s0, [0.0, 0.0, 0.0, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(s1, [0.0, 0.0, 0.0, 0.6], rtol=0, atol=1e-15)
    _, s0 = saturation_profile(run_dir / "snap_00000000.h5", bins=4, zrange=(0.0, 4.0),
                               include_reservoir=True)
    _, s1 = saturation_profile(run_dir / "snap_00000050.h5", bins=4, zrange=(0.0, 4.0),
                               include_reservoir=True)
    assert abs(s0[3] - 0.5) <= 1e-15 and abs(s1[3] - 0.8) <= 1e-15  # 5/10, 8/10


def test_reduced_pressure(run_dir):
    last = load_pores(run_dir / "snap_00000100.h5")
    # R = mean(0.4, 0.6, 0.5, 0.5) = 0.5, gamma = 2: P R / gamma = P / 4
    np.testing.assert_allclose(reduced_pressure(last, 2.0),
                               [0, 0, -5, -2, -2.5, -1.5, -1.5, -1.5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(reduced_pressure(last, 4.0, radius=2.0)[2:4], [-10.0, -4.0],
                               rtol=0, atol=1e-15)


def test_front_history(run_dir):
    h = front_history(run_dir)
    assert h.time.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert h.front_height.tolist() == [4.0, 3.5, 3.0, 2.5, 1.5]
    assert h.saturated_pores.tolist() == [0, 1, 1, 2, 2]
    assert h.liquid_volume.tolist() == [0.0, 1.5, 3.0, 4.0, 5.0]
    assert h.reservoir_inflow.tolist() == [0.0, 1.5, 3.0, 4.0, 5.0]
    (run_dir / "series.csv").write_text("time,liquid_volume\n0,0\n")
    with pytest.raises(KeyError, match="front_height"):
        front_history(run_dir)


def test_plot_imbibition_writes_png(run_dir, tmp_path):
    png = plot_imbibition(run_dir, surface_tension=2.0)
    assert png == run_dir / "imbibition.png"
    data = png.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 10_000
    other = plot_imbibition(run_dir, tmp_path / "sub" / "x.png", radius=1.0)
    assert other == tmp_path / "sub" / "x.png" and other.read_bytes()[:8] == PNG_SIGNATURE


def cli(*args):
    return subprocess.run([sys.executable, "-m", "wetcd_post", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_cli_imbibition(run_dir, tmp_path):
    png = tmp_path / "fig.png"
    r = cli("imbibition", run_dir, "--png", png, "--gamma", "0.5")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(png) and png.read_bytes()[:8] == PNG_SIGNATURE
    missing = tmp_path / "no_such_run"
    r = cli("imbibition", missing)
    assert r.returncode == 1
    assert r.stderr.strip() == f"wetcd_post: error: output directory not found: {missing}"
    empty = tmp_path / "only_series"
    empty.mkdir()
    (empty / "series.csv").write_text(SERIES)
    r = cli("imbibition", empty)
    assert r.returncode == 1 and f"no snap_NNNNNNNN.h5 in {empty}" in r.stderr
    (run_dir / "series.csv").unlink()
    r = cli("imbibition", run_dir)
    assert r.returncode == 1 and "series file not found" in r.stderr
