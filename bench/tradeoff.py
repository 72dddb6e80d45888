#!/usr/bin/env python3
"""Speed/accuracy trade of the NLGS tolerance and the time step, on a deposition.

Derives a larger variant of input/deposition.yaml through --set (COUNT grains in a periodic
BOX x BOX column, RSA region height chosen for an RSA solid fraction of 0.25), runs the wetcd
binary once per setting, one run at a time, and records for each run: mean and max NLGS
sweeps per step, how often the max_iterations cap was hit, wall time, the largest overlap
over the run (units of R = 1), and the relative error of the floor force against the total
weight (final step, and mean over the last 10 % of the steps).

    .venv/bin/python bench/tradeoff.py                       # the defaults below
    .venv/bin/python bench/tradeoff.py --count 2000 --box 30 # smaller, quicker

Writes bench/results/tradeoff.csv and bench/results/tradeoff.png and prints a markdown table.
Run directories go to --workdir (default /tmp/wetcd_tradeoff); a run whose directory already
holds a profile.json for the same settings is not repeated (delete it to rerun).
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

RADIUS_MIN, RADIUS_MAX = 0.95, 1.05  # input/deposition.yaml
DENSITY, GRAVITY = 1.0, 1.0


def region_height(count: int, box: float, fraction: float) -> float:
    mean_r3 = (RADIUS_MAX**4 - RADIUS_MIN**4) / (4 * (RADIUS_MAX - RADIUS_MIN))
    volume = count * 4.0 / 3.0 * math.pi * mean_r3
    return volume / (fraction * box * box)


def run_one(exe: Path, out: Path, overrides: list[str], timeout: float) -> float:
    stamp = out / "bench_overrides.json"
    if (out / "profile.json").is_file() and stamp.is_file() and json.loads(stamp.read_text()) == overrides:
        print(f"  reusing {out}", flush=True)
        return float("nan")
    cmd = [str(exe), "run", str(ROOT / "input" / "deposition.yaml"), "--output", str(out)]
    for o in overrides:
        cmd += ["--set", o]
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, timeout=timeout, stdout=subprocess.DEVNULL)
    elapsed = time.monotonic() - t0
    stamp.write_text(json.dumps(overrides))
    return elapsed


def analyse(out: Path, max_iterations: int) -> dict:
    s = read_series(out)
    prof = json.loads((out / "profile.json").read_text())
    steps = s["step"] > 0
    it = s["iterations"][steps]
    snaps = sorted(out.glob("snap_*.h5"))
    with h5py.File(snaps[-1], "r") as f:
        r = np.asarray(f["/particles/radius"][...])
    weight = DENSITY * np.sum(4.0 / 3.0 * np.pi * r**3) * GRAVITY
    force = s["wall.floor.force"][steps]
    tail = force[int(0.9 * len(force)):]
    return {
        "steps": int(s["step"][-1]),
        "mean_iterations": float(np.mean(it)),
        "max_iterations": int(np.max(it)),
        "cap_hits": int(np.sum(it >= max_iterations)),
        "wall_seconds": float(s["wall_seconds"][-1]),
        "solve_seconds": float(prof["stages"]["contact_solve"]),
        "search_seconds": float(prof["stages"]["neighbour_search"]),
        "contact_updates": int(prof["contact_updates"]),
        "max_overlap_R": float(np.max(s["max_overlap"])),  # R = 1
        "final_contacts": int(s["contacts"][-1]),
        "final_kinetic_energy": float(s["kinetic_energy"][-1]),
        "peak_kinetic_energy": float(np.max(s["kinetic_energy"])),
        "force_error_final": float((force[-1] - weight) / weight),
        "force_error_tail_mean": float((np.mean(tail) - weight) / weight),
        "weight": float(weight),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default=str(ROOT / "build" / "wetcd"))
    ap.add_argument("--count", type=int, default=10000)
    ap.add_argument("--box", type=float, default=60.0)
    ap.add_argument("--rsa-fraction", type=float, default=0.25)
    ap.add_argument("--end", type=float, default=16.0, help="end time (all runs)")
    ap.add_argument("--dt", type=float, default=0.02, help="time step of the tolerance sweep")
    ap.add_argument("--tolerances", default="1e-2,1e-3,1e-4")
    ap.add_argument("--dts", default="0.005,0.02,0.05")
    ap.add_argument("--dt-tolerance", type=float, default=1e-3, help="tolerance of the dt sweep")
    ap.add_argument("--max-iterations", type=int, default=1000)
    ap.add_argument("--timeout", type=float, default=600, help="seconds per run")
    ap.add_argument("--workdir", default="/tmp/wetcd_tradeoff")
    ap.add_argument("--results", default=str(ROOT / "bench" / "results"))
    ap.add_argument("--merge", default="", help="comma-separated CSV files of earlier rows (same columns) "
                    "to include in the table and plot, e.g. bench/results/tradeoff_tight.csv")
    a = ap.parse_args()

    h = region_height(a.count, a.box, a.rsa_fraction)
    base = [
        f"particles.generate.count={a.count}",
        f"domain.max=[{a.box:g},{a.box:g},{math.ceil(h * 1.5):d}]",
        f"particles.generate.region_max=[{a.box:g},{a.box:g},{h:.3f}]",
        f"solver.max_iterations={a.max_iterations}",
        "output.every=1",
        "output.snapshot_every=0",
    ]
    print(f"# {a.count} grains, box {a.box:g} x {a.box:g}, RSA region height {h:.2f} "
          f"(fraction {a.rsa_fraction}), end time {a.end:g}", flush=True)
    runs = []  # (sweep, tolerance, dt)
    for t in a.tolerances.split(","):
        runs.append(("tolerance", float(t), a.dt))
    for d in a.dts.split(","):
        runs.append(("dt", a.dt_tolerance, float(d)))
    work = Path(a.workdir)
    work.mkdir(parents=True, exist_ok=True)
    rows, done = [], {}
    for sweep, tol, dt in runs:
        key = (tol, dt)
        if key not in done:
            steps = int(round(a.end / dt))
            out = work / f"n{a.count}_tol{tol:g}_dt{dt:g}"
            ov = base + [f"solver.tolerance={tol:g}", f"time.dt={dt:g}", f"time.steps={steps}"]
            print(f"run tolerance={tol:g} dt={dt:g} steps={steps} -> {out}", flush=True)
            try:
                elapsed = run_one(Path(a.exe), out, ov, a.timeout)
            except subprocess.TimeoutExpired:
                print(f"  timed out after {a.timeout:g} s: not measured", flush=True)
                done[key] = None
                continue
            except subprocess.CalledProcessError as e:
                print(f"  failed with exit code {e.returncode}: not measured", flush=True)
                done[key] = None
                continue
            res = analyse(out, a.max_iterations)
            print(f"  {elapsed:.1f} s, mean sweeps {res['mean_iterations']:.1f}", flush=True)
            done[key] = res
        if done[key] is not None:
            rows.append({"sweep": sweep, "count": a.count, "tolerance": tol, "dt": dt, **done[key]})

    for path in filter(None, a.merge.split(",")):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                integers = {"count", "steps", "max_iterations", "cap_hits", "contact_updates", "final_contacts"}
                row = {k: (v if k == "sweep" else int(float(v)) if k in integers else float(v)) for k, v in r.items()}
                if not any(x["sweep"] == row["sweep"] and x["tolerance"] == row["tolerance"]
                           and x["dt"] == row["dt"] for x in rows):
                    rows.append(row)
    rows.sort(key=lambda r: (r["sweep"] != "tolerance", -r["tolerance"] if r["sweep"] == "tolerance" else r["dt"]))

    res_dir = Path(a.results)
    res_dir.mkdir(parents=True, exist_ok=True)
    if not rows:
        print("no run finished", file=sys.stderr)
        return 1
    with open(res_dir / "tradeoff.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    print()
    print("| sweep | tolerance | dt | steps | mean sweeps/step | max sweeps | cap hits | wall s | solve s "
          "| max overlap / R | floor force err (final) | (last 10 % mean) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['sweep']} | {r['tolerance']:g} | {r['dt']:g} | {int(r['steps'])} | {r['mean_iterations']:.1f} "
              f"| {int(r['max_iterations'])} | {int(r['cap_hits'])} | {r['wall_seconds']:.2f} | {r['solve_seconds']:.2f} "
              f"| {r['max_overlap_R']:.2e} | {r['force_error_final']:+.2e} | {r['force_error_tail_mean']:+.2e} |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    panels = [("mean_iterations", "mean sweeps / step"), ("wall_seconds", "wall time [s]"),
              ("max_overlap_R", "max overlap / R"), ("force_error", "|floor force - weight| / weight")]
    fig, ax = plt.subplots(2, 4, figsize=(16, 7))
    for row, (sweep, xkey, xlabel) in enumerate([("tolerance", "tolerance", f"NLGS tolerance (dt = {a.dt:g})"),
                                                 ("dt", "dt", f"dt (tolerance = {a.dt_tolerance:g})")]):
        sel = sorted((r for r in rows if r["sweep"] == sweep), key=lambda r: r[xkey])
        x = [r[xkey] for r in sel]
        for col, (ykey, ylabel) in enumerate(panels):
            axx = ax[row][col]
            if ykey == "force_error":
                axx.plot(x, [abs(r["force_error_final"]) for r in sel], "o-", label="final step")
                axx.plot(x, [abs(r["force_error_tail_mean"]) for r in sel], "s--", label="mean, last 10 %")
                axx.legend(fontsize=8)
            else:
                axx.plot(x, [r[ykey] for r in sel], "o-")
            axx.set_xscale("log")
            axx.set_yscale("log")
            axx.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            axx.set_xlabel(xlabel)
            axx.set_ylabel(ylabel)
            axx.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"Deposition of {a.count} grains, end time {a.end:g}: speed against accuracy")
    fig.tight_layout()
    fig.savefig(res_dir / "tradeoff.png", dpi=100)
    print(f"\nwrote {res_dir / 'tradeoff.csv'} and {res_dir / 'tradeoff.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
