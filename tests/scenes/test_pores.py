"""The pore network and the pressure-controlled imbibition model (issue 4; chapter Sec. 3.4, 4.3).

- The pressure solve (PETSc CG + BoomerAMG) against scipy's sparse direct solver on the same
  network, conductances and boundary conditions (`wetcd permeability` writes them).
- The permeability of dense random packings against the Kozeny-Carman estimate.
- Imbibition from a reservoir: liquid volume = time integral of the reservoir inflow; the front
  advances without gravity and stops under gravity where hydrostatics balances the capillary
  pressure; restart and repeat are bitwise.
"""
import math
import subprocess

import h5py
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from pendular_scenes import MPIRUN, fixed_packing_yaml, mpirun_ok, run_ok


def packing_scene(path, name, count, solid_fraction, size, seed=5, extra=""):
    """A fixed random packing between walls at z = 0 and z = size[2], periodic in x and y."""
    liquid = f"liquid: {{model: pressure, surface_tension: 1, viscosity: 1, reservoir_pressure: -3{extra}}}\n"
    path.write_text(fixed_packing_yaml(name, count, solid_fraction, size, liquid, seed=seed))
    return path


def box_for(count, solid_fraction, radius=1.0, aspect=1.5):
    """Box (lx = ly, lz = aspect lx) holding `count` spheres of `radius` at `solid_fraction`."""
    volume = count * 4 / 3 * math.pi * radius ** 3 / solid_fraction
    lx = (volume / aspect) ** (1 / 3)
    return (round(lx, 4), round(lx, 4), round(aspect * lx, 4))


def read_permeability(path):
    with h5py.File(path, "r") as f:
        g = {k: f["/pores/" + k][...] for k in f["/pores"]}
        attrs = {k: float(v) for k, v in f.attrs.items()}
    return g, attrs


def scipy_pressures(g):
    """The same problem solved independently: sparse Laplacian over unknown cells, Dirichlet cells
    (fixed = 1: p = 1, fixed = 2: p = 0) on the right-hand side, scipy's direct solver."""
    fixed = g["cell_fixed"]
    cells = g["face_cells"]
    cond = g["face_conductance"]
    inner = cells[:, 1] >= 0
    a, b, c = cells[inner, 0], cells[inner, 1], cond[inner]
    n = len(fixed)
    p_fixed = np.where(fixed == 1, 1.0, 0.0)
    unknown = np.flatnonzero(fixed == 0)
    index = -np.ones(n, dtype=np.int64)
    index[unknown] = np.arange(len(unknown))
    rows, cols, vals = [], [], []
    rhs = np.zeros(len(unknown))
    for x, y in ((a, b), (b, a)):
        ux = index[x] >= 0
        rows.append(index[x[ux]]), cols.append(index[x[ux]]), vals.append(c[ux])  # diagonal
        both = ux & (index[y] >= 0)
        rows.append(index[x[both]]), cols.append(index[y[both]]), vals.append(-c[both])
        to_fixed = ux & (index[y] < 0)
        np.add.at(rhs, index[x[to_fixed]], c[to_fixed] * p_fixed[y[to_fixed]])
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(len(unknown), len(unknown)))
    p = p_fixed.copy()
    p[unknown] = spla.spsolve(A.tocsc(), rhs)
    q = c * (p[a] - p[b])
    inflow = np.sum(q[(fixed[a] == 1) & (fixed[b] != 1)]) - np.sum(q[(fixed[b] == 1) & (fixed[a] != 1)])
    outflow = np.sum(q[(fixed[b] == 2) & (fixed[a] != 2)]) - np.sum(q[(fixed[a] == 2) & (fixed[b] != 2)])
    return p, inflow, outflow


@pytest.fixture(scope="module")
def network_2000(tmp_path_factory, run_wetcd):
    base = tmp_path_factory.mktemp("pores2000")
    scene = packing_scene(base / "p.yaml", "p2000", 2000, 0.60, box_for(2000, 0.60))
    out = run_ok(run_wetcd, ["permeability", scene, "--output", base / "k.h5"])
    print(out)
    return base, scene


