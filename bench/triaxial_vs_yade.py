#!/usr/bin/env python3
"""The triaxial test side by side with YADE (issue 15): the same 2000-grain sample, sigma_3 = 1,
mu = 0.3, frictionless walls, the same inertial number, to 20 % axial strain, in wetcd (rigid
grains, Contact Dynamics; bench/triaxial_2000.yaml) and in YADE (soft spheres, Cundall-Strack;
bench/yade_triaxial.py), one core each, run at the same time: YADE on one core, the wetcd settings
one after the other on the other.

    .venv/bin/python bench/triaxial_vs_yade.py [--settings "dt=0.5 tol=1e-4" "dt=0.25 tol=1e-5" ...]
        [--strain 0.2] [--count 2000] [--no-yade]

A setting is a list of KEY=VALUE: dt (time.dt), tol (solver.tolerance), iters
(solver.max_iterations), and any other scene key (--set KEY=VALUE). The strain rate is set per
time, so every dt reaches the same strain at the same time.

Prints, per run: wall time of the whole run and of the compression alone, the compression's
steps, the peak and residual mobilised friction angle (sin phi = (sigma_1 - sigma_3) /
(sigma_1 + sigma_3); residual: the mean over the last 2 % of axial strain) and the volumetric
strain at the end. Writes bench/results/triaxial_vs_yade.csv.

The two preparations differ: wetcd compacts its generated packing with frictionless grains under
stress walls until the solid fraction reaches 0.6 and stops there; YADE compacts a cloud at
solid fraction 0.3 with its stress-controlled walls until they carry sigma_3 at a small
unbalanced force, which gives a denser frictionless packing (its solid fraction is printed).
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "postproc"))
from wetcd_post.series import read_series  # noqa: E402

SCENE = ROOT / "bench" / "triaxial_2000.yaml"
RATE = 5.7e-4
SHORT = {"dt": "time.dt", "tol": "solver.tolerance", "iters": "solver.max_iterations"}


def friction_angles(axial, volumetric, sigma_1, sigma_3, strain):
    """Peak and residual mobilised friction angle (deg) and the volumetric strain at the end."""
    ok = sigma_1 + sigma_3 > 0
    angle = np.degrees(np.arcsin(np.clip((sigma_1 - sigma_3)[ok] / (sigma_1 + sigma_3)[ok], -1, 1)))
    a = axial[ok]
    # skip the first 0.1 %: the switch of the top wall from stress to strain rate
    peak = angle[a >= 1e-3].max() if (a >= 1e-3).any() else math.nan
    tail = a >= a.max() - 0.02
    return peak, angle[tail].mean(), volumetric[-1], a.max()


def pinned(command, core):
    return (["taskset", "-c", str(core)] if shutil.which("taskset") and os.cpu_count() > 1 else []) + command


def setting_args(setting):
    out = []
    for item in setting.split():
        key, value = item.split("=", 1)
        out += ["--set", f"{SHORT.get(key, key)}={value}"]
    return out


def wetcd_result(out, setting, seconds, strain):
    s = read_series(out)
    rows = s["phase"] == 2
    walls = s["wall_seconds"]
    peak, residual, ev, reached = friction_angles(s["axial_strain"][rows], s["volumetric_strain"][rows],
                                                 s["sigma_1"][rows], s["sigma_3"][rows], strain)
    first = np.argmax(rows)
    compression = walls[-1] - walls[first - 1 if first > 0 else first]
    steps = int(s["step"][-1] - s["step"][first - 1 if first > 0 else first])
    return dict(code="wetcd", setting=setting, total_s=seconds, compression_s=compression, steps=steps,
                peak_deg=peak, residual_deg=residual, volumetric_strain=ev, axial_strain=reached,
                solid_fraction=float(s["solid_fraction"][first]))


def yade_result(folder, seconds, strain):
    info = json.loads((folder / "yade.json").read_text())
    data = np.loadtxt(folder / "yade.csv", delimiter=",", skiprows=1, ndmin=2)
    peak, residual, ev, reached = friction_angles(data[:, 0], data[:, 1], data[:, 2], data[:, 3], strain)
    return dict(code="yade", setting=f"E={info['young']:g} dt={info['dt']:.3g}", total_s=seconds,
                compression_s=info["compression_seconds"], steps=info["compression_steps"], peak_deg=peak,
                residual_deg=residual, volumetric_strain=ev, axial_strain=reached,
                solid_fraction=info["prepared_solid_fraction"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--wetcd", default=str(ROOT / "build" / "wetcd"))
    ap.add_argument("--settings", nargs="+", default=["dt=0.5 tol=1e-4", "dt=1 tol=1e-4", "dt=0.25 tol=1e-4"])
    ap.add_argument("--strain", type=float, default=0.2)
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--young", type=float, default=1e4, help="YADE's E / sigma_3")
    ap.add_argument("--no-yade", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_triaxial_vs_yade"))
    args = ap.parse_args()
    base = Path(args.out)
    base.mkdir(parents=True, exist_ok=True)

    yade = None
    if not args.no_yade:
        if shutil.which("yade") is None:
            sys.exit("yade not found: apt-get install yade (Debian), or pass --no-yade")
        folder = base / "yade"
        folder.mkdir(exist_ok=True)
        command = ["yade", "-n", "-x", "-j", "1", str(ROOT / "bench" / "yade_triaxial.py"), "--count", str(args.count),
                   "--rate", str(RATE), "--strain", str(args.strain), "--young", str(args.young),
                   "--csv", str(folder / "yade.csv"), "--json", str(folder / "yade.json")]
        yade_log = open(folder / "log.txt", "w")
        yade_start = time.perf_counter()
        yade = subprocess.Popen(pinned(command, 0), stdout=yade_log, stderr=subprocess.STDOUT, cwd=folder)

    results = []
    for i, setting in enumerate(args.settings):
        out = base / f"wetcd_{i}"
        shutil.rmtree(out, ignore_errors=True)
        command = [args.wetcd, "run", str(SCENE), "--output", str(out), "--set", f"particles.generate.count={args.count}",
                   "--set", f"protocol.2.until.axial_strain={args.strain}", *setting_args(setting)]
        t0 = time.perf_counter()
        subprocess.run(pinned(command, 1), check=True, stdout=subprocess.DEVNULL)
        results.append(wetcd_result(out, setting, time.perf_counter() - t0, args.strain))
        print(f"wetcd {setting}: {results[-1]['total_s']:.1f} s", file=sys.stderr)
    if yade is not None:
        if yade.wait() != 0:
            sys.exit(f"yade failed: see {base / 'yade' / 'log.txt'}")
        results.append(yade_result(base / "yade", time.perf_counter() - yade_start, args.strain))

    print(f"| code | setting | solid fraction at the start | compression steps | compression s | total s "
          f"| peak angle deg | residual angle deg | eps_V at {args.strain:g} |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in results:
        print(f"| {r['code']} | {r['setting']} | {r['solid_fraction']:.3f} | {r['steps']} | {r['compression_s']:.1f} | "
              f"{r['total_s']:.1f} | {r['peak_deg']:.2f} | {r['residual_deg']:.2f} | {r['volumetric_strain']:.4f} |")
    target = ROOT / "bench" / "results" / "triaxial_vs_yade.csv"
    with open(target, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(results[0]))
        w.writeheader()
        w.writerows(results)
    print(f"\nwritten {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
