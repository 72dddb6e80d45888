"""Malformed input must fail cleanly: exit code 1, a message on stderr that names the file and the
offending key, and no output directory (nothing half-written).

Every case starts from BASE_SCENE (a box with a floor wall and two explicit grains), changes one
thing, writes the result into tmp_path as its own scene file and runs
`wetcd run SCENE --output tmp_path/out_CASE`. Positive controls show that the base scene (and its
file and generate variants) do run, so the bad-input tests cannot pass by everything exiting 1.
"""
import copy
import json
import os
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]

BASE_SCENE = {
    "name": "base",
    "domain": {"min": [0, 0, 0], "max": [4, 4, 4]},
    "gravity": [0, 0, -1],
    "particles": {"density": 1.0, "list": [[1, 1, 1, 0.5], [2.5, 1, 1, 0.5]]},
    "walls": [{"name": "floor", "point": [0, 0, 0], "normal": [0, 0, 1]}],
    "time": {"dt": 0.01, "steps": 5},
}

# --------------------------------------------------------------------------------------------
# A small YAML writer (no PyYAML in the venv): maps in block style, lists and list items in flow
# style, strings double-quoted (JSON strings are valid YAML).


def _flow(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, float) and v in (float("inf"), float("-inf")):
        return ".inf" if v > 0 else "-.inf"
    return repr(v)


def to_yaml(d: dict, indent: int = 0) -> str:
    pad = " " * indent
    lines = []
    for k, v in d.items():
        if isinstance(v, dict) and v:
            lines.append(f"{pad}{k}:")
            lines.append(to_yaml(v, indent + 2).rstrip("\n"))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            lines.append(f"{pad}{k}:")
            lines.extend(f"{pad}  - {_flow(x)}" for x in v)
        else:
            lines.append(f"{pad}{k}: {_flow(v)}")
    return "\n".join(lines) + "\n"


def base_scene() -> dict:
    return copy.deepcopy(BASE_SCENE)


def write_scene(path: Path, scene: dict) -> Path:
    path.write_text(to_yaml(scene))
    return path


# --------------------------------------------------------------------------------------------
# The malformed cases.


@dataclass
class Case:
    id: str
    mutate: Optional[Callable] = None  # mutate(scene, tmp_path); return a str to use as raw file text
    args: list = field(default_factory=list)  # extra command-line arguments
    expect: list = field(default_factory=list)  # substrings stderr must hold (the key, quoted)
    names_scene: bool = True  # stderr must name the scene file path
    write_file: bool = True  # False: the scene file does not exist


def _set(path: str, value):
    """Mutation that sets the dotted key path (list indices as numbers) to value."""

    def mutate(scene, _tmp):
        parts = path.split(".")
        node = scene
        for p in parts[:-1]:
            node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
        if isinstance(node, list):
            node[int(parts[-1])] = value
        else:
            node[parts[-1]] = value

    return mutate


def _drop(path: str):
    def mutate(scene, _tmp):
        parts = path.split(".")
        node = scene
        for p in parts[:-1]:
            node = node[int(p)] if isinstance(node, list) else node[p]
        del node[parts[-1]]

    return mutate


def _particle_file(rows_text: str, name: str = "grains.txt"):
    """Mutation: grains from a text file written next to the scene (relative path)."""

    def mutate(scene, tmp):
        (tmp / name).write_text(rows_text)
        del scene["particles"]["list"]
        scene["particles"]["file"] = name

    return mutate


def _steps_and_end(scene, _tmp):
    scene["time"]["end"] = 0.05


def _no_source(scene, _tmp):
    del scene["particles"]["list"]


def _list_and_generate(scene, _tmp):
    scene["particles"]["generate"] = {"count": 4, "radius": 0.3}


def _duplicate_wall(scene, _tmp):
    scene["walls"].append({"name": "floor", "point": [0, 0, 4], "normal": [0, 0, -1]})


def _wall_along_periodic(scene, _tmp):
    scene["domain"]["periodic"] = ["z"]


def _behind_wall(scene, _tmp):
    # The floor moves up to z = 3.5: both grains (centres at z = 1) lie behind it.
    scene["walls"][0]["point"] = [0, 0, 3.5]


def _broken_yaml(scene, _tmp):
    return to_yaml(scene) + "solver: {tolerance: 1e-5\n  max_iterations: [\n"


def _duplicate_yaml_key(scene, _tmp):
    # time.dt given twice: one of them would be silently ignored.
    return to_yaml(scene).replace("  dt: 0.01\n", "  dt: 0.01\n  dt: 0.02\n")


def _empty_scene(scene, _tmp):
    return ""


def _oblique_stress_wall(scene, _tmp):
    scene["walls"][0].update(normal=[0, 1, 1], stress=1.0)


def _strain_rate_wall(**keys):
    """Mutation that adds a lid over the floor at z = 4 with the given keys (a strain-rate wall)."""

    def mutate(scene, _tmp):
        scene["walls"].append({"name": "lid", "point": [0, 0, 4], "normal": [0, 0, -1], **keys})

    return mutate