def test_pressure_solve_matches_scipy_on_2000_grains(network_2000):
    base, _ = network_2000
    g, attrs = read_permeability(base / "k.h5")
    p_ref, inflow_ref, outflow_ref = scipy_pressures(g)
    p = g["cell_pressure"]
    err = np.max(np.abs(p - p_ref)) / np.max(np.abs(p_ref))
    flux_err = abs(attrs["inflow"] - inflow_ref) / abs(inflow_ref)
    balance = abs(attrs["inflow"] - attrs["outflow"]) / abs(attrs["inflow"])
    print(f"cells {len(p)}, unknowns {np.sum(g['cell_fixed'] == 0)}, max |p - p_scipy| / max p = {err:.2e}, "
          f"|Q - Q_scipy| / Q = {flux_err:.2e}, |Q_in - Q_out| / Q_in = {balance:.2e}, "
          f"scipy's own balance {abs(inflow_ref - outflow_ref) / inflow_ref:.2e}, {attrs['iterations']:.0f} iterations")
    assert len(p) > 10000
    assert err < 1e-8
    assert flux_err < 1e-10
    assert balance < 1e-10


def test_pressure_solve_on_two_ranks_agrees(network_2000, wetcd_exe):
    base, scene = network_2000
    mpirun_ok(wetcd_exe, 2, ["permeability", scene, "--output", base / "k2.h5"])
    g1, a1 = read_permeability(base / "k.h5")
    g2, a2 = read_permeability(base / "k2.h5")
    assert np.array_equal(g1["face_conductance"], g2["face_conductance"])  # the same network
    err = np.max(np.abs(g1["cell_pressure"] - g2["cell_pressure"]))
    print(f"1 vs 2 ranks: max |dp| = {err:.2e}, k {a1['permeability']:.12g} vs {a2['permeability']:.12g}")
    assert err < 1e-9
    assert abs(a1["permeability"] - a2["permeability"]) < 1e-9 * a1["permeability"]


def kozeny_carman(solid_fraction, radius):
    """k = eps^3 d^2 / (180 (1 - eps)^2), eps the porosity, d = 2 R (Carman 1937)."""
    eps = 1 - solid_fraction
    return eps ** 3 * (2 * radius) ** 2 / (180 * (1 - eps) ** 2)


def test_permeability_of_a_dense_packing_against_kozeny_carman(tmp_path, run_wetcd):
    ratios = []
    for count in (500, 1000, 2000):
        scene = packing_scene(tmp_path / f"d{count}.yaml", f"d{count}", count, 0.64, box_for(count, 0.64), seed=11)
        run_ok(run_wetcd, ["permeability", scene, "--output", tmp_path / f"d{count}.h5"])
        with h5py.File(tmp_path / f"d{count}.h5", "r") as f:
            k = float(f.attrs["permeability"])
        # the grains' radius after growth: solid fraction of the box between the walls
        size = box_for(count, 0.64)
        radius = (0.64 * size[0] * size[1] * size[2] / count / (4 / 3 * math.pi)) ** (1 / 3)
        ratios.append(k / kozeny_carman(0.64, radius))
        print(f"N = {count}: k = {k:.5g}, Kozeny-Carman {kozeny_carman(0.64, radius):.5g}, ratio {ratios[-1]:.4f}")
    # The network model (Hagen-Poiseuille throats of r_eff = (r_c + r_e)/2 between cell centres)
    # is an estimate of its own; the ratio is stated in docs/VALIDATION.md. Here: the order of
    # magnitude, and convergence with the domain size.
    assert 0.2 < ratios[-1] < 5
    assert abs(ratios[-1] - ratios[-2]) < 0.1 * ratios[-1]


def read_series(path):
    import csv
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def imbibition_scene(path, name, extra_liquid="", gravity="[0, 0, 0]", steps=400, count=600, every=10,
                     checkpoint_every=0):
    size = box_for(count, 0.62, aspect=2.0)
    packing_scene(path, name, count, 0.62, size, seed=21, extra=extra_liquid)
    text = path.read_text().replace("time: {dt: 1, steps: 1}", f"time: {{dt: 1, steps: {steps}}}")
    text = text.replace("output: {every: 1}",
                        f"output: {{every: {every}, snapshot_every: {steps // 4}, checkpoint_every: {checkpoint_every}}}")
    text = text.replace("contact: {friction: 0}", f"contact: {{friction: 0}}\ngravity: {gravity}")
    path.write_text(text)
    return path, size


@pytest.fixture(scope="module")
def front(tmp_path_factory, run_wetcd):
    base = tmp_path_factory.mktemp("front")
    scene, size = imbibition_scene(base / "front.yaml", "front", steps=1280, every=64)
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 5,"))
    run_ok(run_wetcd, ["run", scene, "--output", base / "out"])
    return base, scene, size


