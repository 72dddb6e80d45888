"""The liquid a run reports is the liquid its files hold: for every liquid model, fixed and moving
grains, 1 and 2 ranks, the films plus bridges (pendular) or the pore contents (pressure) of the last
snapshot and of the last checkpoint equal the series' liquid_volume to round-off, and a restart
from the checkpoint goes on with that liquid.

The fixed pair failed before the checkpoint wrote the bridges of the set-up (issue 12): where no
grain moves there is no neighbour search, the bridges stayed id-keyed records, and the snapshot and
the checkpoint had an empty /bridges while the series showed one bridge of 0.0495; a restart then
ran with liquid_volume 0."""
import shutil

import h5py
import numpy as np
import pytest

from pendular_scenes import run_on_ranks, shear_scene
from test_pores_moving import moving_scene
from test_pores import imbibition_scene
from wetcd_post.series import read_series

MPIRUN = shutil.which("mpirun")

FIXED_PAIR = """\
name: fixed_pair
domain: {min: [-5, -5, -5], max: [5, 5, 5]}
particles:
  density: 1
  fixed: true
  list: [[-1, 0, 0, 1], [1, 0, 0, 1]]
liquid: {model: pendular, content: 6.5e-3}
time: {dt: 0.01, steps: 20}
output: {every: 5, snapshot_every: 20, checkpoint_every: 10}
"""


def liquid_in_file(path, model):
    with h5py.File(path, "r") as f:
        if model == "pendular":
            return float(np.sum(f["/particles/film_volume"][()]) + np.sum(f["/bridges/volume"][()])), \
                int(f["/bridges/ids"].shape[0])
        state, content = f["/pores/cell_state"][()], f["/pores/cell_content"][()]
        liquid = (state == 1) | (state == 2)  # filling and saturated cells (not the entry's)
        return float(np.sum(content[liquid])), int(np.sum(liquid & (content > 0)))


def scene_for(case, tmp_path):
    """(scene path, model, steps, checkpoint step)"""
    if case == "pendular_fixed":
        path = tmp_path / "fixed_pair.yaml"
        path.write_text(FIXED_PAIR)
        return path, "pendular", 20, 10
    if case == "pendular_moving":
        path = shear_scene(tmp_path, steps=200, count=250, snapshot_every=200)
        text = path.read_text().replace("output: {every: 100,", "output: {every: 100, checkpoint_every: 100,")
        path.write_text(text)
        return path, "pendular", 200, 100
    if case == "pressure_fixed":
        path, _ = imbibition_scene(tmp_path / "front.yaml", "front", steps=40, every=10, checkpoint_every=20)
        return path, "pressure", 40, 20
    path, _ = moving_scene(tmp_path / "moving.yaml", steps=20, checkpoint_every=10)
    return path, "pressure", 20, 10


@pytest.mark.parametrize("ranks", [1, 2])
@pytest.mark.parametrize("case", ["pendular_fixed", "pendular_moving", "pressure_fixed", "pressure_moving"])
def test_the_files_hold_the_liquid_of_the_series(wetcd_exe, case, ranks, tmp_path):
    if ranks > 1 and MPIRUN is None:
        pytest.skip("mpirun not installed")
    scene, model, steps, middle = scene_for(case, tmp_path)
    out = tmp_path / "out"
    run_on_ranks(wetcd_exe, ranks, ["run", scene, "--output", out])
    s = read_series(out)
    assert s["step"][-1] == steps
    volume = s["liquid_volume"]
    assert volume[-1] > 0
    by_step = dict(zip(s["step"].astype(int), volume))
    for path in (sorted(out.glob("snap_*.h5"))[-1], out / f"checkpoint_{middle:08d}.h5",
                 out / f"checkpoint_{steps:08d}.h5"):
        with h5py.File(path, "r") as f:
            step = int(f.attrs["step"])
        held, structures = liquid_in_file(path, model)
        assert structures > 0, f"{path.name}: no bridge or saturated pore, the case would prove nothing"
        assert abs(held - by_step[step]) <= 1e-12 * by_step[step], (case, path.name, held, by_step[step])
    # a restart from the middle checkpoint goes on with its liquid: the same rows as the whole run
    again = tmp_path / "again"
    again.mkdir()
    shutil.copy(out / "series.csv", again / "series.csv")
    run_on_ranks(wetcd_exe, ranks, ["run", scene, "--output", again, "--restart", out / f"checkpoint_{middle:08d}.h5"])
    r = read_series(again)
    assert np.array_equal(r["step"], s["step"])
    assert np.array_equal(r["liquid_volume"], s["liquid_volume"]), (case, r["liquid_volume"], s["liquid_volume"])