def _drum(**keys):
    """Mutation that adds a cylinder wall about the z axis through (2, 2, 0) with the given keys."""

    def mutate(scene, _tmp):
        scene["walls"].append({"name": "drum", "shape": "cylinder", "point": [2, 2, 0], **keys})

    return mutate


def _pendular(keys: dict):
    """Mutation that makes the scene pendular with the given liquid keys."""

    def mutate(scene, _tmp):
        scene["liquid"] = {"model": "pendular", "content": 0.01, **keys}

    return mutate


def _pressure(keys: dict, fixed=True):
    """Mutation that makes the scene a pressure (imbibition) scene with the given liquid keys."""

    def mutate(scene, _tmp):
        scene["particles"]["fixed"] = fixed
        scene["liquid"] = {"model": "pressure", "reservoir_pressure": -3.0, **keys}

    return mutate


def _funicular(keys: dict, fixed=True, walls=False, periodic=None, tilted_wall=False):
    """Mutation that makes the scene a funicular scene (fixed grains, no walls) with the given keys."""

    def mutate(scene, _tmp):
        scene["particles"]["fixed"] = fixed
        scene["particles"]["list"] = [[1, 1, 1, 0.5], [2, 1, 1, 0.5], [1.5, 1.867, 1, 0.5], [1.5, 1.3, 2, 0.5]]
        if not walls:
            scene.pop("walls", None)
            scene["gravity"] = [0, 0, 0]
        if tilted_wall:
            scene["walls"] = [{"name": "tilted", "point": [0, 0, 0], "normal": [0.6, 0, 0.8]}]
        if periodic:  # 2.9 along x: less than 6 radii
            scene["domain"]["periodic"] = periodic
            scene["domain"]["max"] = [2.9, 4, 4]
        scene["liquid"] = {"model": "funicular", "content": 0.001, **keys}

    return mutate


def _pressure_moving_wall(scene, _tmp):
    """Moving grains in a pressure scene whose wall moves (the network's wall feet cannot follow)."""
    scene["particles"]["fixed"] = False
    scene["walls"][0]["velocity"] = [0, 0, 0.1]
    scene["liquid"] = {"model": "pressure", "reservoir_pressure": -3.0}


def _pressure_without_reservoir(scene, _tmp):
    scene["particles"]["fixed"] = True
    scene["liquid"] = {"model": "pressure"}


