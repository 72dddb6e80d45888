#!/usr/bin/env python3
"""Cost of the pendular liquid model per step against the dry step, and the fast (closed form)
against the accurate (Young-Laplace table) force.

1. Builds a sheared cell of N grains (default 50000; radii 0.4..0.44 grown to solid fraction
   0.55 between a glued floor and a glued lid that holds stress 150 and moves at 1 along x,
   periodic in x and y) once, dry, and keeps its grains as a particle file.
2. Runs STEPS steps of it dry, pendular with the closed-form force, and pendular with the table
   force (liquid.content 0.01, combined redistribution, kappa 0), one run at a time, and reports
   seconds per step, the stages' split (profile.json) and NLGS sweeps per step.
3. Compares the two force laws over volume and gap at the table's nodes (no run needed):
   F_table / F_willett - 1 at V/R^3 = 1e-4 .. 0.1 and s / s_c = 0 .. 0.9, theta = 0 and 40 deg.

    .venv/bin/python bench/pendular_cost.py [--n 50000] [--steps 30]

Writes bench/results/pendular_cost.csv and bench/results/pendular_force_difference.csv and prints
markdown tables.
"""
import argparse
import csv
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "postproc"))
from wetcd_post.series import read_series  # noqa: E402

SCENE = """\
name: pendular_cost
domain: {{min: [0, 0, 0], max: [{side}, {side}, {top}], periodic: [x, y]}}
particles:
  density: 1
  {source}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1], glue_depth: 0.8}}
  - {{name: lid, point: [0, 0, {height}], normal: [0, 0, -1], stress: 150, velocity: [1, 0, 0], glue_depth: 0.8}}
contact: {{friction: 0.3}}
liquid: {{model: {model}, content: 0.01, bridge_force: {force}}}
solver: {{tolerance: 1e-3, max_iterations: 100}}
time: {{dt: 0.01, steps: {steps}}}
output: {{every: 1, snapshot_every: 0}}
"""


def willett(v, s, theta):
    S = s / math.sqrt(v)
    return 2 * math.pi * math.cos(theta) / (1 + 1.05 * S + 2.5 * S * S)


