"""Tests of wetcd_post on a synthetic output directory that follows CONTRACT.md's layout."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from wetcd_post import (contact_forces, list_snapshots, plot_series, plot_snapshot, read_series,
                        read_snapshot, wall_contact_forces)
from wetcd_post.plots import _select

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DT = 2.5e-4
COLUMNS = ["step", "time", "dt", "iterations", "residual", "contacts", "kinetic_energy",
           "max_overlap", "wall_seconds", "wall.floor.position", "wall.floor.force",
           "wall.top.position", "wall.top.force", "stress_xx", "stress_yy", "stress_zz"]
NROWS = 40


def series_table():
    """Deterministic series values: {column: list}."""
    steps = np.arange(NROWS) * 50
    t = steps * DT
    table = {
        "step": [int(s) for s in steps],
        "time": list(t),
        "dt": [DT] * NROWS,
        "iterations": [int(10 + (i * 7) % 23) for i in range(NROWS)],
        "residual": list(1e-6 * (1.0 + 0.5 * np.sin(np.arange(NROWS)))),
        "contacts": [int(100 + 3 * i) for i in range(NROWS)],
        "kinetic_energy": list(0.37 * np.exp(-t / 0.002) + 1e-12),
        "max_overlap": list(1e-4 / (1.0 + np.arange(NROWS))),
        "wall_seconds": list(0.013 * np.arange(NROWS) + 0.001),
        "wall.floor.position": [0.0] * NROWS,
        "wall.floor.force": list(9.81 * (1.0 - np.exp(-np.arange(NROWS) / 5.0))),
        "wall.top.position": list(1.0 - 1e-3 * np.arange(NROWS)),
        "wall.top.force": list(-2.0 * (1.0 - np.exp(-np.arange(NROWS) / 7.0))),
        "stress_xx": list(0.1 + 0.01 * np.arange(NROWS)),
        "stress_yy": list(0.2 + 0.01 * np.arange(NROWS)),
        "stress_zz": list(0.3 + 0.01 * np.arange(NROWS)),
    }
    # plain Python numbers, so that repr() writes the shortest round-tripping decimal
    return {k: [v.item() if isinstance(v, np.generic) else v for v in col]
            for k, col in table.items()}


def write_series(directory: Path, table) -> Path:
    path = directory / "series.csv"
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for i in range(NROWS):
            f.write(",".join(repr(table[c][i]) if isinstance(table[c][i], float)
                             else str(table[c][i]) for c in COLUMNS) + "\n")
    return path


def packing(n_side=6, radius=0.05):
    """A cubic lattice of n_side**3 grains with radius `radius` (3-D packing)."""
    g = (np.arange(n_side) + 0.5) * 2.0 * radius
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    n = pos.shape[0]
    rng = np.random.default_rng(12)
    return {
        "id": np.arange(n, dtype=np.uint64),
        "position": pos,
        "velocity": rng.normal(size=(n, 3)),
        "angular_velocity": rng.normal(size=(n, 3)),
        "radius": np.full(n, radius) * (1.0 + 0.1 * rng.random(n)),
        "film_volume": 1e-6 * rng.random(n),
    }


def write_snapshot(path: Path, step=1200, time=0.3, dt=DT, parts=None, liquid=True,
                   fixed_length_names=False) -> dict:
    parts = packing() if parts is None else parts
    contacts_ids = np.array([[0, 1], [1, 2], [0, 6], [5, 11]], dtype=np.uint64)
    contacts_imp = np.array([[1e-4, 0.0, -2e-4], [0.0, 5e-5, 0.0], [3e-4, 3e-4, 3e-4],
                             [-1e-5, 2e-5, 7.5e-5]])
    wc = {"particle": np.array([0, 6, 12], dtype=np.uint64),
          "wall": np.array([0, 0, 1], dtype=np.int32),
          "impulse": np.array([[0.0, 0.0, 2.5e-4], [0.0, 0.0, 5e-4], [0.0, 0.0, -1e-4]])}
    walls = {"name": ["floor", "top"],
             "position": np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.6]]),
             "velocity": np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -0.01]]),
             "force": np.array([[0.0, 0.0, 3.0], [0.0, 0.0, -0.4]])}
    with h5py.File(path, "w") as f:
        f.attrs["step"] = np.uint64(step)
        f.attrs["time"] = np.float64(time)
        f.attrs["dt"] = np.float64(dt)
        f.attrs["version"] = "0.1.0"
        f.attrs["ranks"] = np.int32(4)
        g = f.create_group("particles")
        for k in ("id", "position", "velocity", "angular_velocity", "radius"):
            g[k] = parts[k]
        if liquid:
            g["film_volume"] = parts["film_volume"]
        g = f.create_group("contacts")
        g["ids"] = contacts_ids
        g["impulse"] = contacts_imp
        g = f.create_group("wall_contacts")
        for k, v in wc.items():
            g[k] = v
        g = f.create_group("walls")
        if fixed_length_names:
            g["name"] = np.array([n.encode() for n in walls["name"]], dtype="S16")
        else:
            g.create_dataset("name", data=walls["name"], dtype=h5py.string_dtype())
        for k in ("position", "velocity", "force"):
            g[k] = walls[k]
        if liquid:
            g = f.create_group("bridges")
            g["ids"] = contacts_ids[:2]
            g["volume"] = np.array([1e-7, 2e-7])
            g["pressure"] = np.array([-3.0, -1.5])
            g["force"] = np.array([4e-3, 2e-3])
    return {"particles": parts, "contacts_ids": contacts_ids, "contacts_imp": contacts_imp,
            "wc": wc, "walls": walls}


@pytest.fixture
def outdir(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    table = series_table()
    write_series(d, table)
    written = write_snapshot(d / "snap_00001200.h5")
    write_snapshot(d / "snap_00000600.h5", step=600, time=0.15)
    write_snapshot(d / "checkpoint_00001200.h5")
    (d / "scene.resolved.yaml").write_text("name: synthetic\n")
    return d, table, written


def assert_png(path: Path, min_bytes=10_000):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > min_bytes, f"{path}: only {len(data)} bytes"


# --- series -----------------------------------------------------------------------------------

def test_read_series_exact_values(outdir):
    d, table, _ = outdir
    s = read_series(d)
    assert list(s) == COLUMNS
    assert s["step"].dtype == np.int64
    np.testing.assert_array_equal(s["step"], np.arange(NROWS) * 50)
    assert s["step"][-1] == 1950
    for c in COLUMNS[1:]:
        assert s[c].dtype == np.float64
        assert s[c].shape == (NROWS,)
        np.testing.assert_array_equal(s[c], np.asarray(table[c], dtype=float))
    assert s["dt"][7] == 2.5e-4
    assert s["iterations"][3] == 31.0
    assert s["contacts"][10] == 130.0
    assert s["wall.top.position"][39] == table["wall.top.position"][39]


def test_read_series_file_path_and_errors(outdir, tmp_path):
    d, table, _ = outdir
    s = read_series(d / "series.csv")
    np.testing.assert_array_equal(s["kinetic_energy"], np.asarray(table["kinetic_energy"]))
    with pytest.raises(FileNotFoundError, match="series"):
        read_series(tmp_path / "nowhere")
    bad = tmp_path / "bad.csv"
    bad.write_text("step,time\n0,0.0\n1,abc\n")
    with pytest.raises(ValueError, match="time"):
        read_series(bad)
    header_only = tmp_path / "header.csv"
    header_only.write_text("step,time,kinetic_energy\n")
    h = read_series(header_only)
    assert list(h) == ["step", "time", "kinetic_energy"]
    assert h["time"].shape == (0,)


# --- snapshots --------------------------------------------------------------------------------

def test_read_snapshot_exact_values(outdir):
    d, _, w = outdir
    snap = read_snapshot(d / "snap_00001200.h5")
    assert (snap.step, snap.time, snap.dt, snap.ranks, snap.version) == (1200, 0.3, DT, 4, "0.1.0")
    assert isinstance(snap.step, int) and isinstance(snap.version, str)
    p = snap.particles
    assert len(p) == 216
    assert p.id.dtype == np.uint64
    for k in ("id", "position", "velocity", "angular_velocity", "radius", "film_volume"):
        np.testing.assert_array_equal(getattr(p, k), w["particles"][k])
    assert p.position.shape == (216, 3)
    np.testing.assert_allclose(p.position[1], [0.05, 0.05, 0.15], rtol=1e-15)
    np.testing.assert_array_equal(snap.contacts.ids, w["contacts_ids"])
    np.testing.assert_array_equal(snap.contacts.impulse, w["contacts_imp"])
    assert len(snap.contacts) == 4
    np.testing.assert_array_equal(snap.wall_contacts.particle, [0, 6, 12])
    np.testing.assert_array_equal(snap.wall_contacts.wall, [0, 0, 1])
    np.testing.assert_array_equal(snap.wall_contacts.impulse, w["wc"]["impulse"])
    assert snap.walls.name == ["floor", "top"]
    assert snap.walls.index("top") == 1
    np.testing.assert_array_equal(snap.walls.position, w["walls"]["position"])
    np.testing.assert_array_equal(snap.walls.velocity, w["walls"]["velocity"])
    np.testing.assert_array_equal(snap.walls.force, [[0.0, 0.0, 3.0], [0.0, 0.0, -0.4]])
    assert snap.bridges is not None and len(snap.bridges) == 2
    np.testing.assert_array_equal(snap.bridges.pressure, [-3.0, -1.5])


def test_read_snapshot_dry_scene_and_fixed_length_names(tmp_path):
    path = tmp_path / "snap_00000000.h5"
    write_snapshot(path, step=0, time=0.0, liquid=False, fixed_length_names=True)
    snap = read_snapshot(path)
    assert snap.step == 0 and snap.time == 0.0
    assert snap.particles.film_volume is None
    assert snap.bridges is None
    assert snap.walls.name == ["floor", "top"]
    # a snapshot without any contacts: empty arrays of the right shape
    with h5py.File(path, "a") as f:
        del f["contacts"]
        del f["wall_contacts"]
    snap = read_snapshot(path)
    assert snap.contacts.ids.shape == (0, 2)
    assert snap.contacts.impulse.shape == (0, 3)
    assert contact_forces(snap).shape == (0, 3)
    assert snap.wall_contacts.impulse.shape == (0, 3)
    with pytest.raises(FileNotFoundError):
        read_snapshot(tmp_path / "snap_99999999.h5")


def test_list_snapshots_sorted(outdir):
    d, _, _ = outdir
    write_snapshot(d / "snap_00000010.h5", step=10, time=0.0025)
    (d / "snap_12.h5").write_bytes(b"")  # not NNNNNNNN: ignored
    names = [p.name for p in list_snapshots(d)]
    assert names == ["snap_00000010.h5", "snap_00000600.h5", "snap_00001200.h5"]
    assert [read_snapshot(p).step for p in list_snapshots(d)] == [10, 600, 1200]
    with pytest.raises(FileNotFoundError):
        list_snapshots(d / "missing")


def test_contact_forces_is_impulse_over_dt(outdir):
    d, _, w = outdir
    snap = read_snapshot(d / "snap_00001200.h5")
    f = contact_forces(snap)
    np.testing.assert_array_equal(f, w["contacts_imp"] / DT)
    np.testing.assert_allclose(f[0], [0.4, 0.0, -0.8], rtol=1e-15)
    np.testing.assert_allclose(f[2], [1.2, 1.2, 1.2], rtol=1e-15)
    np.testing.assert_allclose(wall_contact_forces(snap)[:, 2], [1.0, 2.0, -0.4], rtol=1e-15)


# --- plots ------------------------------------------------------------------------------------

def test_plot_series_writes_png(outdir, tmp_path):
    d, _, _ = outdir
    png = plot_series(d)
    assert png == d / "series.png"
    assert_png(png)
    png2 = plot_series(d, tmp_path / "sub" / "ke.png", columns=["kinetic_energy", "residual"])
    assert png2 == tmp_path / "sub" / "ke.png"
    assert_png(png2)
    with pytest.raises(KeyError, match="no_such_column"):
        plot_series(d, tmp_path / "x.png", columns=["no_such_column"])


def test_plot_snapshot_writes_png(outdir, tmp_path):
    d, _, _ = outdir
    h5 = d / "snap_00001200.h5"
    png = plot_snapshot(h5)
    assert png == d / "snap_00001200.png"
    assert_png(png)
    for axis in ("x", "z"):
        out = plot_snapshot(h5, tmp_path / f"snap_{axis}.png", axis=axis)
        assert_png(out)
    with pytest.raises(ValueError, match="axis"):
        plot_snapshot(h5, tmp_path / "w.png", axis="w")


def test_slab_selection():
    parts = packing(n_side=6, radius=0.05)
    pos = parts["position"]
    rad = np.full(len(pos), 0.05)
    # 3-D: layers at y = 0.05, 0.15, ..., 0.55; middle 0.3, slab |y - 0.3| <= 0.1 -> 2 layers
    sel, slab = _select(pos, rad, 1)
    assert slab is True
    assert sel.size == 72
    np.testing.assert_allclose(np.unique(pos[sel, 1]), [0.25, 0.35])
    # a monolayer (all y equal): every particle, no slab
    flat = pos.copy()
    flat[:, 1] = 0.05
    sel, slab = _select(flat, rad, 1)
    assert slab is False and sel.size == 216


# --- command line -----------------------------------------------------------------------------

def cli(*args):
    return subprocess.run([sys.executable, "-m", "wetcd_post", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_cli_report(outdir):
    d, _, _ = outdir
    r = cli("report", d)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split()
    assert lines == [str(d / "series.png"), str(d / "snapshot.png")]
    assert_png(d / "series.png")
    assert_png(d / "snapshot.png")


def test_cli_series_and_snapshot(outdir, tmp_path):
    d, _, _ = outdir
    r = cli("series", d, "--png", tmp_path / "s.png")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(tmp_path / "s.png")
    assert_png(tmp_path / "s.png")
    r = cli("snapshot", d / "snap_00000600.h5", "--png", tmp_path / "p.png", "--axis", "z")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(tmp_path / "p.png")
    assert_png(tmp_path / "p.png")


def test_cli_missing_files_exit_1(tmp_path):
    missing = tmp_path / "does_not_exist"
    for args in (("report", missing), ("series", missing), ("snapshot", missing / "snap.h5")):
        r = cli(*args)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        assert "error" in r.stderr and "does_not_exist" in r.stderr
        assert r.stdout == ""
    empty = tmp_path / "empty"
    empty.mkdir()
    r = cli("report", empty)
    assert r.returncode == 1
    assert "series.csv" in r.stderr