def test_liquid_volume_is_the_integral_of_the_reservoir_inflow(front):
    base, _, _ = front
    s = read_series(base / "out" / "series.csv")
    scale = np.max(np.abs(s["reservoir_inflow"]))
    drift = np.max(np.abs(s["liquid_volume"] - s["reservoir_inflow"])) / scale
    print(f"final liquid {s['liquid_volume'][-1]:.6g}, inflow {s['reservoir_inflow'][-1]:.6g}, "
          f"max |V - Q| / Q = {drift:.2e}, filled {s['pores_filled'].sum():.0f}, drained {s['pores_drained'].sum():.0f}")
    assert scale > 0
    assert drift < 1e-10
    # the snapshot's cells hold what the series says
    last = sorted((base / "out").glob("snap_*.h5"))[-1]
    with h5py.File(last, "r") as f:
        state = f["/pores/cell_state"][...]
        content = f["/pores/cell_content"][...]
    held = np.sum(content[(state == 1) | (state == 2)])
    assert abs(held - s["liquid_volume"][-1]) <= 1e-12 * held


def test_front_advances_without_gravity_like_washburn(front):
    """Constant capillary suction through a growing saturated column: the invaded volume grows
    like sqrt(t) (Washburn 1921); the front moves away from the entry all along."""
    base, _, size = front
    s = read_series(base / "out" / "series.csv")
    t, n, z = s["time"], s["saturated_pores"], s["front_height"]
    late = t >= 0.25 * t[-1]
    slope = np.polyfit(np.log(t[late]), np.log(n[late]), 1)[0]
    print(f"front height {z[0]:.2f} -> {z[-1]:.2f}, saturated pores {n[1]:.0f} -> {n[-1]:.0f}, "
          f"d ln N / d ln t = {slope:.3f}")
    assert 0.35 < slope < 0.65
    # under constant suction a pore drains only where a newly filling one draws its neighbour's
    # menisci below d1; pores toggling full / filling (the model before the filling pores'
    # complementarity: 4744 drains per 1252 fills here) would show as many drains as fills
    filled, drained = s["pores_filled"].sum(), s["pores_drained"].sum()
    print(f"filled {filled:.0f}, drained {drained:.0f}")
    assert drained < 0.1 * filled
    assert z[-1] < z[0] - 4.0  # two grain diameters beyond the entry layer's front (t = 0)
    assert np.all(np.diff(z[late]) < 0.5)  # no retreat beyond a fraction of a grain


@pytest.mark.parametrize("p_res", [-0.01, -20.0])
def test_extreme_reservoir_pressures_keep_every_content_non_negative(tmp_path, run_wetcd, p_res):
    """Nearly flat menisci (P R / gamma = -0.01: the entry invades almost everything, its menisci
    are far too wide for the throats next to the walls) and a suction no meniscus overcomes
    (-20: hardly a pore fills). Both once drove contents far below zero (-4e5 and -5e4 pore volumes,
    conserved all the same), so the check is on every cell, not only on the balance."""
    scene, _ = imbibition_scene(tmp_path / "x.yaml", "extreme", steps=200, every=20)
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 5,")
                     .replace("reservoir_pressure: -3", f"reservoir_pressure: {p_res}"))
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "out"])
    s = read_series(tmp_path / "out" / "series.csv")
    with h5py.File(sorted((tmp_path / "out").glob("snap_*.h5"))[-1], "r") as f:
        state = f["/pores/cell_state"][...]
        content = f["/pores/cell_content"][...]
        volume = f["/pores/cell_volume"][...]
    liquid = (state == 1) | (state == 2)
    worst = np.min(content[liquid] / np.abs(volume[liquid]))
    scale = max(np.max(np.abs(s["reservoir_inflow"])), 1e-300)
    drift = np.max(np.abs(s["liquid_volume"] - s["reservoir_inflow"])) / scale
    print(f"P_res {p_res}: {liquid.sum()} liquid cells, smallest content / |pore volume| {worst:.1e}, "
          f"liquid {s['liquid_volume'][-1]:.6g}, |V - Q| / Q {drift:.1e}, substeps of the last step "
          f"{s['liquid_substeps'][-1]:.0f}")
    assert liquid.sum() >= 1
    assert worst > -1e-9
    assert np.all(s["liquid_volume"] >= -1e-9 * scale)
    assert drift < 1e-10


