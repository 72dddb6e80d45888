"""Tests of wetcd_post.liquid: per-grain liquid, height profiles and the diffusion fit.

Every test checks numbers against values worked out by hand or from an analytic solution.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from wetcd_post.liquid import (bridge_volume_per_grain, bridges_per_grain,
                               directory_diffusion, empirical_diffusion_coefficient,
                               fit_diffusion, fit_gaussian, gaussian, grain_liquid,
                               height_bin_edges, height_profile, liquid_per_grain,
                               profile_over_height, shear_strain)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def write_liquid_snapshot(path: Path, ids, position, radius, film, bridge_ids, bridge_volume,
                          velocity=None, step=0, time=0.0, walls=None, bridges=True):
    """A minimal snapshot in the wetcd layout; ``walls`` = {name: (position, velocity)}."""
    n = len(ids)
    with h5py.File(path, "w") as f:
        f.attrs["step"] = np.uint64(step)
        f.attrs["time"] = np.float64(time)
        f.attrs["dt"] = np.float64(1e-3)
        g = f.create_group("particles")
        g["id"] = np.asarray(ids, dtype=np.uint64)
        g["position"] = np.asarray(position, dtype=np.float64).reshape(n, 3)
        g["velocity"] = (np.zeros((n, 3)) if velocity is None
                         else np.asarray(velocity, dtype=np.float64).reshape(n, 3))
        g["radius"] = np.asarray(radius, dtype=np.float64)
        g["film_volume"] = np.asarray(film, dtype=np.float64)
        if bridges:
            b = len(bridge_volume)
            g = f.create_group("bridges")
            g["ids"] = np.asarray(bridge_ids, dtype=np.uint64).reshape(b, 2)
            g["volume"] = np.asarray(bridge_volume, dtype=np.float64)
            g["pressure"] = np.zeros(b)
            g["force"] = np.zeros(b)
        if walls:
            g = f.create_group("walls")
            g.create_dataset("name", data=list(walls), dtype=h5py.string_dtype())
            g["position"] = np.array([w[0] for w in walls.values()], dtype=np.float64)
            g["velocity"] = np.array([w[1] for w in walls.values()], dtype=np.float64)
            g["force"] = np.zeros((len(walls), 3))
    return path


# --- per-grain liquid -------------------------------------------------------------------------

# ids deliberately not row numbers and not sorted; dyadic volumes so every sum is exact
TINY_IDS = [10, 3, 7, 42]
TINY_FILM = [0.125, 0.25, 0.375, 0.5]
TINY_BRIDGES = [[3, 10], [3, 7], [10, 7]]
TINY_BRIDGE_VOLUME = [0.25, 0.5, 0.75]


@pytest.fixture
def tiny(tmp_path):
    pos = [[0, 0, 1], [1, 0, 1], [0, 1, 2], [5, 5, 5]]
    return write_liquid_snapshot(tmp_path / "snap_00000000.h5", TINY_IDS, pos,
                                 [0.5, 0.5, 0.5, 0.5], TINY_FILM, TINY_BRIDGES,
                                 TINY_BRIDGE_VOLUME)


def test_per_grain_liquid_tiny_snapshot_exact(tiny):
    # by hand, Q = half of each bridge of the grain:
    #   id 10: (3,10) 0.25 and (10,7) 0.75 -> 0.125 + 0.375 = 0.5
    #   id 3:  (3,10) 0.25 and (3,7) 0.5   -> 0.125 + 0.25  = 0.375
    #   id 7:  (3,7) 0.5 and (10,7) 0.75   -> 0.25  + 0.375 = 0.625
    #   id 42: no bridge                   -> 0
    q_expected = [0.5, 0.375, 0.625, 0.0]
    np.testing.assert_array_equal(bridge_volume_per_grain(tiny), q_expected)
    np.testing.assert_array_equal(liquid_per_grain(tiny), [0.625, 0.625, 1.0, 0.5])
    np.testing.assert_array_equal(bridges_per_grain(tiny), [2, 2, 2, 0])
    gl = grain_liquid(tiny)
    np.testing.assert_array_equal(gl.liquid_volume, [0.625, 0.625, 1.0, 0.5])
    # liquid content: liquid / (4/3 pi 0.5^3) = liquid * 6 / pi
    np.testing.assert_allclose(gl.liquid_content, np.array([0.625, 0.625, 1.0, 0.5]) * 6 / np.pi,
                               rtol=1e-15)


def test_no_bridges_and_missing_bridges(tmp_path):
    pos = [[0, 0, 0], [1, 0, 0]]
    empty = write_liquid_snapshot(tmp_path / "snap_00000001.h5", [1, 2], pos, [0.5, 0.5],
                                  [0.25, 0.5], np.zeros((0, 2)), [])
    np.testing.assert_array_equal(bridge_volume_per_grain(empty), [0.0, 0.0])
    np.testing.assert_array_equal(liquid_per_grain(empty), [0.25, 0.5])
    np.testing.assert_array_equal(bridges_per_grain(empty), [0, 0])
    dry = write_liquid_snapshot(tmp_path / "snap_00000002.h5", [1, 2], pos, [0.5, 0.5],
                                [0.25, 0.5], None, None, bridges=False)
    for reader in (liquid_per_grain, bridge_volume_per_grain, grain_liquid, height_profile):
        with pytest.raises(KeyError, match=r"snap_00000002\.h5.*/bridges missing"):
            reader(dry)
    stray = write_liquid_snapshot(tmp_path / "snap_00000003.h5", [1, 2], pos, [0.5, 0.5],
                                  [0.25, 0.5], [[1, 99]], [0.5])
    with pytest.raises(ValueError, match=r"snap_00000003\.h5.*\[99\]"):
        liquid_per_grain(stray)


def test_liquid_conservation_identity(tmp_path):
    rng = np.random.default_rng(2024)
    n, b = 300, 1000
    ids = rng.permutation(np.arange(1000, 1000 + n))
    film = rng.random(n) * 1e-4
    ends = rng.choice(ids, size=(b, 2))
    ends = ends[ends[:, 0] != ends[:, 1]]
    volume = rng.random(ends.shape[0]) * 1e-3
    path = write_liquid_snapshot(tmp_path / "snap_00000000.h5", ids, rng.random((n, 3)),
                                 np.full(n, 0.5), film, ends, volume)
    total = np.sum(liquid_per_grain(path))
    expected = np.sum(film) + np.sum(volume)
    assert abs(total - expected) <= 1e-14 * expected
    assert abs(np.sum(bridge_volume_per_grain(path)) - np.sum(volume)) <= 1e-14 * np.sum(volume)
    assert np.sum(bridges_per_grain(path)) == 2 * ends.shape[0]


# --- profiles ---------------------------------------------------------------------------------

def test_profile_binning_exact_means():
    edges = height_bin_edges(0.0, 3.0, 3)
    np.testing.assert_array_equal(edges, [0.0, 1.0, 2.0, 3.0])
    # bin 0: z 0.0, 0.5 -> values 1, 3; bin 1: none; bin 2: z 2.0, 2.5, 3.0 (top edge counted)
    # -> 2, 4, 9; z -0.1 and 3.1 fall outside
    z = np.array([0.0, 0.5, 2.0, 2.5, 3.0, -0.1, 3.1])
    v = np.array([1.0, 3.0, 2.0, 4.0, 9.0, 100.0, 100.0])
    prof = profile_over_height(z, {"v": v, "twice": 2 * v}, edges)
    np.testing.assert_array_equal(prof["centres"], [0.5, 1.5, 2.5])
    np.testing.assert_array_equal(prof["count"], [2, 0, 3])
    np.testing.assert_array_equal(prof["v"][[0, 2]], [2.0, 5.0])
    np.testing.assert_array_equal(prof["twice"][[0, 2]], [4.0, 10.0])
    assert np.isnan(prof["v"][1])


def test_height_profile_of_snapshot(tiny):
    # grains at z = 1, 1, 2, 5 in bins [0,2), [2,4), [4,6]
    with h5py.File(tiny, "a") as f:
        f["particles/velocity"][:, 0] = [0.5, 1.5, 4.0, -2.0]
    prof = height_profile(tiny, edges=[0.0, 2.0, 4.0, 6.0])
    np.testing.assert_array_equal(prof.count, [2, 1, 1])
    np.testing.assert_array_equal(prof.bridge_volume, [(0.5 + 0.375) / 2, 0.625, 0.0])
    np.testing.assert_array_equal(prof.liquid_volume, [0.625, 1.0, 0.5])
    np.testing.assert_array_equal(prof.film_volume, [(0.125 + 0.25) / 2, 0.375, 0.5])
    np.testing.assert_array_equal(prof.bridge_count, [2.0, 2.0, 0.0])
    np.testing.assert_array_equal(prof.velocity_x, [1.0, 4.0, -2.0])
    # default bins: the grain extent [1 - 0.5, 5 + 0.5] in 5 bins of width 1
    prof = height_profile(tiny, bins=5)
    np.testing.assert_allclose(prof.edges, [0.5, 1.5, 2.5, 3.5, 4.5, 5.5], rtol=1e-15)
    np.testing.assert_array_equal(prof.count, [2, 1, 0, 0, 1])


# --- diffusion --------------------------------------------------------------------------------

def diffusing_gaussian(z, t, amplitude0, centre, sigma0, diffusion):
    """Exact solution of c_t = D c_zz from c(z,0) = A0 exp(-(z - z0)^2 / sigma0^2): the width
    grows as sigma^2 = sigma0^2 + 4 D t and the amplitude as A0 sigma0 / sigma (mass kept)."""
    sigma = np.sqrt(sigma0 ** 2 + 4.0 * diffusion * t)
    return amplitude0 * sigma0 / sigma * np.exp(-((z - centre) / sigma) ** 2)


def test_diffusion_fit_recovers_D_from_noisy_exact_solution():
    d_true, sigma0, a0, z0 = 0.05, 1.0, 2e-3, 6.0
    z = np.linspace(0.0, 12.0, 61)
    t = np.linspace(0.0, 10.0, 6)
    rng = np.random.default_rng(7)
    profiles = [diffusing_gaussian(z, ti, a0, z0, sigma0, d_true)
                + rng.normal(0.0, 0.005 * a0, z.size) for ti in t]
    fit = fit_diffusion(t, z, profiles)
    assert abs(fit.diffusion - d_true) <= 0.02 * d_true, fit.diffusion
    assert abs(fit.sigma0 - sigma0) <= 0.01 * sigma0, fit.sigma0
    assert abs(fit.diffusion - d_true) <= 4.0 * fit.diffusion_stderr
    # mass conservation seen by the fits: A sigma stays A0 sigma0 (to the noise, 1 %)
    for g in fit.fits:
        assert abs(g.amplitude * g.sigma - a0 * sigma0) <= 0.01 * a0 * sigma0
        assert abs(g.centre - z0) <= 0.01


def test_diffusion_fit_with_baseline_exact():
    d_true, sigma0, a0, z0, base = 0.02, 1.5, 1.0, 5.0, 0.1
    z = np.linspace(0.0, 10.0, 41)
    t = [0.0, 10.0, 20.0, 30.0]
    profiles = [diffusing_gaussian(z, ti, a0, z0, sigma0, d_true) + base for ti in t]
    fit = fit_diffusion(t, z, profiles, baseline=True)
    assert abs(fit.diffusion - d_true) <= 1e-6 * d_true
    assert abs(fit.sigma0_squared - sigma0 ** 2) <= 1e-6 * sigma0 ** 2
    assert all(abs(g.baseline - base) <= 1e-6 for g in fit.fits)
    # one noise-free Gaussian: parameters exact to the fit's tolerance
    g = fit_gaussian(z, gaussian(z, 3.0, 4.2, 0.8))
    assert abs(g.amplitude - 3.0) <= 1e-8 and abs(g.centre - 4.2) <= 1e-8
    assert abs(g.sigma - 0.8) <= 1e-8


def test_empirical_diffusion_coefficient_by_hand():
    # R = 0.5, A = 0.008: a = 0.633 * 0.25 = 0.15825, b = 2.936 / 0.5 = 5.872,
    # A^(1/3) = 0.2 -> D = 0.15825 / (1 + 1.1744) = 0.15825 / 2.1744 = 0.072778697...
    d = empirical_diffusion_coefficient(0.008, 0.5)
    assert abs(d - 0.0727786975717439) <= 1e-12 * 0.0727786975717439
    # R = 1, A = 1: 0.633 / 3.936
    assert abs(empirical_diffusion_coefficient(1.0, 1.0) - 0.633 / 3.936) <= 1e-15
    np.testing.assert_allclose(empirical_diffusion_coefficient([0.0, 0.008], 0.5),
                               [0.15825, 0.0727786975717439], rtol=1e-12)


# --- output directory and commands ------------------------------------------------------------

D_TIME, SIGMA0, Z0, WALL_SPEED, HEIGHT = 0.02, 1.5, 5.0, 0.5, 10.0
TIMES = (0.0, 10.0, 20.0, 30.0)


@pytest.fixture
def sheared_dir(tmp_path):
    """Pairs of grains at bin centres z = 0.5 ... 9.5, one bridge per pair of volume 2 Q(z, t)
    (so each grain's Q is the exact diffusing Gaussian), v_x linear in z, walls at 0 and 10."""
    d = tmp_path / "run"
    d.mkdir()
    zc = np.arange(10) + 0.5
    pos = np.array([[x, 0.0, z] for z in zc for x in (0.0, 1.0)])
    ids = np.arange(pos.shape[0]) + 100
    pairs = ids.reshape(-1, 2)
    vel = np.zeros_like(pos)
    vel[:, 0] = WALL_SPEED * pos[:, 2] / HEIGHT
    walls = {"floor": ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
             "top": ([0.0, 0.0, HEIGHT], [WALL_SPEED, 0.0, 0.0])}
    for step, t in enumerate(TIMES):
        q = diffusing_gaussian(zc, t, 1e-3, Z0, SIGMA0, D_TIME)
        write_liquid_snapshot(d / f"snap_{100 * step:08d}.h5", ids, pos, np.full(len(ids), 0.5),
                              np.full(len(ids), 1e-5), pairs, 2.0 * q, velocity=vel,
                              step=100 * step, time=t, walls=walls)
    return d


def cli(*args):
    return subprocess.run([sys.executable, "-m", "wetcd_post", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_directory_diffusion_against_strain(sheared_dir):
    # strain = t * 0.5 / 10 = 0.05 t, so D per unit strain = 0.02 / 0.05 = 0.4
    assert abs(shear_strain(sheared_dir / "snap_00000300.h5", "top") - 1.5) <= 1e-15
    fit, profiles = directory_diffusion(sheared_dir, wall="top", bins=10)
    np.testing.assert_allclose(profiles[0].centres, np.arange(10) + 0.5, rtol=1e-15)
    np.testing.assert_allclose(profiles[-1].velocity_x, 0.05 * (np.arange(10) + 0.5),
                               rtol=1e-14)
    assert abs(fit.diffusion - 0.4) <= 1e-6 * 0.4
    assert abs(fit.sigma0_squared - SIGMA0 ** 2) <= 1e-6 * SIGMA0 ** 2
    fit_t, _ = directory_diffusion(sheared_dir, bins=10)
    assert abs(fit_t.diffusion - D_TIME) <= 1e-6 * D_TIME


def test_cli_diffusion_and_liquid(sheared_dir, tmp_path):
    r = cli("diffusion", sheared_dir, "--wall", "top", "--bins", "10")
    assert r.returncode == 0, r.stderr
    d_line = [ln for ln in r.stdout.splitlines() if ln.startswith("D = ")]
    assert len(d_line) == 1
    assert abs(float(d_line[0].split()[2]) - 0.4) <= 1e-6 * 0.4
    png = tmp_path / "profiles.png"
    r = cli("liquid", sheared_dir, "--png", png, "--bins", "10", "--snapshots", "3")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(png)
    data = png.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 10_000
    r = cli("diffusion", sheared_dir, "--wall", "no_such_wall")
    assert r.returncode == 1 and "no_such_wall" in r.stderr


def test_profile_figure_in_process(sheared_dir, tmp_path):
    """The liquid profiles drawn in this process, so that conftest checks its title and units."""
    from wetcd_post.liquid import plot_liquid_profiles

    png = plot_liquid_profiles(sheared_dir, tmp_path / "p.png", snapshots=3, bins=10)
    assert png.read_bytes()[:8] == PNG_SIGNATURE
