#!/usr/bin/env python3
"""Sweeps per step, time per step and the constraint violation reached, for each contact-solve
method (solver.method, solver.relaxation, solver.warm_start) at several violation tolerances.

Each run is the wetcd binary on a scene with --set overrides: criterion violation, check_every 1
(so that the sweep counts are exact; the checks, about one sweep's cost each, are in the times),
output.every 1 (a series row per step: its `iterations`, `constraint_violation` and
`capped_steps`, which counts the capped steps since the previous row, so its sum over the rows). Per run:
mean and max sweeps per step, steps that hit max_iterations, contact-solve seconds per step
(profile.json), and the mean and max violation reached.

    .venv/bin/python bench/solver_methods.py                     # both scenes, every variant
    .venv/bin/python bench/solver_methods.py --scenes deposition --tolerances 1e-4

Writes bench/results/solver_methods.csv and prints a markdown table. Runs go to --workdir
(default /tmp/wetcd_methods); one at a time, one rank.
"""
from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "postproc"))
from wetcd_post.series import read_series  # noqa: E402

SCENES = {
    "deposition": (ROOT / "input/deposition.yaml", 200),
    "triaxial_small": (ROOT / "tests/scenes/triaxial_small.yaml", 200),
}
VARIANTS = {
    "nlgs": ["solver.method=nlgs"],
    "nlgs_w1.3": ["solver.method=nlgs", "solver.relaxation=1.3"],
    "nncg": ["solver.method=nncg"],
    "apgd": ["solver.method=apgd"],
    "nlgs_cold": ["solver.method=nlgs", "solver.warm_start=false"],
    "nncg_cold": ["solver.method=nncg", "solver.warm_start=false"],
}


def run(exe: Path, scene: Path, steps: int, tol: str, variant: list[str], out: Path, cap: int,
        reuse: bool = False) -> dict:
    sets = [f"time.steps={steps}", "solver.criterion=violation", f"solver.violation_tolerance={tol}",
            "solver.check_every=1", f"solver.max_iterations={cap}", "output.every=1",
            "output.snapshot_every=0", *variant]
    cmd = [str(exe), "run", str(scene), "--output", str(out)]
    for s in sets:
        cmd += ["--set", s]
    wall = float("nan")
    if not (reuse and (out / "profile.json").exists()):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    s = read_series(out)
    rows = s["step"] > 0
    sweeps, viol = s["iterations"][rows], s["constraint_violation"][rows]
    prof = json.loads((out / "profile.json").read_text())
    stages = prof.get("stages", prof)
    solve = stages["contact_solve"]
    solve_s = solve["seconds"] if isinstance(solve, dict) else float(solve)
    return {"sweeps_mean": sweeps.mean(), "sweeps_max": int(sweeps.max()), "capped": int(s["capped_steps"][rows].sum()),
            "solve_ms_per_step": 1e3 * solve_s / rows.sum(), "violation_mean": viol.mean(),
            "violation_max": viol.max(), "wall_s": wall, "command": " ".join(cmd[1:])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", type=Path, default=ROOT / "build/wetcd")
    ap.add_argument("--scenes", nargs="+", default=list(SCENES))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS))
    ap.add_argument("--tolerances", nargs="+", default=["1e-3", "1e-4", "1e-5"])
    ap.add_argument("--steps", type=int, default=0, help="steps per run (0: the scene's entry above)")
    ap.add_argument("--max-iterations", type=int, default=1000)
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/wetcd_methods"))
    ap.add_argument("--csv", type=Path, default=ROOT / "bench/results/solver_methods.csv")
    ap.add_argument("--reuse", action="store_true", help="summarise runs already in --workdir (no rerun)")
    a = ap.parse_args()
    results = []
    for scene in a.scenes:
        path, steps = SCENES[scene]
        steps = a.steps or steps
        for tol in a.tolerances:
            for v in a.variants:
                out = a.workdir / f"{scene}_{v}_{tol}"
                r = run(a.exe, path, steps, tol, VARIANTS[v], out, a.max_iterations, a.reuse)
                r.update(scene=scene, steps=steps, tolerance=tol, variant=v)
                results.append(r)
                print(f"{scene} {tol} {v}: {r['sweeps_mean']:.1f} sweeps/step (max {r['sweeps_max']}, capped "
                      f"{r['capped']}), {r['solve_ms_per_step']:.2f} ms/step, violation mean "
                      f"{r['violation_mean']:.2e} max {r['violation_max']:.2e}", flush=True)
    a.csv.parent.mkdir(parents=True, exist_ok=True)
    keys = ["scene", "steps", "tolerance", "variant", "sweeps_mean", "sweeps_max", "capped", "solve_ms_per_step",
            "violation_mean", "violation_max", "wall_s", "command"]
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in results:
            w.writerow({k: r[k] for k in keys})
    print("\n| scene | tolerance | variant | sweeps/step mean (max) | capped steps | solve ms/step | violation mean / max |")
    print("|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['scene']} | {r['tolerance']} | {r['variant']} | {r['sweeps_mean']:.1f} ({r['sweeps_max']}) | "
              f"{r['capped']} | {r['solve_ms_per_step']:.2f} | {r['violation_mean']:.1e} / {r['violation_max']:.1e} |")


if __name__ == "__main__":
    main()
