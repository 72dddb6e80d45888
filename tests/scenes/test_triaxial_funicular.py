"""Funicular liquid in a closed box of six moving walls (input/triaxial_funicular.yaml, the
Fig. 20 study of docs/FUNICULAR.md): at Wc = 0.002 the liquid must stay in bridges and cannot
fill pores whose free volume exceeds all the liquid there is. Before the walls' throats were
closed (a throat of one grain and two wall feet holds no meniscus) and the edges to wall feet
stopped carrying the bridge of the foot's grain, 33 "trimers" formed on wall throats at the
start and the first network rebuild filled 4189 of the 4304 pores (1418 of free volume) with
2.9 of liquid. The restart is in test_restart_bitwise.py."""
from pathlib import Path

import h5py
import numpy as np

from pendular_scenes import run_on_ranks
from wetcd_post.series import read_series

REPO = Path(__file__).resolve().parents[2]
SCENE = REPO / "input" / "triaxial_funicular.yaml"


def test_little_liquid_in_a_wall_box_stays_in_bridges(wetcd_exe, tmp_path):
    out = tmp_path / "out"
    # no condensation: Wc stays at 0.002; six steps take the network through rebuilds
    run_on_ranks(wetcd_exe, 1, ["run", SCENE, "--output", out, "--set", "time.steps=6", "--set", "output.every=1",
                                "--set", "protocol.0.set.liquid.source.rate=0"])
    s = read_series(out)
    assert s["network_rebuilds"].sum() >= 2
    liquid = s["liquid_volume"]
    assert np.max(np.abs(liquid - liquid[0])) <= 1e-12 * liquid[0]
    # 2.9 of liquid over 1422 bridges: 0.002 R^3 a bridge, far below the 0.0625 R^3 at which two
    # bridges on touching equal grains meet (docs/FUNICULAR.md, Morphology statistics): no cluster
    for c in ("clusters", "n_trimers", "n_pentamers", "n_heptamers", "n_tetrahedral", "n_large", "filled_pores"):
        assert np.all(s[c] == 0), c
    assert np.all(s["n_bridges"] == s["n_bridges"][0]) and s["n_bridges"][0] > 1000
    # and whatever the criteria did, a filled pore holds its free volume of liquid
    with h5py.File(out / "checkpoint_00000006.h5", "r") as f:
        volume, state = f["pores/cell_volume"][()], f["pores/cell_state"][()]
    assert volume[state == 2].sum() <= liquid[-1]
