"""Stability at the extremes (issue 16): one test per row of the table in docs/VALIDATION.md
(section Extremes). Each row runs a short scene of tests/scenes/extremes/ with --set overrides to
completion and checks finite series values, the liquid conserved (relative 1e-12 for the pendular
and funicular models, 1e-10 between the pressure model's pores and its reservoir inflow) and a
physical value against its closed form; or the combination has no meaning and `wetcd check` and
`wetcd run` refuse it with exit 1, naming the key, before anything is written.

dt over three decades runs at the default solver settings; the per-preset part (`accuracy:`)
follows with the presets.
"""
import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from pendular_scenes import run_ok, willett_force
from wetcd_post.series import read_series

SCENES = Path(__file__).resolve().parent / "extremes"
CONSERVED = 1e-12  # relative liquid drift of the pendular and funicular models (round-off)
# series columns that are NaN by definition (funicular: no injection point)
NAN_BY_DEFINITION = {"pressure_source_body"}


def run_scene(run_wetcd, out, scene, *sets):
    args = ["run", SCENES / scene, "--output", out]
    for s in sets:
        args += ["--set", s]
    run_ok(run_wetcd, args, timeout=120)
    s = read_series(out)
    for name, column in s.items():
        if name not in NAN_BY_DEFINITION:
            assert np.all(np.isfinite(column)), name
    return s


def last_snapshot(out):
    return h5py.File(sorted(Path(out).glob("snap_*.h5"))[-1], "r")


def drift(v):
    return float(np.max(np.abs(v - v[0])) / v[0])


def refused(run_wetcd, tmp_path, scene, sets, key, reason):
    """`wetcd check` and `wetcd run` exit 1 naming the key and the reason; nothing is written."""
    extra = [a for s in sets for a in ("--set", s)]
    for command in (["check", SCENES / scene], ["run", SCENES / scene, "--output", tmp_path / "out"]):
        rc, _, err = run_wetcd([*command, *extra])
        assert rc == 1, (command, rc, err)
        assert f"key '{key}'" in err and reason in err, err
    assert not (tmp_path / "out").exists()
    return err


def grains(f):
    """Positions at the step's start (x_n = x_{n+1} - dt v_{n+1}), radii, by id."""
    dt = float(f.attrs["dt"])
    x = f["/particles/position"][...] - dt * f["/particles/velocity"][...]
    ids = f["/particles/id"][...]
    return {int(i): k for k, i in enumerate(ids)}, x, f["/particles/radius"][...]


def min_image(d, lengths, periodic):
    for a in range(3):
        if periodic[a]:
            d[..., a] -= lengths[a] * np.round(d[..., a] / lengths[a])
    return d


# ---------------------------------------------------------------------------------------------
# Liquid content: Wc 1e-9 and the largest each model supports.

def bridge_geometry(f, lengths):
    """Harmonic mean radius and step-start surface gap of every bridge in a snapshot."""
    slot, x, r = grains(f)
    ids = f["/bridges/ids"][...].reshape(-1, 2)
    i = np.array([slot[int(a)] for a in ids[:, 0]])
    j = np.array([slot[int(b)] for b in ids[:, 1]])
    d = min_image(x[j] - x[i], lengths, [True, True, True])
    gap = np.linalg.norm(d, axis=1) - r[i] - r[j]
    return 2 * r[i] * r[j] / (r[i] + r[j]), gap


