"""The pressure model with moving grains (issue 4): the pore network follows the grains, is rebuilt
once it is no longer Delaunay, carries the liquid onto the new cells, and the liquid's forces move
the grains. Volume balance at every row, restart bitwise, 1 against 2 ranks."""
import h5py
import numpy as np

from pendular_scenes import mpirun_ok, run_ok
from test_pores import imbibition_scene, pores_datasets, read_series


def moving_scene(path, steps, checkpoint_every=0, extra_liquid=""):
    # 600 grains at 0.62 between walls, periodic in x and y, no gravity: the suction of the entry
    # (P R / gamma = -3 at R = 0.62 ... -4.8) pulls the grains; the liquid is 200 times less
    # viscous than in the fixed-grain tests so that it moves on the grains' time scale.
    scene, size = imbibition_scene(path, "moving", steps=steps, every=5, checkpoint_every=checkpoint_every,
                                   extra_liquid=extra_liquid)
    text = scene.read_text().replace("fixed: true", "fixed: false").replace("time: {dt: 1,", "time: {dt: 0.05,")
    scene.write_text(text.replace("viscosity: 1,", "viscosity: 0.005,"))
    return scene, size


def particles(path):
    with h5py.File(path, "r") as f:
        return {k: f["/particles/" + k][...] for k in ("id", "position", "velocity")}


def test_moving_grains_conserve_the_liquid_and_restart_bitwise(tmp_path, run_wetcd, wetcd_exe):
    scene, size = moving_scene(tmp_path / "m.yaml", steps=60, checkpoint_every=30)
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "full"])
    s = read_series(tmp_path / "full" / "series.csv")
    # the network was rebuilt and the grains were pulled
    rebuilds = int(np.sum(s["network_rebuilds"]))
    start = particles(tmp_path / "full" / "checkpoint_00000030.h5")
    end = particles(tmp_path / "full" / "checkpoint_00000060.h5")
    order0, order1 = np.argsort(start["id"]), np.argsort(end["id"])
    d = end["position"][order1] - start["position"][order0]
    for a in (0, 1):
        d[:, a] -= size[a] * np.round(d[:, a] / size[a])
    moved = np.max(np.linalg.norm(d, axis=1))
    volume, inflow = s["liquid_volume"], s["reservoir_inflow"]
    balance = np.max(np.abs(volume - inflow)) / np.max(volume)
    print(f"moving grains, 60 steps: {rebuilds} rebuilds, largest displacement over steps 30-60 {moved:.3f} (R 0.62), "
          f"saturated {s['saturated_pores'][-1]:.0f}, liquid force {s['liquid_force'][-1]:.3g}, "
          f"|volume - inflow| / volume {balance:.1e}")
    assert rebuilds >= 5
    assert moved > 0.05
    assert np.all(s["liquid_force"][1:] > 0)
    assert s["saturated_pores"][-1] > 20
    assert balance < 1e-10
    # restart from step 30 continues bitwise (the network is rebuilt at every checkpoint)
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "half", "--set", "time.steps=30"])
    run_ok(run_wetcd, ["run", scene, "--output", tmp_path / "half", "--restart",
                       tmp_path / "half" / "checkpoint_00000030.h5"])
    full_pores = pores_datasets(tmp_path / "full" / "checkpoint_00000060.h5")
    half_pores = pores_datasets(tmp_path / "half" / "checkpoint_00000060.h5")
    for k in full_pores:
        assert np.array_equal(full_pores[k], half_pores[k]), k
    half_end = particles(tmp_path / "half" / "checkpoint_00000060.h5")
    assert np.array_equal(end["position"][order1], half_end["position"][np.argsort(half_end["id"])])
    s_half = read_series(tmp_path / "half" / "series.csv")
    for k in ("liquid_volume", "reservoir_inflow", "saturated_pores", "front_height", "liquid_force"):
        assert np.array_equal(s[k], s_half[k]), k
    # 2 ranks: the grains split over the ranks, the network replicated
    mpirun_ok(wetcd_exe, 2, ["run", scene, "--output", tmp_path / "two"])
    s_two = read_series(tmp_path / "two" / "series.csv")
    balance_two = np.max(np.abs(s_two["liquid_volume"] - s_two["reservoir_inflow"])) / np.max(s_two["liquid_volume"])
    # The first ten steps, while the contact solve still converges (later the suction drives the
    # frictionless grains hard, NLGS reaches its 1000-sweep cap and the two runs drift apart like
    # any chaotic granular flow: 4.6e-3 at step 60). Measured 4.8e-8; the bound is NLGS's own
    # tolerance, 1e-5 in impulse change per sweep.
    early = s["step"] <= 10
    rel = np.max(np.abs(s_two["liquid_volume"][early] - volume[early])) / np.max(volume[early])
    print(f"2 ranks: saturated {s_two['saturated_pores'][-1]:.0f} vs {s['saturated_pores'][-1]:.0f} at step 60, "
          f"max relative liquid volume difference over steps 0-10 {rel:.2e}, balance {balance_two:.1e}")
    assert balance_two < 1e-10
    assert rel < 1e-5