def test_the_fill_per_substep_converges_at_first_order_and_conserves_liquid(tmp_path, run_wetcd):
    """liquid.substep_fill bounds a cell's content change in a substep (the menisci's capacitance is
    linearised over it, fills and drains are checked between substeps). The liquid volume against
    time, against a run at 1/64: the error falls about in proportion to the fill (here 1.7 %, 0.43 %
    and 0.10 % of the final volume at 1, 1/4 and 1/16), and at every fill, fast's 1 included, the
    volume equals the inflow and no content goes negative."""
    scene, _ = imbibition_scene(tmp_path / "f.yaml", "fill", steps=200, every=20)
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 5,"))
    fills = [1, 0.25, 0.0625, 0.015625]
    volume = {}
    for fill in fills:
        out = tmp_path / f"fill_{fill}"
        run_ok(run_wetcd, ["run", scene, "--output", out, "--set", f"liquid.substep_fill={fill}"])
        s = read_series(out / "series.csv")
        scale = np.max(np.abs(s["reservoir_inflow"]))
        assert scale > 0
        assert np.max(np.abs(s["liquid_volume"] - s["reservoir_inflow"])) < 1e-10 * scale, fill
        with h5py.File(sorted(out.glob("snap_*.h5"))[-1], "r") as f:
            state, content = f["/pores/cell_state"][...], f["/pores/cell_content"][...]
            pore = np.abs(f["/pores/cell_volume"][...])
        liquid = (state == 1) | (state == 2)
        assert np.min(content[liquid] / pore[liquid]) > -1e-9, fill
        volume[fill] = s["liquid_volume"]
    finest = volume[fills[-1]]
    error = {f: float(np.max(np.abs(volume[f] - finest)) / finest[-1]) for f in fills[:-1]}
    print("largest liquid volume error against fill 1/64: " + ", ".join(f"{f:g}: {e:.2e}" for f, e in error.items()))
    # a quarter of the fill: at most half the error (first order gives a quarter)
    assert error[0.25] < 0.5 * error[1]
    assert error[0.0625] < 0.5 * error[0.25]
    assert error[0.0625] < 3e-3  # the reference preset's fill: within 0.3 % of the finest


def rise(tmp_path, run_wetcd, rho_g, steps=300):
    # Long steps (dt = 500, t = 1.5e5, about ten times the time to rise half way): the run is about
    # the state at rest, and the step control halves where the front moves fast.
    scene, size = imbibition_scene(tmp_path / f"rise{rho_g}.yaml", "rise", gravity=f"[0, 0, {-rho_g}]",
                                   extra_liquid=", density: 1, entry_side: bottom", steps=steps, every=20)
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 500,"))
    out = tmp_path / f"rise{rho_g}"
    run_ok(run_wetcd, ["run", scene, "--output", out])
    return read_series(out / "series.csv"), sorted(out.glob("snap_*.h5"))[-1], size


def test_capillary_rise_stops_where_hydrostatics_balances_the_suction(tmp_path, run_wetcd):
    """Entry at the bottom against gravity: the front stops where the hydrostatic drop rho_l g dz
    has used up what the reservoir's pressure leaves for invasion. At rest the liquid column is
    hydrostatic (p + rho_l g z the reservoir's potential, -3 here at the entry edge) and the
    height scales as 1 / (rho_l g) (Jurin's law)."""
    heights = {}
    for rho_g in (0.1, 0.2):
        s, snap, size = rise(tmp_path, run_wetcd, rho_g)
        z = s["front_height"]
        heights[rho_g] = z[-1] - z[0]
        with h5py.File(snap, "r") as f:
            state = f["/pores/cell_state"][...]
            p = f["/pores/cell_pressure"][...]
            zc = f["/pores/cell_centre"][...][:, 2]
            z_edge = np.min(f["/particles/position"][...][:, 2])
        column = (state == 2) & (zc < z[-1] - 2.0)
        phi = p[column] + rho_g * (zc[column] - z_edge)
        # the median saturated pore below the front (measured 1.8e-3 and 1.2e-5 at rho g = 0.1, 0.2)
        off = np.median(np.abs(phi + 3.0))
        moved = abs(z[-1] - z[int(0.8 * len(z))])
        print(f"rho g = {rho_g}: front {z[0]:.2f} -> {z[-1]:.2f} (last 20 % of the run: {moved:.3f}), "
              f"column of {column.sum()} saturated pores: median |p + rho g z - P_res| = {off:.2e}, "
              f"saturated {s['saturated_pores'][-1]:.0f}")
        assert moved < 0.5
        assert off < 0.01 * 3.0
    ratio = heights[0.1] / heights[0.2]
    print(f"rise heights {heights}, ratio {ratio:.3f} (Jurin: 2)")
    assert 1.5 < ratio < 2.5


def pores_datasets(path):
    with h5py.File(path, "r") as f:
        return {k: f["/pores/" + k][...] for k in f["/pores"]}


