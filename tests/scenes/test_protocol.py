"""Scene protocols (`protocol:`, docs/SCENES.md): phases that override phase keys and end on a
condition, run one after the other in one run through the checkpoint of each phase's end.

- tests/scenes/protocol_lid.yaml: three phases with analytic ends (kinetic energy of a grain
  thrown up, a lid's position, a time at a doubled time step).
- tests/scenes/triaxial_protocol.yaml: the triaxial preparation (frictionless compaction by six
  stress walls to a solid fraction, friction on, compression at a strain rate with the strains
  counted from its start) against the same phases run by hand with restarts and --set: bitwise
  on one rank; and a restart inside its last phase, which continues bitwise.
"""
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from pendular_scenes import run_on_ranks
from wetcd_post.series import read_series

REPO = Path(__file__).resolve().parents[2]
LID = REPO / "tests" / "scenes" / "protocol_lid.yaml"
TRIAXIAL = REPO / "tests" / "scenes" / "triaxial_protocol.yaml"
IGNORED_COLUMNS = {"wall_seconds", "migrated"}


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def attributes(path):
    with h5py.File(path, "r") as f:
        return {k: f.attrs[k] for k in f.attrs}


def phase_ends(series):
    """The last step of each phase (the row where the phase column changes, and the last row)."""
    phase, step = series["phase"], series["step"]
    ends = [int(step[k]) for k in range(len(step) - 1) if phase[k + 1] != phase[k]]
    return ends + [int(step[-1])]


def test_lid_protocol_ends_each_phase_on_its_condition(wetcd_exe, tmp_path):
    out = tmp_path / "lid"
    stdout = run_on_ranks(wetcd_exe, 1, ["run", LID, "--output", out])
    s = read_series(out)
    e0, e1, e2 = phase_ends(s)
    row = {int(step): k for k, step in enumerate(s["step"])}
    # kinetic energy 0.5 m (1 - n dt)^2 (implicit Euler under gravity 1) falls to 0.066767 between
    # n = 49 (speed 0.51) and n = 50 (speed 0.5)
    mass = math.pi / 6
    assert e0 == 50
    assert s["kinetic_energy"][row[e0]] == pytest.approx(0.5 * mass * 0.5 ** 2, rel=1e-12)
    # the lid moves 0.005 a step from p . n = -5: the phase ends on the first step at or past -4
    lid = s["wall.lid.position"][row[e1]]
    assert lid >= -4 and lid - 0.005 < -4
    assert lid == pytest.approx(-5 + 0.005 * (e1 - e0), abs=1e-12)
    # 0.5 at dt 0.02 is 25 steps; the time goes on from the end of the first time step
    assert e2 - e1 == 25
    assert s["dt"][row[e2]] == 0.02 and s["dt"][row[e1]] == 0.01
    assert s["time"][row[e2]] == pytest.approx(0.01 * e1 + 0.02 * 25, abs=1e-12)
    assert s["wall.lid.position"][row[e2]] == lid  # at rest: the phase set its velocity to 0
    assert list(s["phase"][[row[e0], row[e1], row[e2]]]) == [0, 1, 2]
    # each phase's end is checkpointed, naming the phase that begins there
    for k, end in enumerate((e0, e1, e2)):
        a = attributes(out / f"checkpoint_{end:08d}.h5")
        assert a["protocol_phase"] == k + 1 and a["phase_start_step"] == end
    assert "phase 2 'rest' ended at step" in stdout
    # a restart from the end of the last phase has nothing left to do
    again = run_on_ranks(wetcd_exe, 1, ["run", LID, "--output", out, "--restart", out / f"checkpoint_{e2:08d}.h5"])
    assert "the protocol's 3 phases had ended" in again


@pytest.fixture(scope="module")
def triaxial_protocol_run(wetcd_exe, tmp_path_factory):
    out = tmp_path_factory.mktemp("triaxial") / "protocol"
    run_on_ranks(wetcd_exe, 1, ["run", TRIAXIAL, "--output", out, "--set", "output.checkpoint_every=50"])
    return out


