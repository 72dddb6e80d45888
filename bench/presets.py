#!/usr/bin/env python3
"""The three accuracy presets on input/deposition.yaml: cost and floor-force error against the
reference preset.

The scene's own solver keys (tolerance 1e-4, cap 500) are removed with --set KEY=null so that the
preset decides them; the run is shortened to --steps (default 800: end time 16, the packing has
landed, docs/PERFORMANCE.md "Speed against accuracy"), with a series row every step. For each
preset: wall time, contact-solve time (profile.json), mean/max sweeps per step, capped steps,
largest overlap, the floor force of the final step and its mean over the last 10 % of the steps,
each against the reference run's and against the weight.

    .venv/bin/python bench/presets.py                 # all three, one after the other
    .venv/bin/python bench/presets.py --steps 400

Writes bench/results/presets.csv and prints a markdown table. Run directories go to --workdir.
"""
from __future__ import annotations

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

PRESETS = ["fast", "balanced", "reference"]


def run(exe: Path, out: Path, preset: str, steps: int, timeout: float) -> float:
    cmd = [str(exe), "run", str(ROOT / "input" / "deposition.yaml"), "--output", str(out),
           "--set", f"accuracy={preset}", "--set", "solver.tolerance=null", "--set", "solver.max_iterations=null",
           "--set", f"time.steps={steps}", "--set", "output.every=1", "--set", "output.snapshot_every=0"]
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, timeout=timeout, stdout=subprocess.DEVNULL)
    return time.monotonic() - t0


def analyse(out: Path) -> dict:
    s = read_series(out)
    prof = json.loads((out / "profile.json").read_text())
    steps = s["step"] > 0
    it = s["iterations"][steps]
    with h5py.File(sorted(out.glob("snap_*.h5"))[-1], "r") as f:
        r = np.asarray(f["/particles/radius"][...])
    weight = np.sum(4.0 / 3.0 * np.pi * r**3)  # density 1, g 1
    force = s["wall.floor.force"][steps]
    return {
        "wall_seconds": float(s["wall_seconds"][-1]),
        "solve_seconds": float(prof["stages"]["contact_solve"]),
        "mean_sweeps": float(np.mean(it)),
        "max_sweeps": int(np.max(it)),
        "capped_steps": int(np.sum(s["capped_steps"])),
        "max_overlap": float(np.max(s["max_overlap"])),
        "max_step_displacement": float(np.max(s["step_displacement"])),
        "force_final": float(force[-1]),
        "force_tail": float(np.mean(force[int(0.9 * len(force)):])),
        "weight": float(weight),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=800)
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/wetcd_presets"))
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--exe", type=Path, default=ROOT / "build" / "wetcd")
    args = ap.parse_args()
    results = {}
    for preset in PRESETS:
        out = args.workdir / preset
        print(f"{preset}: {args.steps} steps", flush=True)
        run(args.exe, out, preset, args.steps, args.timeout)
        results[preset] = analyse(out)
    ref = results["reference"]
    rows = []
    for preset in PRESETS:
        m = results[preset]
        rows.append({"preset": preset, **m,
                     "force_final_vs_reference": (m["force_final"] - ref["force_final"]) / ref["force_final"],
                     "force_tail_vs_reference": (m["force_tail"] - ref["force_tail"]) / ref["force_tail"],
                     "force_tail_vs_weight": (m["force_tail"] - m["weight"]) / m["weight"],
                     "cost_vs_reference": m["wall_seconds"] / ref["wall_seconds"]})
    results_dir = ROOT / "bench" / "results"
    results_dir.mkdir(parents=True, exist_ok=True)
    with (results_dir / "presets.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("| preset | wall s | solve s | cost / reference | mean sweeps | max sweeps | capped steps | max overlap / R "
          "| max step displacement / R | floor force final vs reference | mean last 10 % vs reference | "
          "mean last 10 % vs weight |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['preset']} | {r['wall_seconds']:.1f} | {r['solve_seconds']:.1f} | {r['cost_vs_reference']:.2f} | "
              f"{r['mean_sweeps']:.1f} | {r['max_sweeps']} | {r['capped_steps']} | {r['max_overlap']:.1e} | "
              f"{r['max_step_displacement']:.3f} | {r['force_final_vs_reference']:+.1e} | "
              f"{r['force_tail_vs_reference']:+.1e} | {r['force_tail_vs_weight']:+.1e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