def test_tiny_liquid_content_forms_bridges_with_finite_forces(run_wetcd, tmp_path):
    """Wc = 1e-9 (pendular): bridges form on the contacts, each force finite and at most the
    contact force 2 pi R gamma, the liquid is 1e-9 of the void and conserved."""
    s = run_scene(run_wetcd, tmp_path / "out", "pendular_box.yaml", "liquid.content=1e-9")
    f = last_snapshot(tmp_path / "out")
    R, _ = bridge_geometry(f, [4, 4, 4])
    force = f["/bridges/force"][...]
    void = 64 - np.sum(4 / 3 * math.pi * f["/particles/radius"][...] ** 3)
    print(f"Wc 1e-9: {len(force)} bridges, liquid {s['liquid_volume'][0]:.3e} (void {void:.3f}), drift "
          f"{drift(s['liquid_volume']):.1e}, force / 2 pi R in [{np.min(force / (2 * math.pi * R)):.3e}, "
          f"{np.max(force / (2 * math.pi * R)):.3e}]")
    assert len(force) >= 100 and s["bridges"][-1] == len(force)
    assert np.all(np.isfinite(force)) and np.all(force > 0)
    assert np.all(force <= 2 * math.pi * R * (1 + 1e-12))
    assert abs(s["liquid_volume"][0] - 1e-9 * void) <= 1e-9 * 1e-9 * void
    assert drift(s["liquid_volume"]) <= CONSERVED


def test_pendular_saturation_puts_every_bridge_at_v_max(run_wetcd, tmp_path):
    """Wc = 1 (saturation, the largest content): every bridge holds V_max R^3 exactly, the rest
    stays in the films, the liquid is conserved."""
    s = run_scene(run_wetcd, tmp_path / "out", "pendular_box.yaml", "liquid.content=1")
    f = last_snapshot(tmp_path / "out")
    R, _ = bridge_geometry(f, [4, 4, 4])
    scaled = f["/bridges/volume"][...] / R ** 3
    print(f"Wc 1: {len(scaled)} bridges, V / R^3 in [{scaled.min():.15g}, {scaled.max():.15g}], film share "
          f"{s['film_volume'][-1] / s['liquid_volume'][-1]:.4f}, drift {drift(s['liquid_volume']):.1e}")
    assert len(scaled) >= 100
    assert np.all(np.abs(scaled - 0.057) <= 1e-12 * 0.057)
    assert drift(s["liquid_volume"]) <= CONSERVED


def test_pendular_content_beyond_saturation_is_refused(run_wetcd, tmp_path):
    refused(run_wetcd, tmp_path, "pendular_box.yaml", ["liquid.content=1.5"], "liquid.content",
            "more liquid than void has no meaning")


def test_funicular_saturation_fills_every_pore(run_wetcd, tmp_path):
    """Wc = 1 (funicular, 40 fixed grains): the relaxation fills every pore of the network into one
    cluster that no meniscus bounds (pressure 0), the liquid is conserved. Limit: the gas trapped on
    the way (i3) keeps its volume, so liquid + trapped gas exceed the void by that gas (recorded)."""
    s = run_scene(run_wetcd, tmp_path / "out", "funicular_box.yaml", "liquid.content=1", "time.steps=1")
    f = last_snapshot(tmp_path / "out")
    state = f["/pores/cell_state"][...]
    void = s["liquid_volume"][0] / s["liquid_content"][0]
    gas = s["trapped_gas_volume"][-1]
    print(f"funicular Wc 1: {np.sum(state == 2)} of {len(state)} pores filled, clusters {s['clusters'][-1]:.0f}, "
          f"pressure {s['largest_body_pressure'][-1]:.3g}, trapped gas / void {gas / void:.4f}, film / void "
          f"{s['film_volume'][-1] / void:.4f}, drift {drift(s['liquid_volume']):.1e}")
    assert np.all(state == 2) and s["clusters"][-1] == 1 and s["menisci"][-1] == 0
    assert s["largest_body_pressure"][-1] == 0
    assert abs(s["liquid_content"][-1] - 1) <= 1e-12
    assert drift(s["liquid_volume"]) <= CONSERVED
    assert 0 <= gas <= 0.01 * void


def test_funicular_content_beyond_saturation_is_refused(run_wetcd, tmp_path):
    refused(run_wetcd, tmp_path, "funicular_box.yaml", ["liquid.content=2"], "liquid.content",
            "more liquid than void has no meaning")