def test_triaxial_protocol_equals_its_phases_by_hand(wetcd_exe, triaxial_protocol_run, tmp_path):
    """The scene without its protocol (--set protocol=null), run phase by phase with --set and
    restarts to the steps the protocol's phases ended at: every dataset of the final checkpoint
    identical (but /walls/initial_position, which the compression phase's zero_strain resets),
    every series row identical (but the strains, counted from another origin, and phase)."""
    p = read_series(triaxial_protocol_run)
    e0, e1, e2 = phase_ends(p)
    assert 0 < e0 < e1 == e0 + 20 < e2
    out = tmp_path / "by_hand"
    base = ["run", TRIAXIAL, "--output", out, "--set", "protocol=null", "--set", "output.checkpoint_every=50"]
    run_on_ranks(wetcd_exe, 1, [*base, "--set", "contact.friction=0", "--set", f"time.steps={e0 - 1}"])
    # the compaction ended on the first step at solid fraction 0.5715
    assert read_series(out)["solid_fraction"][-1] < 0.5715 <= p["solid_fraction"][list(p["step"]).index(e0)]
    run_on_ranks(wetcd_exe, 1, [*base, "--set", "contact.friction=0", "--set", f"time.steps={e0}",
                                "--restart", out / f"checkpoint_{e0 - 1:08d}.h5"])
    run_on_ranks(wetcd_exe, 1, [*base, "--set", "contact.friction=0.3", "--set", f"time.steps={e1}",
                                "--restart", out / f"checkpoint_{e0:08d}.h5"])
    run_on_ranks(wetcd_exe, 1, [*base, "--set", "walls.bottom.stress=null", "--set", "walls.top.stress=null",
                                "--set", "walls.top.strain_rate=1e-3", "--set", f"time.steps={e2}",
                                "--restart", out / f"checkpoint_{e1:08d}.h5"])
    a = datasets(triaxial_protocol_run / f"checkpoint_{e2:08d}.h5")
    b = datasets(out / f"checkpoint_{e2:08d}.h5")
    assert sorted(a) == sorted(b)
    for name in a:
        if name != "walls/initial_position":
            assert np.array_equal(a[name], b[name]), f"/{name} differs"
    h = read_series(out)
    rows = {int(step): k for k, step in enumerate(h["step"])}
    compared = 0
    for k, step in enumerate(p["step"]):
        if int(step) not in rows:
            continue
        for column in p:
            if column in IGNORED_COLUMNS | {"phase", "axial_strain", "volumetric_strain"}:
                continue
            if column in ("capped_steps", "displacement_exceeded", "neighbour_rebuilds") and int(step) == e0:
                continue  # counted since the previous row: the by-hand run has one at e0 - 1 that the protocol's has not
            assert p[column][k] == h[column][rows[int(step)]], (int(step), column)
        compared += 1
    assert compared >= len(p["step"]) - 1  # (the by-hand run has no row at e0 - 1 in the protocol's)


def test_triaxial_protocol_counts_strains_from_the_compression(triaxial_protocol_run):
    p = read_series(triaxial_protocol_run)
    e0, e1, e2 = phase_ends(p)
    row = {int(step): k for k, step in enumerate(p["step"])}
    k = row[e1]
    # the rows up to the compression's start hold strains of the first origin; at its start the
    # origin is reset (the first row after e1 counts from the walls at e1)
    assert p["axial_strain"][row[e2]] >= 0.005
    first = k + 1
    steps = p["step"][first] - e1
    # the top wall moves at v / L = 1e-3 over a fixed bottom: L_n = L_0 (1 - R dt)^n
    assert p["axial_strain"][first] == pytest.approx(1 - (1 - 1e-3 * 0.05) ** steps, abs=1e-12)
    with h5py.File(triaxial_protocol_run / f"checkpoint_{e2:08d}.h5", "r") as f:
        initial = f["/walls/initial_position"][...]
    with h5py.File(triaxial_protocol_run / f"checkpoint_{e1:08d}.h5", "r") as f:
        at_start = f["/walls/position"][...]
    assert np.array_equal(initial, at_start)


def test_restart_inside_the_compression_continues_bitwise(wetcd_exe, triaxial_protocol_run, tmp_path):
    p = read_series(triaxial_protocol_run)
    e0, e1, e2 = phase_ends(p)
    middle = 50 * ((e1 + e2) // 100)
    assert e1 < middle < e2
    out = tmp_path / "restarted"
    out.mkdir()
    for name in ("series.csv",):
        (out / name).write_bytes((triaxial_protocol_run / name).read_bytes())
    checkpoint = out / f"checkpoint_{middle:08d}.h5"
    checkpoint.write_bytes((triaxial_protocol_run / checkpoint.name).read_bytes())
    assert attributes(checkpoint)["protocol_phase"] == 2
    run_on_ranks(wetcd_exe, 1, ["run", TRIAXIAL, "--output", out, "--set", "output.checkpoint_every=50",
                                "--restart", checkpoint])
    a = datasets(triaxial_protocol_run / f"checkpoint_{e2:08d}.h5")
    b = datasets(out / f"checkpoint_{e2:08d}.h5")
    assert sorted(a) == sorted(b)
    for name in a:
        assert np.array_equal(a[name], b[name]), f"/{name} differs"
    whole, restarted = read_series(triaxial_protocol_run), read_series(out)
    for column in whole:
        if column not in IGNORED_COLUMNS:
            assert np.array_equal(whole[column], restarted[column]), column