CASES = [
    # unknown keys
    Case("unknown_key_top_level", _set("colour", "red"), expect=["'colour'", "unknown key"]),
    Case("unknown_key_nested", _set("solver.tolerence", 1e-6), expect=["'solver.tolerence'", "unknown key"]),
    Case("unknown_key_in_wall", _set("walls.0.colour", "red"), expect=["'walls.0.colour'", "unknown key"]),
    # wrong types
    Case("string_for_number", _set("solver.tolerance", "tight"), expect=["'solver.tolerance'", "number"]),
    Case("scalar_for_vector", _set("gravity", -9.81), expect=["'gravity'", "[x, y, z]"]),
    Case("vector_of_two", _set("domain.max", [4, 4]), expect=["'domain.max'", "[x, y, z]"]),
    Case("float_for_integer", _set("time.steps", 2.5), expect=["'time.steps'", "whole number"]),
    Case("string_for_bool", _set("particles.fixed", "maybe"), expect=["'particles.fixed'", "true or false"]),
    Case("nan_for_number", lambda s, t: to_yaml(s) + "solver:\n  tolerance: .nan\n",
         expect=["'solver.tolerance'", "number"]),
    Case("map_for_section", _set("solver", 5), expect=["'solver'", "map"]),
    Case("walls_not_a_list", _set("walls", {"name": "floor"}), expect=["'walls'", "list"]),
    Case("list_row_of_five", _set("particles.list", [[1, 1, 1, 0.5, 0]]), expect=["'particles.list'", "row 0"]),
    # missing required keys
    Case("missing_density", _drop("particles.density"), expect=["'particles.density'", "missing"]),
    Case("missing_dt", _drop("time.dt"), expect=["'time.dt'", "missing"]),
    Case("missing_domain_min", _drop("domain.min"), expect=["'domain.min'", "missing"]),
    Case("missing_name", _drop("name"), expect=["'name'", "missing"]),
    Case("missing_wall_normal", _drop("walls.0.normal"), expect=["'walls.0.normal'", "missing"]),
    # wall shapes: a cylinder needs its radius and side; an annulus r_min < r_max
    Case("cylinder_missing_radius", _drum(side="inside"), expect=["'walls.1.radius'", "missing", "cylinder"]),
    Case("cylinder_missing_side", _drum(radius=2.5), expect=["'walls.1.side'", "missing", "inside or outside"]),
    Case("cylinder_bad_side", _drum(radius=2.5, side="within"), expect=["'walls.1.side'", "inside, outside", "within"]),
    Case("cylinder_with_normal", _drum(radius=2.5, side="inside", normal=[1, 0, 0]), expect=["'walls.1.normal'", "no normal"]),
    Case("cylinder_moving", _drum(radius=2.5, side="inside", velocity=[1, 0, 0]), expect=["'walls.1.velocity'", "[0, 0, 0]"]),
    Case("grain_across_cylinder", _drum(radius=1.0, side="inside"), expect=["'walls.1'", "crosses the wall"]),
    Case("cylinder_stress", _drum(radius=2.5, side="inside", stress=1.0), expect=["'walls.1.stress'", "kinematic"]),
    Case("unknown_wall_shape", _set("walls.0.shape", "sphere"), expect=["'walls.0.shape'", "plane, cylinder"]),
    Case("annulus_r_min_not_below_r_max", lambda s, t: s["walls"][0].update(r_min=2.0, r_max=1.0),
         expect=["'walls.0.r_max'", "r_min"]),
    Case("annulus_tilted", lambda s, t: s["walls"][0].update(normal=[0, 0.6, 0.8], r_max=1.0),
         expect=["'walls.0.normal'", "along z"]),
    Case("turning_plane_tilted", lambda s, t: s["walls"][0].update(normal=[0, 0.6, 0.8], angular_velocity=1.0),
         expect=["'walls.0.normal'", "along z"]),
    # non-physical values
    Case("negative_radius_list", _set("particles.list", [[1, 1, 1, 0.5], [2.5, 1, 1, -0.5]]),
         expect=["'particles.list'", "radius"]),
    Case("negative_radius_file", _particle_file("1 1 1 0.5\n2.5 1 1 -0.5\n"),
         expect=["'particles.file'", "radius"]),
    Case("negative_radius_generate", lambda s, t: (s["particles"].pop("list"),
                                                   s["particles"].update(generate={"count": 4, "radius": -0.3})),
         expect=["'particles.generate.radius'", "> 0"]),
    Case("unknown_solver_criterion", _set("solver.criterion", "residual"),
         expect=["'solver.criterion'", "one of impulse_change, violation"]),
    Case("zero_violation_tolerance", _set("solver.violation_tolerance", 0.0),
         expect=["'solver.violation_tolerance'", "> 0"]),
    # accuracy presets (issue 16)
    Case("unknown_accuracy_preset", _set("accuracy", "turbo"),
         expect=["'accuracy'", "one of fast, balanced, reference", "'turbo'"]),
    Case("negative_max_step_displacement", _set("time.max_step_displacement", -0.1),
         expect=["'time.max_step_displacement'", "> 0"]),
    Case("zero_check_every", _set("solver.check_every", 0), expect=["'solver.check_every'", ">= 1"]),
    Case("negative_friction", _set("contact.friction", -0.1), expect=["'contact.friction'", ">= 0"]),
    Case("negative_wall_friction", _set("walls.0.friction", -0.1), expect=["'walls.0.friction'", ">= 0"]),
    Case("negative_wall_stress", _set("walls.0.stress", -1.0), expect=["'walls.0.stress'", ">= 0"]),
    Case("negative_density", _set("particles.density", -1.0), expect=["'particles.density'", "> 0"]),
    Case("negative_dt", _set("time.dt", -0.01), expect=["'time.dt'", "> 0"]),
    Case("zero_dt", _set("time.dt", 0), expect=["'time.dt'", "> 0"]),
    Case("zero_steps", _set("time.steps", 0), expect=["'time.steps'", ">= 1"]),
    Case("zero_output_every", _set("output.every", 0), expect=["'output.every'", ">= 1"]),
    Case("solid_fraction_above_one", lambda s, t: (s["particles"].pop("list"), s["particles"].update(
        generate={"count": 4, "radius": 0.3, "solid_fraction": 1.5})),
         expect=["'particles.generate.solid_fraction'"]),
    Case("domain_max_below_min", _set("domain.max", [4, 4, -1]), expect=["'domain.max'"]),
    Case("unknown_periodic_axis", _set("domain.periodic", ["w"]), expect=["'domain.periodic'"]),
    Case("overlapping_particles", _set("particles.list", [[1, 1, 1, 0.5], [1.6, 1, 1, 0.5]]),
         expect=["'particles.list'", "overlap"]),
    Case("overlapping_particles_file", _particle_file("1 1 1 0.5\n1.6 1 1 0.5\n"),
         expect=["'particles.file'", "overlap"]),
    Case("particle_outside_domain", _set("particles.list", [[1, 1, 1, 0.5], [5, 1, 1, 0.5]]),
         expect=["'particles.list'", "outside"]),
    Case("particle_file_missing", lambda s, t: (s["particles"].pop("list"),
                                                s["particles"].update(file="no_such_grains.txt")),
         expect=["'particles.file'", "no_such_grains.txt"]),
    Case("particle_file_not_numbers", _particle_file("1 1 1 0.5\n2.5 1 one 0.5\n"),
         expect=["'particles.file'", "line 2"]),
    # files
    Case("broken_yaml", _broken_yaml, expect=["YAML", "line"]),
    Case("empty_scene_file", _empty_scene, expect=["map"]),
    Case("scene_file_missing", write_file=False, expect=["cannot read"]),
    Case("duplicate_yaml_key", _duplicate_yaml_key, expect=["'time.dt'"]),
    # exactly-one-of rules
    Case("steps_and_end", _steps_and_end, expect=["'time'", "steps", "end"]),
    Case("neither_steps_nor_end", _drop("time.steps"), expect=["'time'", "steps", "end"]),
    Case("no_particle_source", _no_source, expect=["'particles'", "list", "generate"]),
    Case("list_and_generate", _list_and_generate, expect=["'particles'", "exactly one"]),
    # walls
    Case("wall_zero_normal", _set("walls.0.normal", [0, 0, 0]), expect=["'walls.0.normal'", "zero"]),
    Case("duplicate_wall_name", _duplicate_wall, expect=["'walls.1.name'", "floor"]),
    Case("wall_normal_along_periodic_axis", _wall_along_periodic, expect=["'walls.0.normal'", "periodic"]),
    Case("particle_behind_wall", _behind_wall, expect=["'walls.0'"]),
    Case("stress_wall_oblique_normal", _oblique_stress_wall, expect=["'walls.0.normal'"]),
    Case("mass_on_kinematic_wall", _set("walls.0.mass", 1.0), expect=["'walls.0.mass'"]),
    # strain-rate walls (walls[].strain_rate: v / L to the opposite wall)
    Case("strain_rate_without_opposite_wall", _set("walls.0.strain_rate", 0.01),
         expect=["'walls.0.strain_rate'", "opposite wall"]),
    Case("strain_rate_with_two_opposite_walls", lambda s, t: (
        _strain_rate_wall(strain_rate=0.01)(s, t),
        s["walls"].append({"name": "shelf", "point": [0, 0, 0.2], "normal": [0, 0, 1]})),
         expect=["'walls.1.strain_rate'", "opposite wall"]),
    Case("strain_rate_and_stress", _strain_rate_wall(strain_rate=0.01, stress=1.0),
         expect=["'walls.1.strain_rate'", "not both"]),
    Case("strain_rate_oblique_normal", lambda s, t: (
        _strain_rate_wall(strain_rate=0.01)(s, t), s["walls"][1].update(normal=[0, 1, -1])),
         expect=["'walls.1.normal'"]),
    Case("strain_rate_text", _strain_rate_wall(strain_rate="fast"), expect=["'walls.1.strain_rate'", "number"]),
    # choices
    Case("liquid_model_unknown", _set("liquid.model", "honey"),
         expect=["'liquid.model'", "none", "pendular", "funicular", "pressure", "honey"]),
    # the pendular liquid model
    Case("liquid_contact_angle_right", _pendular({"contact_angle": 90}), expect=["'liquid.contact_angle'", "90"]),
    Case("liquid_contact_angle_beyond_table", _pendular({"contact_angle": 65}),
         expect=["'liquid.contact_angle'", "bridge table"]),
    Case("liquid_content_negative", _pendular({"content": -0.01}), expect=["'liquid.content'"]),
    Case("liquid_formation_fraction_above_one", _pendular({"formation_fraction": 1.5}),
         expect=["'liquid.formation_fraction'"]),
    Case("liquid_threshold_above_max", _pendular({"threshold_volume": 0.06}), expect=["'liquid.threshold_volume'"]),
    Case("liquid_max_volume_beyond_table", _pendular({"max_bridge_volume": 0.5}),
         expect=["'liquid.max_bridge_volume'", "bridge table"]),
    Case("liquid_kappa_negative", _pendular({"kappa": -1}), expect=["'liquid.kappa'"]),
    Case("liquid_kappa_text", _pendular({"kappa": "fast"}), expect=["'liquid.kappa'"]),
    Case("liquid_redistribution_unknown", _pendular({"redistribution": "random"}),
         expect=["'liquid.redistribution'", "combined"]),
    Case("liquid_bridge_table_missing", _pendular({"bridge_table": "no_such_table.h5"}),
         expect=["'liquid.bridge_table'", "no_such_table.h5"]),
    Case("liquid_gaussian_width_zero", _pendular({"profile": "gaussian", "gaussian_width": 0}),
         expect=["'liquid.gaussian_width'"]),
    # the pressure (imbibition) model
    Case("pressure_reservoir_missing", _pressure_without_reservoir, expect=["'liquid.reservoir_pressure'", "required"]),
    Case("pressure_reservoir_positive", _pressure({"reservoir_pressure": 1.0}),
         expect=["'liquid.reservoir_pressure'", "negative"]),
    Case("pressure_moving_grains_moving_wall", _pressure_moving_wall, expect=["'walls'", "fixed walls", "floor"]),
    # the funicular model
    Case("funicular_epsilon_negative", _funicular({"epsilon": -0.1}), expect=["'liquid.epsilon'"]),
    Case("funicular_injection_outside", _funicular({"source": {"kind": "injection", "rate": 1e-3, "point": [1, 1, 9]}}),
         expect=["'liquid.source.point'", "outside the domain"]),
    Case("funicular_injection_without_point", _funicular({"source": {"kind": "injection", "rate": 1e-3}}),
         expect=["'liquid.source.point'", "required"]),
    Case("funicular_source_kind_unknown", _funicular({"source": {"kind": "rain", "rate": 1e-3}}),
         expect=["'liquid.source.kind'", "condensation", "injection"]),
    Case("funicular_periodic_too_short", _funicular({}, periodic=["x"]), expect=["'domain.periodic'", "funicular"]),
    Case("funicular_contact_angle_beyond_table", _funicular({"contact_angle": 65}),
         expect=["'liquid.contact_angle'", "bridge table"]),
    # moving grains and walls normal to an axis are fine (tests/scenes/test_funicular_moving.py,
    # input/funicular_lid.yaml); a tilted wall is not
    Case("funicular_tilted_wall", _funicular({}, fixed=False, tilted_wall=True), expect=["'walls'", "funicular", "tilted"]),
    Case("pressure_delaunay_tolerance_one", _pressure({"delaunay_tolerance": 1}),
         expect=["'liquid.delaunay_tolerance'"]),
    Case("pressure_viscosity_zero", _pressure({"viscosity": 0}), expect=["'liquid.viscosity'"]),
    Case("pressure_entry_side_unknown", _pressure({"entry_side": "left"}), expect=["'liquid.entry_side'", "top"]),
    Case("pressure_tolerance_one", _pressure({"pressure_tolerance": 1}), expect=["'liquid.pressure_tolerance'"]),
    Case("pressure_too_few_grains", _pressure({}), expect=["'particles'", "pore network"]),
    Case("pressure_substep_fill_above_one", _pressure({"substep_fill": 1.5}),
         expect=["'liquid.substep_fill'", "(0, 1]", "1.5"]),
    Case("pressure_substep_fill_zero", _pressure({"substep_fill": 0}), expect=["'liquid.substep_fill'", "> 0"]),
    # command line
    Case("set_without_equals", args=["--set", "solver.tolerance"], names_scene=False,
         expect=["--set", "solver.tolerance", "KEY=VALUE"]),
    Case("set_value_not_yaml", args=["--set", "solver.tolerance=[1,"], names_scene=False,
         expect=["--set", "solver.tolerance"]),
    Case("set_missing_value", args=["--set"], names_scene=False, expect=["--set"]),
    Case("set_unknown_key", args=["--set", "solver.tolerence=1e-7"], expect=["'solver.tolerence'", "unknown key"]),
    Case("set_bad_value", args=["--set", "time.dt=-1"], expect=["'time.dt'", "> 0"]),
    Case("set_wall_index_out_of_range", args=["--set", "walls.3.friction=0.5"], names_scene=False,
         expect=["walls.3"]),
    Case("set_below_a_scalar", args=["--set", "time.dt.x=1"], names_scene=False, expect=["time.dt"]),
    Case("set_unknown_wall_name", args=["--set", "walls.lid.friction=0.5"], expect=["walls.lid", "'lid'"]),
    # protocols (docs/SCENES.md, Protocols)
    Case("protocol_not_a_list", _set("protocol", 3), expect=["'protocol'", "list of phases"]),
    Case("protocol_unknown_phase_key", _set("protocol", [{"until": {"steps": 2}, "colour": "red"}]),
         expect=["'protocol.0.colour'", "unknown key"]),
    Case("protocol_sets_a_physics_key", _set("protocol", [{"set": {"particles.density": 2}, "until": {"steps": 2}}]),
         expect=["'protocol.0.set.particles.density'", "not a key a phase may set"]),
    Case("protocol_sets_unknown_wall", _set("protocol", [{"set": {"walls.lid.velocity": [0, 0, 1]},
                                                          "until": {"steps": 2}}]),
         expect=["'protocol.0.set.walls.lid.velocity'", "no wall"]),
    Case("protocol_bad_value", _set("protocol", [{"until": {"steps": 2}}, {"set": {"contact.friction": -1},
                                                                          "until": {"steps": 2}}]),
         expect=["'contact.friction'", ">= 0", "protocol phase 1"]),
    Case("protocol_missing_until", _set("protocol", [{"set": {"contact.friction": 0}}]),
         expect=["'protocol.0.until'", "end condition"]),
    Case("protocol_two_conditions", _set("protocol", [{"until": {"steps": 2, "time": 1}}]),
         expect=["'protocol.0.until'", "exactly one"]),
    Case("protocol_unknown_condition", _set("protocol", [{"until": {"pressure": 1}}]),
         expect=["'protocol.0.until.pressure'", "unknown end condition"]),
    Case("protocol_zero_steps", _set("protocol", [{"until": {"steps": 0}}]),
         expect=["'protocol.0.until.steps'", ">= 1"]),
    Case("protocol_solid_fraction_without_box", _set("protocol", [{"until": {"solid_fraction": 0.6}}]),
         expect=["'protocol.0.until'", "closed box"]),
    Case("protocol_unknown_wall_condition", _set("protocol", [{"until": {"wall": "lid", "position": 1}}]),
         expect=["'protocol.0.until.wall'", "no wall named"]),
    # input limits (issue 17): counts beyond the machine's memory or a 64-bit step counter
    Case("generate_count_beyond_memory", lambda s, t: (s["particles"].pop("list"),
                                                       s["particles"].update(generate={"count": 10**12, "radius": 0.3})),
         expect=["'particles.generate.count'", "1e+12 grains need at least", "GiB of memory on one rank", "only",
                 "available (MemAvailable, /proc/meminfo)"]),
    Case("generate_count_negative", lambda s, t: (s["particles"].pop("list"),
                                                  s["particles"].update(generate={"count": -4, "radius": 0.3})),
         expect=["'particles.generate.count'", "expected a whole number >= 0, got '-4'"]),
    Case("steps_beyond_2_63", _set("time.steps", 2**63),
         expect=["'time.steps'", "at most 2^63 - 1 = 9223372036854775807, got '9223372036854775808'"]),
    Case("steps_far_beyond_2_63", _set("time.steps", 10**30), expect=["'time.steps'", "at most 2^63 - 1"]),
    Case("end_beyond_2_63_steps", lambda s, t: (s["time"].pop("steps"), s["time"].update(end=1e300)),
         expect=["'time.end'", "1e+302 steps, more than 2^63 - 1"]),
    Case("set_steps_beyond_2_63", args=["--set", "time.steps=18446744073709551616"],
         expect=["'time.steps'", "at most 2^63 - 1"]),
    # yaml-cpp reads 010 as octal 8, YAML 1.2 as 10: a leading zero is refused rather than read one way
    Case("integer_leading_zero", args=["--set", "output.every=010"],
         expect=["'output.every'", "without a leading zero", "got '010'"]),
    Case("integer_leading_zero_not_octal", args=["--set", "solver.seed=08"],
         expect=["'solver.seed'", "without a leading zero", "got '08'"]),
    Case("protocol_steps_leading_zero", args=["--set", "protocol=[{until: {steps: 010}}]"],
         expect=["'protocol.0.until.steps'", "got '010'"]),
    Case("integer_minus_zero_below_one", args=["--set", "output.every=-0"],
         expect=["'output.every'", "expected an integer >= 1, got '-0'"]),
    Case("unknown_option", args=["--frobnicate"], names_scene=False, expect=["--frobnicate"]),
    Case("second_scene_argument", args=["other.yaml"], names_scene=False, expect=["other.yaml"]),
]