def test_restart_continues_bitwise_and_two_ranks_agree(tmp_path, run_wetcd, wetcd_exe):
    # pressure_tolerance 1e-14: at the default 1e-12 (relative to |b|, which the entry cells'
    # Dirichlet couplings dominate) the 1- and 2-rank solves differ by up to 4e-7 in liquid volume
    # (measured; the system's conditioning), at 1e-14 by 1e-12.
    scene, _ = imbibition_scene(tmp_path / "r.yaml", "restart", steps=40, every=10, checkpoint_every=20,
                                extra_liquid=", pressure_tolerance: 1e-14")
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 5,"))
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "full"])
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "again"])
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "half", "--set", "time.steps=20"])
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "half", "--restart",
                       tmp_path / "half" / "checkpoint_00000020.h5"])
    full = pores_datasets(tmp_path / "full" / "checkpoint_00000040.h5")
    for other in ("again", "half"):
        d = pores_datasets(tmp_path / other / "checkpoint_00000040.h5")
        for k in full:
            assert np.array_equal(full[k], d[k]), (other, k)
    s_full, s_half = read_series(tmp_path / "full" / "series.csv"), read_series(tmp_path / "half" / "series.csv")
    for k in ("liquid_volume", "reservoir_inflow", "saturated_pores", "front_height"):
        assert np.array_equal(s_full[k], s_half[k]), k
    # 2 ranks: the same network, the linear system split over the ranks
    mpirun_ok(wetcd_exe, 2, ["run", scene, "--output", tmp_path / "two"])
    s_two = read_series(tmp_path / "two" / "series.csv")
    rel = np.max(np.abs(s_two["liquid_volume"] - s_full["liquid_volume"])) / np.max(s_full["liquid_volume"])
    print(f"1 vs 2 ranks over 40 steps: saturated {s_full['saturated_pores'][-1]:.0f} vs "
          f"{s_two['saturated_pores'][-1]:.0f}, max relative liquid volume difference {rel:.2e}")
    assert np.array_equal(s_two["saturated_pores"], s_full["saturated_pores"])
    assert rel < 1e-8


def log_view_count(stdout, event):
    """Calls of a PETSc event summed over the stages of a -log_view table."""
    counts = [int(f[1]) for f in (line.split() for line in stdout.splitlines())
              if len(f) > 2 and f[0] == event and f[1].isdigit()]
    assert counts, f"{event} not in the -log_view output"
    return sum(counts)


def test_kept_amg_hierarchy_gives_the_same_imbibition(tmp_path, run_wetcd):
    """-pressure_reuse_iterations (docs/PRESSURE_SOLVER.md): one AMG hierarchy kept across the
    filling pores' active-set passes, the substeps and the steps gives the fresh setups' fills,
    front and liquid within the solver tolerance, the liquid balance to round-off, and far fewer
    setups than solves."""
    scene, _ = imbibition_scene(tmp_path / "k.yaml", "kept", steps=40, every=10,
                                extra_liquid=", pressure_tolerance: 1e-14")
    scene.write_text(scene.read_text().replace("time: {dt: 1,", "time: {dt: 5,"))
    out_fresh = run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "fresh", "-log_view"])
    out_kept = run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "kept", "-log_view",
                                  "-pressure_reuse_iterations", "30"])
    fresh, kept = read_series(tmp_path / "fresh" / "series.csv"), read_series(tmp_path / "kept" / "series.csv")
    solves = log_view_count(out_kept, "KSPSolve")
    setups_fresh, setups_kept = log_view_count(out_fresh, "PCSetUp"), log_view_count(out_kept, "PCSetUp")
    rel = np.max(np.abs(kept["liquid_volume"] - fresh["liquid_volume"])) / np.max(fresh["liquid_volume"])
    balance = np.max(np.abs(kept["liquid_volume"] - kept["reservoir_inflow"])) / np.max(kept["reservoir_inflow"])
    dz = np.max(np.abs(kept["front_height"] - fresh["front_height"]))
    print(f"kept vs fresh over 40 steps: saturated {kept['saturated_pores'][-1]:.0f} vs "
          f"{fresh['saturated_pores'][-1]:.0f}, liquid volume {rel:.2e}, front {dz:.2e}, balance {balance:.2e}; "
          f"AMG setups {setups_kept} (fresh: {setups_fresh}) for {solves} solves")
    assert np.array_equal(kept["saturated_pores"], fresh["saturated_pores"])
    assert np.array_equal(kept["pores_drained"], fresh["pores_drained"])
    assert rel < 1e-8
    assert dz < 1e-8
    assert balance < 1e-12
    assert setups_fresh >= solves
    assert setups_kept < solves / 3
