"""The NaN gap of input/shear_cell.yaml at step 19479 (issue 20), reduced to two grains, and how a
run reports a value that cannot be computed.

In the shear cell a grain (id 536) held a film of 3.08e-316 at step 19479. It formed a bridge with
a dry neighbour, and when another bridge of that neighbour ruptured, the redistribution asked for
the new bridge's Laplace pressure: the small-bridge similarity sqrt(V_table_min / V) overflowed to
infinity and 0 * inf gave the NaN gap. Here grain 0 carries a film of about 6e-321 (a gaussian
profile of width 0.074 two lengths off its centre) and rolls onto grain 1; with kappa = 1 the film
flow asks for the bridge's pressure in the step they touch. Before liquid.min_bridge_volume the
run stopped at step 51 with "BridgeTable::pressure: gap -nan"."""
import h5py
import numpy as np

from wetcd_post.series import read_series

SCENE = """\
name: denormal_film
domain: {{min: [-10, -10, -10], max: [10, 10, 40]}}
particles:
  density: 1
  list: [[-1.25, 0, 27, 1, 0.5, 0, 0], [1, 0, 27, 1, 0, 0, 0]]
contact: {{friction: 0.3}}
liquid:
  model: pendular
  profile: gaussian
  gaussian_amplitude: 1e-3
  gaussian_center: 25
  gaussian_width: 0.074
  kappa: 1
{extra}solver: {{tolerance: 1e-10, max_iterations: 100}}
time: {{dt: 0.01, steps: 80}}
output: {{every: 10, checkpoint_every: 40}}
"""


def test_a_film_of_a_denormal_volume_forms_no_bridge(run_wetcd, tmp_path):
    scene = tmp_path / "denormal.yaml"
    scene.write_text(SCENE.format(extra=""))
    out = tmp_path / "out"
    rc, _, err = run_wetcd(["run", scene, "--output", out])
    assert rc == 0, err
    s = read_series(out)
    assert s["step"][-1] == 80
    assert s["contacts"][-1] == 1  # the grains touch from step 51 on
    assert np.all(s["bridges"] == 0)  # 1.2e-320 R^3 lies below the default floor 1e-150 R^3
    # the liquid stays in the films, to the last bit
    assert np.all(s["liquid_volume"] == s["liquid_volume"][0]) and s["liquid_volume"][0] > 0
    with h5py.File(out / "checkpoint_00000080.h5", "r") as f:
        film = f["particles/film_volume"][()]
        assert film[0] > 0 and film[0] < 1e-300 and film.sum() == s["liquid_volume"][-1]
        assert f["bridges/ids"].shape[0] == 0


def test_a_bridge_law_failure_names_pair_stage_step_and_its_checkpoint_repeats_it(run_wetcd, tmp_path):
    # With the floor at the smallest double the bridge forms and its pressure cannot be computed.
    scene = tmp_path / "no_floor.yaml"
    scene.write_text(SCENE.format(extra="  min_bridge_volume: 5e-324\n"))
    out = tmp_path / "out"
    rc, _, err = run_wetcd(["run", scene, "--output", out])
    assert rc == 2, err
    message = err.strip().splitlines()[-1]
    for part in ("stage bridge_update of step 51", "bridge between grains 0 and 1", "V/R^3 = 1.16501e-320",
                 "raise liquid.min_bridge_volume", "checkpoint of step 50 written"):
        assert part in message, (part, message)
    checkpoint = out / "checkpoint_00000050.h5"
    with h5py.File(checkpoint, "r") as f:
        assert int(f.attrs["step"]) == 50
        assert np.isfinite(f["particles/position"][()]).all()
        assert f["bridges/ids"].shape[0] == 0  # the step's start: not yet bridged
    # the restart repeats the failing step exactly
    rc, _, err = run_wetcd(["run", scene, "--output", out, "--restart", checkpoint])
    assert rc == 2, err
    assert err.strip().splitlines()[-1] == message