# ---------------------------------------------------------------------------------------------
# Contact angle 0 and 70 deg.

def test_contact_angle_zero_follows_willett(run_wetcd, tmp_path):
    """theta = 0: every bridge force is Willett's closed form at the step's start gap (2 pi R gamma
    at contact), to 1e-12."""
    run_scene(run_wetcd, tmp_path / "out", "pendular_box.yaml", "liquid.contact_angle=0")
    f = last_snapshot(tmp_path / "out")
    R, gap = bridge_geometry(f, [4, 4, 4])
    volume, force = f["/bridges/volume"][...], f["/bridges/force"][...]
    expected = np.array([willett_force(v, g, r) for v, g, r in zip(volume, gap, R)])
    error = np.max(np.abs(force - expected) / expected)
    print(f"theta 0: {len(force)} bridges ({np.sum(gap <= 0)} at contact), largest |F - Willett| / F {error:.1e}")
    assert np.sum(gap <= 0) >= 10 and error <= 1e-12


def test_contact_angle_beyond_the_bridge_table_is_refused(run_wetcd, tmp_path):
    """theta = 70 deg: the default Young-Laplace table ends at 60 deg (the Laplace pressures come
    from it, whatever liquid.bridge_force says): refused for the pendular and funicular models."""
    err = refused(run_wetcd, tmp_path, "pendular_box.yaml", ["liquid.contact_angle=70"], "liquid.contact_angle",
                  "covers 0.000000 to 60.000000 degrees")
    print(err.strip())
    refused(run_wetcd, tmp_path, "funicular_box.yaml", ["liquid.contact_angle=70"], "liquid.contact_angle",
            "covers 0.000000 to 60.000000 degrees")


# ---------------------------------------------------------------------------------------------
# Friction 0 and 10.

def contact_cone(f, lengths, periodic):
    """Largest |tangential| / normal impulse over the loaded grain-grain and grain-wall contacts."""
    slot, x, _ = grains(f)
    ids = f["/contacts/ids"][...].reshape(-1, 2)
    impulse = f["/contacts/impulse"][...].reshape(-1, 3)
    i = np.array([slot[int(a)] for a in ids[:, 0]])
    j = np.array([slot[int(b)] for b in ids[:, 1]])
    n = min_image(x[j] - x[i], lengths, periodic)
    n /= np.linalg.norm(n, axis=1)[:, None]
    wall_impulse = f["/wall_contacts/impulse"][...].reshape(-1, 3)
    n = np.vstack([n, np.tile([0.0, 0.0, 1.0], (len(wall_impulse), 1))])  # the floor's normal
    impulse = np.vstack([impulse, wall_impulse])
    normal = np.sum(impulse * n, axis=1)
    tangential = np.linalg.norm(impulse - normal[:, None] * n, axis=1)
    loaded = normal > 1e-12 * np.max(normal)
    return np.max(tangential[loaded] / normal[loaded]), int(np.sum(loaded))


@pytest.mark.parametrize("mu", [0.0, 10.0])
def test_friction_extremes_stay_inside_the_coulomb_cone(run_wetcd, tmp_path, mu):
    """mu = 0: no tangential impulse (1e-12 of the normal one); mu = 10: no contact beyond the cone
    (|t| <= mu n (1 + 1e-9)); 60 grains poured onto a floor, 60 steps. At mu = 10 the solve of a
    few steps stops at max_iterations (3 of 60 here): overlap is left only where capped_steps says
    so, and stays below 1e-3 R."""
    s = run_scene(run_wetcd, tmp_path / "out", "dry_box.yaml", f"contact.friction={mu}", "time.steps=60")
    ratio, loaded = contact_cone(last_snapshot(tmp_path / "out"), [4, 4, 8], [True, True, False])
    print(f"mu {mu}: {loaded} loaded contacts, largest |t| / n {ratio:.3e}, max overlap / R "
          f"{s['max_overlap'].max() / 0.45:.1e}")
    assert loaded >= 20
    assert ratio <= (1e-12 if mu == 0 else mu * (1 + 1e-9))
    left = s["max_overlap"] > 1e-6 * 0.45
    print(f"  capped steps {s['capped_steps'].sum():.0f}, rows with overlap above 1e-6 R {np.sum(left)}")
    assert np.all(s["capped_steps"][left] > 0)
    assert s["max_overlap"].max() <= 1e-3 * 0.45


