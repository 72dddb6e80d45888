"""ParaView opens wetcd's output (issue 17): postproc/paraview/render.py under Debian's
ParaView 5.11 (pvbatch, under xvfb-run where there is no display) reads snapshots.xdmf and
pores.xdmf of a short funicular run on moving grains, renders the grains coloured by speed and
the liquid cells coloured by pressure to PNG, and reports what it read. The report must match
the HDF5 files read here with h5py (the grain count, the speed range, the number of liquid
cells and their pressure range), and each image must show the scene: a twentieth of it or more
differs from the background, and the grains' image holds both ends of the colour map (speeds
vary over the packing).

Needs the Debian packages paraview, python3-paraview and xvfb (scripts/install_deps.sh installs
them); skipped with a message without them, except where the environment variable CI is set.
"""
import json
import os
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest
from matplotlib import image

REPO = Path(__file__).resolve().parents[2]
RENDER = REPO / "postproc" / "paraview" / "render.py"
PVBATCH = shutil.which("pvbatch")
MISSING = None if PVBATCH else "pvbatch not found: apt-get install paraview python3-paraview xvfb"
if MISSING is None and not os.environ.get("DISPLAY") and shutil.which("xvfb-run") is None:
    MISSING = "no display and no xvfb-run: apt-get install xvfb"
if MISSING and os.environ.get("CI"):
    raise RuntimeError(f"test_paraview: {MISSING} (the environment variable CI is set: not skipped)")
pytestmark = pytest.mark.skipif(MISSING is not None, reason=MISSING or "")


@pytest.fixture(scope="module")
def rendered(tmp_path_factory, wetcd_exe):
    tmp = tmp_path_factory.mktemp("paraview")
    out = tmp / "out"
    run = subprocess.run([str(wetcd_exe), "run", str(REPO / "tests/scenes/funicular_moving.yaml"), "--output", str(out),
                          "--set", "time.steps=20", "--set", "output.snapshot_every=10"],
                         capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert run.returncode == 0, run.stderr[-2000:]
    command = [PVBATCH, str(RENDER), str(out), "--report", str(tmp / "report.json")]
    if not os.environ.get("DISPLAY"):
        # -noreset: by default Xvfb resets when its last client leaves, and a client that
        # connects during the reset is refused; pvbatch's own first, short connection made its
        # render window fail so in 3 of 8 runs ("bad X server connection"; 0 of 12 with it).
        command = ["xvfb-run", "-a", "-s", "-noreset -screen 0 1024x768x24"] + command
    pv = subprocess.run(command, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert pv.returncode == 0, (pv.stdout[-2000:], pv.stderr[-3000:])
    return out, json.loads((tmp / "report.json").read_text())


def test_paraview_reads_the_grains_and_the_liquid_of_the_last_snapshot(rendered):
    out, report = rendered
    assert report["time"] == pytest.approx(1.0) and report["pores_time"] == pytest.approx(1.0)  # 20 steps of dt 0.05
    with h5py.File(out / "snap_00000020.h5", "r") as f:
        speed = np.linalg.norm(f["particles/velocity"][()], axis=1)
        state = f["pores/cell_state"][()]
        pressure = f["pores/cell_pressure"][()]
    assert report["grains"] == len(speed) == 400
    # ParaView computes |v| itself, in double: to the round-off
    assert report["speed_range"] == pytest.approx([speed.min(), speed.max()], rel=1e-12)
    wet = state >= 1
    assert wet.sum() > 0
    assert report["liquid_cells"] == int(wet.sum())
    assert report["pressure_range"] == pytest.approx([pressure[wet].min(), pressure[wet].max()], rel=1e-12)


def scene_pixels(png):
    """The image's pixels left of the colour bar (the right 30 %), and the mask of those that are
    not the background (the colour of the top-left corner)."""
    rgb = image.imread(png)[..., :3]
    rgb = rgb[:, : int(0.7 * rgb.shape[1])]
    return rgb, np.abs(rgb - rgb[0, 0]).sum(axis=2) > 0.05


@pytest.mark.parametrize("name", ["render_grains.png", "render_liquid.png"])
def test_each_image_shows_the_scene(rendered, name):
    out, _ = rendered
    _, drawn = scene_pixels(out / name)
    assert drawn.mean() > 0.05, drawn.mean()  # measured: 0.34 (grains), 0.14 (liquid)


def test_the_grains_image_spans_the_colour_map(rendered):
    out, _ = rendered
    rgb, drawn = scene_pixels(out / "render_grains.png")
    r, b = rgb[..., 0][drawn], rgb[..., 2][drawn]
    red = ((r > 0.55) & (b < 0.35)).sum()   # the fast end of ParaView's "Cool to Warm"
    blue = ((b > 0.45) & (r < 0.35)).sum()  # the slow end
    assert red > 100 and blue > 100, (red, blue)