def assert_bad_input(case_id, rc, out, err, scene_path, out_dir, tmp_path, expect, names_scene=True):
    context = f"case {case_id}: rc={rc}\nstdout:\n{out}\nstderr:\n{err}"
    assert rc == 1, context
    assert "Traceback" not in err and "terminate called" not in err, context
    if names_scene:
        assert str(scene_path) in err, f"stderr does not name the scene file {scene_path}\n{context}"
    for s in expect:
        assert s in err, f"stderr lacks {s!r}\n{context}"
    assert not Path(out_dir).exists(), f"output directory {out_dir} was created\n{context}"
    assert not (Path(tmp_path) / "out").exists(), f"default output directory was created\n{context}"


def test_cases_are_distinct_and_enough():
    ids = [c.id for c in CASES]
    assert len(ids) == len(set(ids))
    assert len(ids) >= 22


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input(case, tmp_path, run_wetcd):
    scene_path = tmp_path / f"{case.id}.yaml"
    if case.write_file:
        scene = base_scene()
        text = case.mutate(scene, tmp_path) if case.mutate else None
        scene_path.write_text(text if isinstance(text, str) else to_yaml(scene))
    out_dir = tmp_path / f"out_{case.id}"
    rc, out, err = run_wetcd(["run", scene_path, "--output", out_dir, *case.args], cwd=tmp_path)
    assert_bad_input(case.id, rc, out, err, scene_path, out_dir, tmp_path, case.expect, case.names_scene)


