"""A scene models only what it needs (issue 16): a dry scene builds no liquid or pore network, a
pendular scene no pore network, a fixed packing no contact solve, a scene without a stress wall no
wall unknowns. profile.json lists the stages a run had (with their seconds) and, among its counters,
`wall_unknowns` (the stress walls the contact solve carries as bodies); the checkpoint shows which
state was built. Each case is a short run of a small scene (a few seconds in all).
"""
import json

import h5py
import pytest

from pendular_scenes import PULL_SCENE, fixed_packing_yaml, run_ok

DRY_STAGES = ["neighbour_search", "predict", "contact_solve", "integrate"]
LIQUID_STAGES = {"capillary_cohesion", "bridge_update", "pore_forces", "pore_liquid", "funicular_motion",
                 "funicular_source", "funicular_film", "funicular_relax"}
PORE_STAGES = {"pore_forces", "pore_liquid", "funicular_motion", "funicular_source", "funicular_film",
               "funicular_relax"}

DRY_SCENE = """\
name: dry
domain: {{min: [0, 0, 0], max: [6, 6, 12], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [[1, 1, 0.5, 0.5], [3, 3, 0.5, 0.5], [2, 2, 1.5, 0.5], [4.5, 1.5, 3, 0.5]]  # two on the floor
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
{lid}solver: {{tolerance: 1e-3, max_iterations: 50}}
time: {{dt: 0.01, steps: 20}}
output: {{every: 10}}
"""


def run_scene(run_wetcd, tmp_path, name, text):
    scene = tmp_path / f"{name}.yaml"
    scene.write_text(text)
    out = tmp_path / name
    run_ok(run_wetcd, ["run", scene, "--output", out])
    profile = json.loads((out / "profile.json").read_text())
    checkpoint = sorted(out.glob("checkpoint_*.h5"))[-1]
    with h5py.File(checkpoint, "r") as f:
        groups = set(f.keys())
        particle_sets = set(f["particles"].keys())
    header = (out / "series.csv").read_text().splitlines()[0].split(",")
    return profile, groups, particle_sets, header


def stages(profile):
    return [name for name in profile["stages"] if name != "finite_check"]


def test_dry_scene_builds_no_liquid_and_no_wall_unknowns(run_wetcd, tmp_path):
    profile, groups, particle_sets, header = run_scene(run_wetcd, tmp_path, "dry", DRY_SCENE.format(lid=""))
    assert stages(profile) == DRY_STAGES
    assert not LIQUID_STAGES & set(profile["stages"])
    assert profile["wall_unknowns"] == 0  # the floor is prescribed: no body of the solve
    assert profile["contact_updates"] > 0  # (the contact solve did run)
    assert not {"bridges", "pores", "clusters"} & groups
    assert "film_volume" not in particle_sets
    assert "liquid_volume" not in header


def test_a_stress_wall_is_the_one_wall_unknown(run_wetcd, tmp_path):
    # positive control for wall_unknowns: the same scene with a stress-controlled lid
    lid = "  - {name: lid, point: [0, 0, 11], normal: [0, 0, -1], stress: 0.1}\n"
    profile, _, _, _ = run_scene(run_wetcd, tmp_path, "lid", DRY_SCENE.format(lid=lid))
    assert stages(profile) == DRY_STAGES
    assert profile["wall_unknowns"] == 1


def test_pendular_scene_builds_bridges_but_no_pore_network(run_wetcd, tmp_path):
    text = PULL_SCENE.replace("steps: 200", "steps: 10").replace("every: 1, snapshot_every: 1", "every: 5")
    profile, groups, particle_sets, header = run_scene(run_wetcd, tmp_path, "pendular", text)
    assert stages(profile) == ["neighbour_search", "capillary_cohesion", "predict", "contact_solve", "integrate",
                               "bridge_update"]
    assert not PORE_STAGES & set(profile["stages"])
    assert profile["wall_unknowns"] == 0  # no walls at all
    assert "bridges" in groups and "film_volume" in particle_sets
    assert not {"pores", "clusters"} & groups


def fixed_packing(liquid):
    return fixed_packing_yaml("fixed", 60, 0.5, (6.0, 6.0, 9.0), liquid, steps=3)


def test_fixed_dry_packing_runs_no_stage_at_all(run_wetcd, tmp_path):
    profile, groups, _, _ = run_scene(run_wetcd, tmp_path, "fixed_dry", fixed_packing(""))
    assert stages(profile) == []
    assert profile["contact_updates"] == 0 and profile["wall_unknowns"] == 0
    assert not {"bridges", "pores", "clusters"} & groups


def test_fixed_pressure_packing_has_no_contact_solve(run_wetcd, tmp_path):
    liquid = "liquid: {model: pressure, surface_tension: 1, viscosity: 1, reservoir_pressure: -3}\n"
    profile, groups, _, header = run_scene(run_wetcd, tmp_path, "fixed_pressure", fixed_packing(liquid))
    assert stages(profile) == ["pore_liquid"]  # no neighbour search, no contact solve, no pore forces
    assert profile["contact_updates"] == 0 and profile["wall_unknowns"] == 0
    assert "pores" in groups and "bridges" not in groups
    assert "liquid_volume" in header