# ---------------------------------------------------------------------------------------------
# Radius ratio 1:10.

def ratio_scene(path):
    """27 grains of R = 1 on a touching simple cubic lattice (periodic box 6), each with a grain of
    R = 0.1 touching it along the body diagonal: pairs of radius ratio exactly 1:10."""
    rows = []
    for i in range(3):
        for j in range(3):
            for k in range(3):
                c = np.array([1.0 + 2 * i, 1.0 + 2 * j, 1.0 + 2 * k])
                rows.append([*c, 1.0])
                rows.append([*(c + 1.1 / math.sqrt(3)), 0.1])
    text = (SCENES / "pendular_box.yaml").read_text()
    text = text.replace("domain: {min: [0, 0, 0], max: [4, 4, 4]", "domain: {min: [0, 0, 0], max: [6, 6, 6]")
    text = text.replace("  file: pendular_box.txt", "  list: " + json.dumps(rows) + "\n  #")
    path.write_text(text)
    return path


def test_radius_ratio_one_to_ten(run_wetcd, tmp_path):
    """Radius ratio 1:10 (pendular): the large-small bridges pull with 2 pi R gamma at contact
    (R = 2 r1 r2 / (r1 + r2) = 0.182), the liquid is conserved, no overlap beyond 1e-3 r_min."""
    scene = ratio_scene(tmp_path / "ratio.yaml")
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "out"], timeout=120)
    s = read_series(tmp_path / "out")
    for name, column in s.items():
        assert np.all(np.isfinite(column)), name
    f = last_snapshot(tmp_path / "out")
    R, gap = bridge_geometry(f, [6, 6, 6])
    force = f["/bridges/force"][...]
    small = np.isclose(R, 2 * 0.1 / 1.1)
    print(f"ratio 1:10: {len(R)} bridges, {np.sum(small)} large-small, force / 2 pi R of those in "
          f"[{np.min(force[small] / (2 * math.pi * R[small])):.6f}, {np.max(force[small] / (2 * math.pi * R[small])):.6f}], "
          f"max overlap / r_min {s['max_overlap'].max() / 0.1:.1e}, drift {drift(s['liquid_volume']):.1e}")
    assert np.sum(small) == 27
    expected = np.array([willett_force(v, g, r) for v, g, r in zip(f["/bridges/volume"][...], gap, R)])
    assert np.all(np.abs(force - expected) <= 1e-12 * expected)
    assert s["max_overlap"].max() <= 1e-3 * 0.1
    assert drift(s["liquid_volume"]) <= CONSERVED


# ---------------------------------------------------------------------------------------------
# dt over three decades (default solver settings).

@pytest.mark.parametrize("dt", [1e-2, 1e-3, 1e-4, 1e-5])
def test_column_at_rest_carries_its_weight_at_every_dt(run_wetcd, tmp_path, dt):
    """Three grains at rest on a floor, 20 steps: the floor force is their weight 3 m g to 1e-4
    (solver.tolerance 1e-5) and nothing moves (overlap below 1e-8 R)."""
    s = run_scene(run_wetcd, tmp_path / "out", "column.yaml", f"time.dt={dt!r}")
    weight = 3 * 4 / 3 * math.pi * 0.5 ** 3
    error = np.max(np.abs(s["wall.floor.force"][1:] - weight)) / weight
    print(f"dt {dt:g}: floor force / weight - 1 up to {error:.1e}, max overlap / R "
          f"{s['max_overlap'].max() / 0.5:.1e}, iterations {s['iterations'][1:].max():.0f}")
    assert error <= 1e-4
    assert s["max_overlap"].max() <= 1e-8 * 0.5