@pytest.mark.parametrize("case_id", ["generate_count_beyond_memory", "steps_beyond_2_63", "end_beyond_2_63_steps"])
def test_check_refuses_the_limits_too(case_id, tmp_path, run_wetcd):
    case = next(c for c in CASES if c.id == case_id)
    scene = base_scene()
    case.mutate(scene, tmp_path)
    path = write_scene(tmp_path / f"{case_id}.yaml", scene)
    rc, out, err = run_wetcd(["check", path], cwd=tmp_path)
    assert rc == 1, (rc, out, err)
    assert str(path) in err and all(s in err for s in case.expect), err


def test_check_rejects_bad_scene_too(tmp_path, run_wetcd):
    scene = base_scene()
    scene["solver"] = {"tolerence": 1e-6}
    path = write_scene(tmp_path / "bad.yaml", scene)
    rc, out, err = run_wetcd(["check", path], cwd=tmp_path)
    assert rc == 1, err
    assert str(path) in err and "'solver.tolerence'" in err, err


# --------------------------------------------------------------------------------------------
# Positive controls.


def _run_ok(run_wetcd, tmp_path, scene, name, args=()):
    path = write_scene(tmp_path / f"{name}.yaml", scene)
    out_dir = tmp_path / f"out_{name}"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, *args], cwd=tmp_path)
    assert rc == 0, f"rc={rc}\nstdout:\n{out}\nstderr:\n{err}"
    return path, out_dir