def force_difference(table_path):
    rows = []
    with h5py.File(table_path, "r") as f:
        vol, gap, theta = f["volume"][...], f["gap"][...], f["theta"][...]
        force, sc = f["force"][...], f["rupture_gap"][...]
    for th_deg in (0.0, 40.0):
        t = int(np.argmin(np.abs(theta - math.radians(th_deg))))
        for v_target in (1e-4, 1e-3, 1e-2, 0.05, 0.1):
            i = int(np.argmin(np.abs(np.log(vol) - math.log(v_target))))
            for g_target in (0.0, 0.25, 0.5, 0.75, 0.9):
                j = int(np.argmin(np.abs(gap - g_target)))
                s = gap[j] * sc[i, t]
                rows.append({"theta_deg": round(math.degrees(theta[t]), 3), "volume_R3": vol[i], "gap_over_sc": gap[j],
                             "gap_R": s, "force_table": force[i, j, t], "force_willett": willett(vol[i], s, theta[t]),
                             "relative_difference": force[i, j, t] / willett(vol[i], s, theta[t]) - 1})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default=str(ROOT / "build" / "wetcd"))
    ap.add_argument("--n", type=int, default=50000)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--workdir", default="/tmp/wetcd_pendular_cost")
    ap.add_argument("--results", default=str(ROOT / "bench" / "results"))
    a = ap.parse_args()
    work = Path(a.workdir)
    work.mkdir(parents=True, exist_ok=True)
    height = 20.0
    side = math.sqrt(a.n * 4 / 3 * math.pi * 0.6**3 / (0.55 * height))  # grown radii about 0.6
    side = round(side, 2)
    common = dict(side=side, top=3 * height, height=height)
    grains = work / f"grains_{a.n}.txt"
    if not grains.is_file():
        scene = work / "generate.yaml"
        scene.write_text(SCENE.format(**common, model="none", force="closed_form", steps=1,
                                      source=f"generate: {{count: {a.n}, radius: 0.4, radius_max: 0.44, "
                                             f"solid_fraction: 0.55, seed: 5, region_min: [0, 0, 0], "
                                             f"region_max: [{side}, {side}, {height}]}}"))
        t0 = time.monotonic()
        subprocess.run([a.exe, "run", scene, "--output", work / "generate"], check=True, stdout=subprocess.DEVNULL)
        print(f"# generated {a.n} grains in {time.monotonic() - t0:.0f} s", flush=True)
        with h5py.File(work / "generate" / "snap_00000001.h5", "r") as f:
            pos, rad = f["/particles/position"][...], f["/particles/radius"][...]
        keep = (pos[:, 2] - rad > 0) & (pos[:, 2] + rad < height)
        # the step under load leaves overlaps of ~1e-4 R; explicit grains must not overlap
        np.savetxt(grains, np.column_stack([pos[keep], rad[keep] * (1 - 1e-3)]), fmt="%.9f")
    n = sum(1 for _ in open(grains))
    rows = []
    for label, model, force in [("dry", "none", "closed_form"), ("pendular, closed form", "pendular", "closed_form"),
                                ("pendular, table", "pendular", "table")]:
        scene = work / f"{model}_{force}.yaml"
        scene.write_text(SCENE.format(**common, model=model, force=force, steps=a.steps, source=f"file: {grains}"))
        out = work / f"run_{model}_{force}"
        t0 = time.monotonic()
        subprocess.run([a.exe, "run", scene, "--output", out], check=True, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        prof = json.loads((out / "profile.json").read_text())
        s = read_series(out)
        stages = prof["stages"]
        per_step = sum(stages.values()) / a.steps
        row = {"run": label, "grains": n, "steps": a.steps, "seconds_per_step": per_step,
               "mean_sweeps": float(np.mean(s["iterations"][1:])), "contacts": int(s["contacts"][-1]),
               "process_seconds": wall}
        for k, v in stages.items():
            row[f"{k}_per_step"] = v / a.steps
        if model == "pendular":
            row["bridges"] = int(s["bridges"][-1])
            row["ruptures"] = int(s["ruptures"].sum())
        rows.append(row)
        print(f"  {label}: {per_step:.3f} s/step, {row['mean_sweeps']:.1f} sweeps/step", flush=True)
    res = Path(a.results)
    res.mkdir(parents=True, exist_ok=True)
    keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[-1]).index(k) if k in rows[-1] else 99)
    with open(res / "pendular_cost.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    dry = rows[0]["seconds_per_step"]
    print(f"\n{n} grains, {a.steps} steps\n")
    print("| run | s/step | relative to dry | sweeps/step | contacts | bridges | capillary_cohesion s/step | bridge_update s/step | contact_solve s/step |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['run']} | {r['seconds_per_step']:.4f} | {r['seconds_per_step'] / dry:.2f} | {r['mean_sweeps']:.1f} "
              f"| {r['contacts']} | {r.get('bridges', '-')} | {r.get('capillary_cohesion_per_step', 0):.4f} "
              f"| {r.get('bridge_update_per_step', 0):.4f} | {r['contact_solve_per_step']:.4f} |")
    diff = force_difference(ROOT / "data" / "bridge_table.h5")
    with open(res / "pendular_force_difference.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(diff[0]))
        w.writeheader()
        w.writerows(diff)
    print("\nF_table / F_willett - 1 at the table's nodes\n")
    gaps = sorted({round(r["gap_over_sc"], 3) for r in diff})
    print("| theta | V/R^3 | " + " | ".join(f"s/s_c={g}" for g in gaps) + " |")
    print("|---|---|" + "---:|" * len(gaps))
    for th in sorted({r["theta_deg"] for r in diff}):
        for v in sorted({r["volume_R3"] for r in diff}):
            cells = [r for r in diff if r["theta_deg"] == th and r["volume_R3"] == v]
            print(f"| {th:g} | {v:.1e} | " + " | ".join(f"{r['relative_difference']:+.3f}" for r in cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