# ---------------------------------------------------------------------------------------------
# Reservoir pressure -0.01 and -50 gamma / R (pressure model).

@pytest.mark.parametrize("p_res", [-0.01, -50.0])
def test_reservoir_pressure_extremes_conserve_the_liquid(run_wetcd, tmp_path, p_res):
    """150 fixed grains (R = 0.753), 20 steps of 5: the pores hold what entered from the reservoir
    (1e-10) and no cell holds less than nothing. -0.01: nearly flat menisci invade, the front
    advances; -50: the
    Laplace radius 2 gamma / |P| is below every throat's effective radius, so no pore fills."""
    s = run_scene(run_wetcd, tmp_path / "out", "pressure_box.yaml", f"liquid.reservoir_pressure={p_res!r}",
                  "time.steps=20", "output.snapshot_every=20")
    f = last_snapshot(tmp_path / "out")
    state, content, volume = (f["/pores/" + k][...] for k in ("cell_state", "cell_content", "cell_volume"))
    r_eff = f["/pores/face_r_eff"][...]
    liquid = (state == 1) | (state == 2)
    scale = max(np.max(np.abs(s["reservoir_inflow"])), 1e-300)
    balance = np.max(np.abs(s["liquid_volume"] - s["reservoir_inflow"])) / scale
    print(f"P_res {p_res}: {s['saturated_pores'][-1]:.0f} of {np.sum(state != 3)} pores liquid, liquid "
          f"{s['liquid_volume'][-1]:.6g}, |V - Q| / Q {balance:.1e}, smallest throat r_eff {r_eff[r_eff > 0].min():.3f}")
    if liquid.any():
        assert np.min(content[liquid] / np.abs(volume[liquid])) >= -1e-9
    if p_res == -50.0:
        assert 2 / 50 < r_eff[r_eff > 0].min()
        assert s["saturated_pores"][-1] == 0 and s["liquid_volume"][-1] == 0 and s["reservoir_inflow"][-1] == 0
    else:
        assert 0 < s["saturated_pores"][1] < s["saturated_pores"][-1]  # the front advances
        assert balance <= 1e-10


# ---------------------------------------------------------------------------------------------
# Loose and dense packings.

def all_pairs_gap(f, length):
    x, r = f["/particles/position"][...], f["/particles/radius"][...]
    d = min_image(x[:, None, :] - x[None, :, :], [length] * 3, [True] * 3)
    g = np.linalg.norm(d, axis=2) - r[:, None] - r[None, :]
    np.fill_diagonal(g, np.inf)
    return g.min() / r.min(), float(np.sum(4 / 3 * math.pi * r ** 3) / length ** 3)


@pytest.mark.parametrize("phi", [0.3, 0.64])
def test_loose_and_dense_packings_are_made_without_overlap_and_rest(run_wetcd, tmp_path, phi):
    """The generator reaches the solid fraction (1e-12) with no pair overlapping beyond
    particles.generate.overlap_tolerance (1e-5 R, over all pairs, not only those it solved), and
    the packing rests: 10 frictional steps without gravity leave a kinetic energy below 1e-8."""
    s = run_scene(run_wetcd, tmp_path / "out", "packing_box.yaml", f"particles.generate.solid_fraction={phi}",
                  "output.snapshot_every=1", "time.steps=10")
    with h5py.File(tmp_path / "out" / "snap_00000001.h5", "r") as f:
        gap, fraction = all_pairs_gap(f, 5.0)
    print(f"solid fraction {phi}: made {fraction:.15g}, smallest gap / R {gap:.1e}, kinetic energy "
          f"{s['kinetic_energy'].max():.1e}, contacts {s['contacts'][-1]:.0f}")
    assert abs(fraction - phi) <= 1e-12
    assert gap >= -1e-5 - 1e-6  # one step of motion on top of the generator's tolerance
    assert s["kinetic_energy"].max() <= 1e-8