def _series_rows(out_dir):
    lines = (Path(out_dir) / "series.csv").read_text().splitlines()
    header = lines[0].split(",")
    return header, [dict(zip(header, l.split(","))) for l in lines[1:]]


def test_valid_pendular_base_scene_runs(tmp_path, run_wetcd):
    """The base scene with the pendular keys the liquid cases change, at valid values."""
    scene = base_scene()
    _pendular({"contact_angle": 30, "formation_fraction": 0.5, "threshold_volume": 0.01, "kappa": float("inf")})(scene, tmp_path)
    _, out_dir = _run_ok(run_wetcd, tmp_path, scene, "pendular")
    header, rows = _series_rows(out_dir)
    assert "liquid_volume" in header and len(rows) >= 2
    assert float(rows[-1]["liquid_volume"]) > 0


def test_valid_base_scene_runs(tmp_path, run_wetcd):
    _, out_dir = _run_ok(run_wetcd, tmp_path, base_scene(), "base")
    header, rows = _series_rows(out_dir)
    assert "step" in header and "wall.floor.force" in header
    assert rows and rows[-1]["step"] == "5"
    assert (out_dir / "scene.resolved.yaml").is_file()
    assert (out_dir / "checkpoint_00000005.h5").is_file()


def test_valid_wall_shapes_scene_runs(tmp_path, run_wetcd):
    """The base scene's floor cut to a turning annulus and a cylinder around the grains: it runs, and
    both walls have their torque column."""
    scene = base_scene()
    scene["walls"][0].update(r_max=3.0, angular_velocity=1.0)
    _drum(radius=2.5, side="inside", angular_velocity=-1.0)(scene, tmp_path)
    _, out_dir = _run_ok(run_wetcd, tmp_path, scene, "shapes")
    header, rows = _series_rows(out_dir)
    assert "wall.floor.torque" in header and "wall.drum.torque" in header
    assert rows[-1]["step"] == "5"