# ---------------------------------------------------------------------------------------------
# One grain, two grains, an empty region, all grains fixed.

def test_one_grain_falls_freely(run_wetcd, tmp_path):
    """v_n = -g n dt and z_n = z_0 - g dt^2 n (n + 1) / 2 (symplectic Euler), to 1e-12."""
    run_scene(run_wetcd, tmp_path / "out", "one_grain.yaml")
    with last_snapshot(tmp_path / "out") as f:
        v, z, n = f["/particles/velocity"][0, 2], f["/particles/position"][0, 2], int(f.attrs["step"])
    print(f"one grain: v {v:.15g} (analytic {-n * 0.01:.15g}), z {z:.15g}")
    assert abs(v + n * 0.01) <= 1e-12
    assert abs(z - (3.5 - 1e-4 * n * (n + 1) / 2)) <= 1e-12


def test_two_grains_keep_their_momentum(run_wetcd, tmp_path):
    """Unequal grains meet head-on: the momentum is kept to 1e-12 and the collision leaves both at
    the centre-of-mass velocity (no restitution), to 1e-10."""
    run_scene(run_wetcd, tmp_path / "out", "two_grains.yaml")
    with last_snapshot(tmp_path / "out") as f:
        v, r = f["/particles/velocity"][...], f["/particles/radius"][...]
    m = r ** 3  # density and 4 pi / 3 common to both
    p0 = m[0] * 1.0 - m[1] * 1.0
    centre = p0 / m.sum()
    print(f"two grains: momentum {np.sum(m * v[:, 0]):.15g} (before {p0:.15g}), velocities {v[:, 0]}")
    assert abs(np.sum(m * v[:, 0]) - p0) <= 1e-12 * m.sum()
    assert np.all(np.abs(v[:, 0] - centre) <= 1e-10) and np.all(v[:, 1:] == 0)


def test_empty_region_changes_nothing(run_wetcd, tmp_path):
    """8 grains in one corner of a domain of 2000^3 (nearly all of it empty) give the series of the
    same grains in a domain of 8^3, column for column (the run's wall time aside)."""
    big = run_scene(run_wetcd, tmp_path / "big", "empty_region.yaml")
    small = run_scene(run_wetcd, tmp_path / "small", "empty_region.yaml", "domain.max=[8, 8, 8]")
    differ = [k for k in big if k != "wall_seconds" and not np.array_equal(big[k], small[k])]
    print(f"empty region: {len(big['step'])} rows, columns that differ: {differ}, kinetic energy "
          f"{big['kinetic_energy'][-1]:.6g}")
    assert not differ and big["kinetic_energy"][-1] > 0


def test_all_grains_fixed_move_nothing_and_solve_no_contact(run_wetcd, tmp_path):
    """particles.fixed under gravity on a floor: every velocity is exactly 0, the positions do not
    change, no sweep runs and profile.json counts no contact update."""
    s = run_scene(run_wetcd, tmp_path / "out", "fixed.yaml", "output.snapshot_every=1")
    snaps = sorted((tmp_path / "out").glob("snap_*.h5"))
    with h5py.File(snaps[0], "r") as a, h5py.File(snaps[-1], "r") as b:
        moved = np.max(np.abs(a["/particles/position"][...] - b["/particles/position"][...]))
        speed = np.max(np.abs(b["/particles/velocity"][...]))
    profile = json.loads((tmp_path / "out" / "profile.json").read_text())
    print(f"all fixed: moved {moved}, largest speed {speed}, iterations {s['iterations'].max():.0f}, "
          f"contact updates {profile['contact_updates']}")
    assert moved == 0 and speed == 0
    assert np.all(s["iterations"] == 0) and profile["contact_updates"] == 0