def test_valid_particle_file_scene_runs(tmp_path, run_wetcd):
    scene = base_scene()
    _particle_file("# x y z r\n1 1 1 0.5\n\n2.5 1 1 0.5   # second grain\n")(scene, tmp_path)
    _, out_dir = _run_ok(run_wetcd, tmp_path, scene, "file")
    _, rows = _series_rows(out_dir)
    assert rows[-1]["step"] == "5"


def test_valid_generate_scene_runs(tmp_path, run_wetcd):
    scene = base_scene()
    del scene["particles"]["list"]
    scene["particles"]["generate"] = {"count": 4, "radius": 0.3, "seed": 3}
    _, out_dir = _run_ok(run_wetcd, tmp_path, scene, "generate")
    _, rows = _series_rows(out_dir)
    assert rows[-1]["step"] == "5"


# --------------------------------------------------------------------------------------------
# Checkpoints: restart with another scene, from a truncated or missing file.


@pytest.fixture
def checkpoint_a(tmp_path, run_wetcd):
    """Scene A run for 5 steps; returns (scene dict, scene path, output dir, checkpoint path)."""
    scene = base_scene()
    scene["name"] = "scene_a"
    path, out_dir = _run_ok(run_wetcd, tmp_path, scene, "A")
    ckpt = out_dir / "checkpoint_00000005.h5"
    assert ckpt.is_file()
    return scene, path, out_dir, ckpt


def test_restart_same_scene_continues(checkpoint_a, tmp_path, run_wetcd):
    # Control for the checkpoint cases below: A's checkpoint restarts A (run on to 10 steps,
    # a looser solver tolerance is allowed) in its own output directory.
    scene, _, out_dir, ckpt = checkpoint_a
    scene["time"]["steps"] = 10
    scene["solver"] = {"tolerance": 1e-4}
    path = write_scene(tmp_path / "A10.yaml", scene)
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", ckpt], cwd=tmp_path)
    assert rc == 0, err
    _, rows = _series_rows(out_dir)
    assert [r["step"] for r in rows] == ["0", "5", "10"]


def test_restart_with_other_scene(checkpoint_a, tmp_path, run_wetcd):
    scene, _, _, ckpt = checkpoint_a
    scene["time"]["steps"] = 10
    scene["particles"]["density"] = 2.0
    path = write_scene(tmp_path / "B.yaml", scene)
    out_dir = tmp_path / "out_B"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", ckpt], cwd=tmp_path)
    assert_bad_input("restart_other_scene", rc, out, err, path, out_dir, tmp_path, [str(ckpt)])


def test_restart_from_truncated_checkpoint(checkpoint_a, tmp_path, run_wetcd):
    scene, _, _, ckpt = checkpoint_a
    truncated = tmp_path / "truncated.h5"
    shutil.copy(ckpt, truncated)
    os.truncate(truncated, truncated.stat().st_size // 2)
    scene["time"]["steps"] = 10
    path = write_scene(tmp_path / "A10.yaml", scene)
    out_dir = tmp_path / "out_truncated"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", truncated], cwd=tmp_path)
    assert_bad_input("truncated_checkpoint", rc, out, err, path, out_dir, tmp_path, [str(truncated)],
                     names_scene=False)


@pytest.mark.parametrize("kind", ["missing", "not_hdf5", "directory"])
def test_restart_from_unusable_file(kind, checkpoint_a, tmp_path, run_wetcd):
    scene, scene_a_path, _, _ = checkpoint_a
    bad = {"missing": tmp_path / "no_such.h5", "not_hdf5": scene_a_path, "directory": tmp_path}[kind]
    scene["time"]["steps"] = 10
    path = write_scene(tmp_path / "A10.yaml", scene)
    out_dir = tmp_path / f"out_{kind}"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", bad], cwd=tmp_path)
    assert_bad_input(f"restart_{kind}", rc, out, err, path, out_dir, tmp_path, [str(bad)], names_scene=False)


def test_restart_beyond_last_step(checkpoint_a, tmp_path, run_wetcd):
    scene, _, _, ckpt = checkpoint_a
    scene["time"]["steps"] = 3  # the checkpoint is at step 5
    path = write_scene(tmp_path / "A3.yaml", scene)
    out_dir = tmp_path / "out_A3"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", ckpt], cwd=tmp_path)
    assert_bad_input("restart_beyond", rc, out, err, path, out_dir, tmp_path, [str(ckpt), "step 5"],
                     names_scene=False)


def test_restart_into_fresh_output_dir_leaves_nothing_half_written(checkpoint_a, tmp_path, run_wetcd):
    # Restarting into a directory that holds no series.csv may either work or fail as bad input,
    # but a failure must come before anything is written.
    scene, _, _, ckpt = checkpoint_a
    scene["time"]["steps"] = 10
    path = write_scene(tmp_path / "A10.yaml", scene)
    out_dir = tmp_path / "out_fresh"
    rc, out, err = run_wetcd(["run", path, "--output", out_dir, "--restart", ckpt], cwd=tmp_path)
    assert rc in (0, 1), err
    if rc == 1:
        assert not out_dir.exists(), f"exit 1 but {out_dir} holds {sorted(os.listdir(out_dir))}\n{err}"
    else:
        _, rows = _series_rows(out_dir)
        assert rows[-1]["step"] == "10"


# --------------------------------------------------------------------------------------------
# wetcd check: the fully resolved scene with every default.


def table_defaults():
    """(path, default text) of every parameter with a default, read from the table's source."""
    src = (REPO_ROOT / "src" / "scene" / "parameter_table.cpp").read_text()
    found = re.findall(r'\{"([^"]+)",\s*VT::\w+,\s*(?:"([^"]*)"|std::nullopt)', src)
    assert len(found) > 20, "could not read the parameter table"
    return [(p, d) for p, d in found if d]


def has_entry(text: str, leaf: str, value: str) -> bool:
    pattern = r"(?:^|[\s{,])" + re.escape(leaf) + r": " + re.escape(value) + r"(?=$|[\s,}\]])"
    return re.search(pattern, text, re.MULTILINE) is not None


def _check(run_wetcd, tmp_path, scene, args=()):
    path = write_scene(tmp_path / "check.yaml", scene)
    rc, out, err = run_wetcd(["check", path, *args], cwd=tmp_path)
    assert rc == 0, err
    assert not (tmp_path / "out").exists()
    return out


def test_check_prints_every_default(tmp_path, run_wetcd):
    scene = base_scene()
    del scene["gravity"]  # so its default shows too
    out = _check(run_wetcd, tmp_path, scene)
    assert has_entry(out, "tolerance", "1e-5"), out
    assert has_entry(out, "block_size", "128"), out
    missing = [(p, d) for p, d in table_defaults()
               if not p.startswith("particles.generate.") and not has_entry(out, p.split(".")[-1], d)]
    assert not missing, f"defaults not printed: {missing}\n{out}"
    wall_line = next(l for l in out.splitlines() if "floor" in l)
    assert has_entry(wall_line, "friction", "0.3"), out  # walls[].friction defaults to contact.friction


def test_check_prints_generate_defaults(tmp_path, run_wetcd):
    scene = base_scene()
    del scene["particles"]["list"]
    scene["particles"]["generate"] = {"count": 4, "radius": 0.3}
    out = _check(run_wetcd, tmp_path, scene)
    missing = [(p, d) for p, d in table_defaults()
               if p.startswith("particles.generate.") and not has_entry(out, p.split(".")[-1], d)]
    assert not missing, f"defaults not printed: {missing}\n{out}"
    m = re.search(r"radius_max: ([^\s,}]+)", out)  # radius_max defaults to radius
    assert m and float(m.group(1)) == pytest.approx(0.3), out
    assert has_entry(out, "region_min", "[0, 0, 0]") and has_entry(out, "region_max", "[4, 4, 4]"), out


def test_check_shows_set_override(tmp_path, run_wetcd):
    out = _check(run_wetcd, tmp_path, base_scene(), ["--set", "solver.tolerance=1e-7"])
    assert has_entry(out, "tolerance", "1e-7"), out
    assert not has_entry(out, "tolerance", "1e-5"), out


def test_check_shows_set_wall_override(tmp_path, run_wetcd):
    out = _check(run_wetcd, tmp_path, base_scene(), ["--set", "walls.0.friction=0.5"])
    wall_line = next(l for l in out.splitlines() if "floor" in l)
    assert has_entry(wall_line, "friction", "0.5"), out
    assert has_entry(out, "friction", "0.3"), out  # contact.friction keeps its default
